// The particle solver: one first-order Euler step of the paper's algorithm (section 4.1, eq. 4.2),
// or a second-order midpoint step of two such stages,
// for the weakly compressible scheme and the two incompressible ones. The solver holds the state
// and calls its parts: the neighbourhood (neighbourhood.hpp), the SPH sums (sph_sums.hpp), the
// pressure scheme (pressure_scheme.hpp), the open boundaries (open_boundaries.hpp), the walls
// (walls.hpp) and the checks (checks.hpp).
#pragma once

#include "bodies.hpp"
#include "checks.hpp"
#include "kernel.hpp"
#include "neighbourhood.hpp"
#include "open_boundaries.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "pressure_scheme.hpp"
#include "scheme.hpp"
#include "solver_state.hpp"
#include "step_timings.hpp"

#include <memory>
#include <string>
#include <vector>

namespace sph {

template <int D>
struct MomentumSum;  // sph_sums.hpp

template <int D>
class Solver {
 public:
  Solver(const SolverParams<D>& params, Particles<D> initial, double time = 0.0, long step = 0);
  // A solver of `params` continuing from a saved state (a restart). Throws std::invalid_argument
  // as the constructor above, and StateMismatch if the scene has open boundaries and the state has
  // none or no random-number state (Reason::NoOpenBoundaryState), or one that does not fit, e.g.
  // another number of inlet slots (Reason::OpenBoundaryState). The open-boundary state of a scene
  // without open boundaries is ignored.
  Solver(const SolverParams<D>& params, SolverState<D> state);
  // The complete restart state: what the next step needs, bit for bit.
  SolverState<D> state() const;
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Advances one time step of next_dt(), or of the given dt (the run loop shortens the last step
  // before an output instant). Throws BlowUp if a check fails.
  void step() { step(next_dt()); }
  void step(double dt);

  const SolverParams<D>& params() const { return params_; }
  const Particles<D>& particles() const { return ps_; }
  // The particle fields with the derived ones (disorder) of the current state.
  ParticleView<D> view() const;
  double time() const { return time_; }
  long step_count() const { return step_; }
  double last_dt() const { return last_dt_; }
  const Diagnostics& diagnostics() const { return diag_; }
  // The accelerations of the last force evaluation (eq. 2.9 with the body force), per particle.
  const std::vector<Vec<D>>& accelerations() const { return acc_; }
  // Standard deviation of the density at the auxiliary-mesh cell centres / rho0 (the paper's
  // Fig. 4) for the current state: a mesh sum, computed when asked for and kept for the state; 0
  // for wcsph. After a failed step the last value stands.
  double mesh_density_rms() const;
  // The mesh density rms (as in Diagnostics) of the state the last step started from, which its
  // projection summed anyway; 0 before the first step and for wcsph.
  double step_start_mesh_density_rms() const;
  // Throws the BlowUp of a density collapse if the current state's mesh density rms exceeds
  // stability.max_density_rms (each step checks the state it starts from; this checks the last).
  void check_density();
  // Wall-clock seconds spent so far in each part of the steps (and of the diagnostics).
  const StepTimings& timings() const { return timings_; }
  // RMS of the SPH velocity divergence at the particles, for the current state (computed on
  // demand).
  double divergence_rms() const;
  // The particle disorder (disorder.hpp) of the current state per particle, and its RMS over the
  // particles outside the inlet and outlet zones: computed when asked for, once per state.
  const std::vector<double>& disorder() const;
  double disorder_rms() const;
  // The caller will ask for divergence_rms() and disorder() of every state whose step count is a
  // multiple of `steps` (0: of none known in advance; a run's diagnostics rows): those states get
  // both with the density sum, in its pair loop (the same values, one pass over the pairs less).
  void expect_checks_every(long steps) { checks_every_ = steps; }
  // The limits for the current state (|U|max from the particles or the velocity scale).
  TimeStepLimits limits() const;
  // The time step the next step() will take.
  double next_dt() const;
  const CubicSpline<D>& kernel() const { return kernel_; }
  // Particles reflected back into the domain after grazing a wall, since the start.
  long wall_reflections() const { return wall_reflections_; }
  // Restores the counters of a checkpointed run (the state itself comes with the particles).
  void restore_counters(double last_dt, long wall_reflections) {
    last_dt_ = last_dt;
    wall_reflections_ = wall_reflections;
  }
  // Open boundaries: does the scene have any, their state (for checkpoints) and its restoration.
  bool has_open_boundaries() const { return !open_.empty(); }
  OpenBoundaryState open_boundary_state() const;
  void restore_open_boundary_state(const OpenBoundaryState& s);
  double mass_in() const { return open_.mass_in(); }    // mass that entered through inlets so far
  double mass_out() const { return open_.mass_out(); }  // mass that left through outlets so far
  Zone zone_of(const Vec<D>& x) const;
  // The solid bodies: their boundary particles, poses and the forces of the fluid on them for the
  // current state (empty without bodies).
  const Bodies<D>& bodies() const { return bodies_; }
  // Reference density and kinematic viscosity of a phase.
  double phase_rho0(int phase) const { return sph::phase_rho0(params_, phase); }
  double phase_nu(int phase) const { return sph::phase_nu(params_, phase); }

  // The corrections applied once to the current state, outside a step (for tests and tools):
  // the divergence projection (3.4) of the velocities with time step dt, and the density
  // correction (3.12) of the positions. Incompressible schemes only.
  void apply_projection(double dt);
  void apply_density_correction();
  // RMS of the SPH velocity divergence at the auxiliary-mesh cell centres (incompressible schemes).
  double mesh_divergence_rms() const;
  // Numeric factorisations done so far by the Poisson solvers of the corrections (one per solver
  // and run when the factors are reused).
  int poisson_factorisations() const;
  // Conjugate-gradient iterations of the variable-coefficient Poisson solves so far.
  long poisson_cg_iterations() const;

  // The pressure of the last projection (3.4) at x read from the auxiliary mesh, by a linear fit of
  // the cells next to x (second order next to a body, unlike the particles' pressure there, which
  // the mesh continues constantly into the body); NaN for wcsph.
  double mesh_pressure(const Vec<D>& x) const { return scheme_->mesh_pressure(x); }

  // Number of real-particle neighbours within the support, per particle (for `sph check`).
  std::vector<int> neighbour_counts() const;

  // SPH interpolant at arbitrary points with Shepard normalisation (eq. 2.2), mirrors included:
  // velocity at `points` from the current state (for centre-line profiles). Points without any
  // particle within the support get NaN.
  std::vector<Vec<D>> interpolate_velocity(const std::vector<Vec<D>>& points) const;

 private:
  // The parts of a step (eq. 4.2), in the order step() calls them.
  void compute_accelerations();  // dU/dt at r^n, eq. (2.9), with the body force
  // Its pair sums for wcsph with the continuity density under a weight.
  void add_hydrostatic_consistent_forces(const MomentumSum<D>& momentum);
  void predict_velocities(double dt);                            // U* = U^n + dt dU/dt, eq. (4.1)
  void move_particles(double dt, const std::vector<Vec<D>>& u);  // r~ = r^n + dt u
  // time.integrator = "midpoint": the two stages up to r~ (before the density correction).
  void midpoint_stages(double dt);
  void leapfrog_kick(double dt);
  void regularise(double dt);  // particle shifting (particle_shifting.hpp)
  // The state at the new positions: neighbourhood, density (2.7), pressure, diagnostics; dt is the
  // step just taken (the continuity equation integrates the density over it).
  void evaluate_state(double dt);
  // Eq. (2.7), or with params.continuity_density rho += dt d rho / dt (dt = 0: the state's rho).
  // With `checks`, also the divergence and the disorder of the state (expect_checks_every).
  void compute_density(double dt, bool checks = false);
  void integrate_density(double dt);  // the continuity equation's step
  void detect_free_surface();
  void compute_pressure();
  void compute_diagnostics();
  void reorder_by_cell();
  // The bodies' boundary particles from the fluid (Adami et al. 2012) and the forces on them.
  void update_bodies();
  // Reflects the fluid particles that grazed a body; throws the BlowUp of those that entered one.
  void check_bodies(long step, double time);
  SchemeContext<D> scheme_context();

  SolverParams<D> params_;
  CubicSpline<D> kernel_;
  Particles<D> ps_;
  double time_ = 0.0;
  long step_ = 0;
  double last_dt_ = 0.0;
  Diagnostics diag_;
  mutable double mesh_rms_ = 0.0;          // mesh_density_rms() ...
  mutable bool mesh_rms_pending_ = false;  // ... not yet computed for the current state
  // Wall-clock accounting, not state: the const queries add their time too.
  mutable StepTimings timings_;
  long wall_reflections_ = 0;
  TimeStepLimits step_limits_, initial_limits_;
  // divergence_rms() of the current state, computed on first request (a cache of a const query).
  mutable double divergence_rms_ = 0.0;
  mutable bool divergence_current_ = false;
  // disorder() of the current state, computed on first request, against the lattice's number
  // density.
  double lattice_number_density_ = 1.0;
  mutable std::vector<double> disorder_;
  std::vector<double> position_divergence_;  // of the state, with a free surface (free_surface.hpp)
  mutable bool disorder_current_ = false;
  long checks_every_ = 0;  // expect_checks_every
  // compute_density with checks: the impermeable velocities, the kernel number density and the
  // divergence sums (work arrays).
  std::vector<Vec<D>> checks_u_;
  std::vector<double> number_sum_, divergence_sum_;
  double divergence_rms_of(const std::vector<double>& div) const;

  std::vector<Vec<D>> acc_;
  // add_hydrostatic_consistent_forces: the symmetric pressure terms, the pressure-difference sums
  // and B_a (work arrays).
  std::vector<Vec<D>> symmetric_, grad_p_;
  std::vector<Eigen::Matrix<double, D, D>> moment_;
  // The midpoint rule's r^n, U^n and U^{n+1/2} (work arrays, not state), and the mesh density rms
  // of its first stage (the state the step started from).
  std::vector<Vec<D>> r_start_, u_start_, u_half_;
  double midpoint_start_rms_ = 0.0;
  std::vector<double> sum_;

  OpenBoundaries<D> open_;
  Bodies<D> bodies_;
  // The neighbourhood is a cache of the particle state (ghosts, extended arrays, cell and pair
  // lists), so the queries on a const solver may build it: every step ends with the neighbourhood
  // of its new state, and only after a failed step does a query find none.
  mutable Neighbourhood<D> nb_;
  // The mesh scheme keeps its bins and rho^n per neighbourhood as caches too; the const mesh
  // queries (mesh_density_rms, mesh_divergence_rms) call into it.
  std::unique_ptr<PressureScheme<D>> scheme_;
};

}  // namespace sph
