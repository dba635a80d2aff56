// The checks that stop a run whose solution has blown up, the stability limits they report, and the
// per-step diagnostics of the particle state.
#pragma once

#include "open_boundaries.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "step_timings.hpp"

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph {

// The stability limits of the explicit step, each an upper bound on dt: the CFL condition
// cfl_coefficient h / |U|max, the viscous one viscous_coefficient h^2 / nu, the body force's
// force_coefficient (h / |g|)^(1/2) and, for wcsph, the sound speed's sound_coefficient h / c;
// +inf where not applicable.
struct TimeStepLimits {
  double cfl = std::numeric_limits<double>::infinity();
  double viscous = std::numeric_limits<double>::infinity();
  double body_force = std::numeric_limits<double>::infinity();
  double sound = std::numeric_limits<double>::infinity();
  double min() const;
  const char* binding() const;  // "cfl", "viscous", "body-force" or "sound-speed"
};

struct Diagnostics {
  double kinetic_energy = 0.0;  // sum 1/2 m |U|^2
  double density_rms = 0.0;     // std. deviation of the particle densities / rho0
  double max_speed = 0.0;
  // (The mesh density rms of Fig. 4 is a mesh sum, not computed per step:
  // Solver::mesh_density_rms.)
};

// Thrown by Solver::step when the solution blows up. The particle state is that of the failed step.
class BlowUp : public std::runtime_error {
 public:
  BlowUp(const std::string& what, long step, double time, std::string check,
         std::vector<std::size_t> particles)
      : std::runtime_error(what),
        step(step),
        time(time),
        check(std::move(check)),
        particles(std::move(particles)) {}
  long step;
  double time;
  std::string check;  // "non-finite", "escaped", "runaway-speed", "density-collapse"
  std::vector<std::size_t> particles;  // offending particle indices
};

// The blow-up checks after a step of dt: non-finite positions or velocities, particles that
// crossed a wall, runaway speeds (above params.max_speed, or ten times the expected speed: the
// velocity scale, at least `sound_speed` where the scheme has one). Throws the BlowUp of the first
// that fails; the limits go into its message.
template <int D>
void check_blow_up(const Particles<D>& ps, const SolverParams<D>& params, double sound_speed,
                   double dt, long step, double time, const TimeStepLimits& initial_limits,
                   const TimeStepLimits& step_limits, StepTimings& timings);

// A density collapse: throws its BlowUp when the mesh density rms `rms` of the state (step, time)
// is above params.max_density_rms or not finite (no check when the limit is 0).
template <int D>
void check_density_rms(double rms, const Particles<D>& ps, const SolverParams<D>& params, long step,
                       double time);

// The diagnostics of the particle state. With several fluids or open boundaries, the density rms
// is that of rho / rho0 of each particle's own fluid, over the particles in the fluid domain.
template <int D>
Diagnostics compute_diagnostics(const Particles<D>& ps, const SolverParams<D>& params,
                                const OpenBoundaries<D>& open);

}  // namespace sph
