// The pressure scheme: how the pressure enters the step (paper eq. 4.2), as one interface with two
// implementations, the equation of state of the weakly compressible scheme (section 2,
// equation_of_state.hpp) and the auxiliary-mesh corrections of the incompressible ones (section 3,
// mesh_corrections.hpp). A scheme works on the SchemeContext, a narrow view of the solver's parts.
#pragma once

#include "bodies.hpp"
#include "kernel.hpp"
#include "neighbourhood.hpp"
#include "open_boundaries.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "step_timings.hpp"

#include <cmath>
#include <memory>
#include <vector>

namespace sph {

// What a pressure scheme may read and change: the particles and their neighbourhood, the open
// boundaries (read only), the timings, and the current time and step number.
template <int D>
struct SchemeContext {
  const SolverParams<D>& params;
  const CubicSpline<D>& kernel;
  Particles<D>& ps;
  Neighbourhood<D>& nb;
  const OpenBoundaries<D>& open;
  StepTimings& timings;
  const double& time;
  const long& step;
  // The solid bodies (empty without), whose cells the mesh schemes close (body_geometry.hpp).
  const Bodies<D>& bodies;
};

template <int D>
class PressureScheme {
 public:
  virtual ~PressureScheme() = default;

  // Does the scheme correct the particles on the auxiliary mesh (the incompressible schemes)?
  virtual bool uses_mesh() const = 0;
  // Does the momentum equation (2.9) carry the pressure term?
  virtual bool pressure_in_momentum() const = 0;
  // The speed of sound that limits the time step and sets the expected speed (0: none).
  virtual double sound_speed() const { return 0.0; }
  // Does the scheme take the hydrostatic part of a constant g out of the momentum equation (a gauge
  // of the pressure), and which part (hydrostatic_gravity, zero when not)?
  virtual bool gravity_gauge() const { return false; }
  virtual Vec<D> hydrostatic_gravity() const { return Vec<D>::Zero(); }

  // The particles' pressure from their density (the equation of state); the incompressible
  // schemes keep the pressure of the last projection.
  virtual void pressure_from_density() {}
  // After the predictor, with u = U* and the neighbourhood at r^n: U^{n+1} (projection, eq. 3.4).
  virtual void correct_velocity(double /*dt*/) {}
  // After the move, with r = r~ = r^n + dt U^{n+1}: r^{n+1} (density correction, eq. 3.12).
  virtual void correct_positions() {}

  // Mesh diagnostics (0 for a scheme without the mesh): the density rms at the cell centres of the
  // current state (the paper's Fig. 4), that of the state the last step started from, and the rms
  // of the SPH velocity divergence at the cell centres.
  virtual double mesh_density_rms() { return 0.0; }
  virtual double step_start_mesh_density_rms() const { return 0.0; }
  virtual double mesh_divergence_rms() { return 0.0; }
  // The pressure of the last projection (3.4) at x, read from the mesh (AuxMesh::fitted_value);
  // NaN for a scheme without the mesh or before any projection.
  virtual double mesh_pressure(const Vec<D>& /*x*/) const { return NAN; }
  // Numeric factorisations and conjugate-gradient iterations of the Poisson solves so far.
  virtual int poisson_factorisations() const { return 0; }
  virtual long poisson_cg_iterations() const { return 0; }
  // What the scheme carries from one step to the next besides the particles (empty: nothing), for
  // an exact restart; restore_carried_state throws std::invalid_argument if it does not fit.
  virtual std::vector<double> carried_state() const { return {}; }
  virtual void restore_carried_state(const std::vector<double>& /*state*/) {}
};

}  // namespace sph
