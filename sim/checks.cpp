#include "checks.hpp"

#include "mirror_particles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sph {

double TimeStepLimits::min() const { return std::min({cfl, viscous, body_force, sound}); }

const char* TimeStepLimits::binding() const {
  const double m = min();
  if (m == sound) return "sound-speed";
  if (m == viscous) return "viscous";
  if (m == body_force) return "body-force";
  return "cfl";
}

namespace {

// The particles behind a wall side (further than the domain's face).
template <int D>
void escaped(const Particles<D>& ps, const SolverParams<D>& params, std::vector<std::size_t>& bad) {
  for (std::size_t a = 0; a < ps.size(); ++a)
    for (int k = 0; k < D; ++k) {
      const auto& s = params.sides[k];
      if ((is_wall(s[0].kind) && ps.r[a][k] < params.domain.lo[k]) ||
          (is_wall(s[1].kind) && ps.r[a][k] > params.domain.hi[k])) {
        bad.push_back(a);
        break;
      }
    }
}

}  // namespace

template <int D>
void check_blow_up(const Particles<D>& ps, const SolverParams<D>& params, double sound_speed,
                   double dt, long step, double time, const TimeStepLimits& initial_limits,
                   const TimeStepLimits& step_limits, StepTimings& timings) {
  PartTimer timer(timings, StepPart::Checks);
  const std::size_t n = ps.size();
  std::vector<std::size_t> bad;
  auto fail = [&](const std::string& check, const std::string& detail) {
    std::ostringstream msg;
    msg << "blow-up at step " << step << ", t = " << time << ": " << detail << " (dt = " << dt
        << "; binding stability limit at the start of the run " << initial_limits.binding() << " = "
        << initial_limits.min() << ", at the start of this step " << step_limits.binding() << " = "
        << step_limits.min() << ")";
    throw BlowUp(msg.str(), step, time, check, bad);
  };
  for (std::size_t a = 0; a < n; ++a)
    if (!ps.r[a].allFinite() || !ps.u[a].allFinite()) bad.push_back(a);
  if (!bad.empty())
    fail("non-finite", std::to_string(bad.size()) +
                           " particle(s) with non-finite position or "
                           "velocity (first id " +
                           std::to_string(ps.id[bad[0]]) + ")");
  escaped(ps, params, bad);
  if (!bad.empty())
    fail("escaped", std::to_string(bad.size()) + " particle(s) crossed a wall (first id " +
                        std::to_string(ps.id[bad[0]]) + ")");
  double limit = params.max_speed;
  if (limit <= 0) {
    // Ten times the expected speed; for wcsph the expected speed is at least the sound speed (a
    // gas expanding into a void legitimately exceeds c, an unstable step grows without bound).
    double scale = params.velocity_scale;
    if (sound_speed > 0) scale = std::max(scale, sound_speed);
    limit = scale > 0 ? 10.0 * scale : std::numeric_limits<double>::infinity();
  }
  double vmax = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const double v = ps.u[a].norm();
    vmax = std::max(vmax, v);
    if (v > limit) bad.push_back(a);
  }
  if (!bad.empty()) {
    std::ostringstream d;
    d << "runaway speed: " << bad.size() << " particle(s) faster than " << limit << " (max " << vmax
      << ", first id " << ps.id[bad[0]] << ")";
    fail("runaway-speed", d.str());
  }
}

template <int D>
void check_density_rms(double rms, const Particles<D>& ps, const SolverParams<D>& params, long step,
                       double time) {
  if (params.max_density_rms <= 0 || rms <= params.max_density_rms) return;  // NaN fails
  std::vector<std::size_t> bad;
  for (std::size_t a = 0; a < ps.size(); ++a)
    if (std::abs(ps.rho[a] / phase_rho0(params, ps.phase[a]) - 1.0) > params.max_density_rms)
      bad.push_back(a);
  std::ostringstream msg;
  msg << "density collapse at step " << step << ", t = " << time
      << ": the density rms at the auxiliary-mesh cell centres is " << rms
      << " of rho0 (limit stability.max_density_rms = " << params.max_density_rms << "; "
      << bad.size() << " particle(s) more than that off rho0)";
  throw BlowUp(msg.str(), step, time, "density-collapse", bad);
}

template <int D>
Diagnostics compute_diagnostics(const Particles<D>& ps, const SolverParams<D>& params,
                                const OpenBoundaries<D>& open) {
  const std::size_t n = ps.size();
  Diagnostics d;
  if (params.phases.empty() && open.empty()) {
    double mean = 0;
    for (std::size_t a = 0; a < n; ++a) {
      d.kinetic_energy += 0.5 * ps.m[a] * ps.u[a].squaredNorm();
      d.max_speed = std::max(d.max_speed, ps.u[a].norm());
      mean += ps.rho[a];
    }
    mean /= static_cast<double>(std::max<std::size_t>(n, 1));
    double var = 0;
    for (std::size_t a = 0; a < n; ++a) var += (ps.rho[a] - mean) * (ps.rho[a] - mean);
    d.density_rms = std::sqrt(var / static_cast<double>(std::max<std::size_t>(n, 1))) / params.rho0;
  } else {
    // Several fluids or open boundaries: rho / rho0 of each particle's own fluid, over the
    // particles in the fluid domain (the zones' random layout is not the fluid's state).
    double mean = 0, count = 0;
    for (std::size_t a = 0; a < n; ++a) {
      d.kinetic_energy += 0.5 * ps.m[a] * ps.u[a].squaredNorm();
      d.max_speed = std::max(d.max_speed, ps.u[a].norm());
      if (open.zone_of(ps.r[a]) != Zone::Fluid) continue;
      mean += ps.rho[a] / phase_rho0(params, ps.phase[a]);
      count += 1;
    }
    mean /= std::max(count, 1.0);
    double var = 0;
    for (std::size_t a = 0; a < n; ++a) {
      if (open.zone_of(ps.r[a]) != Zone::Fluid) continue;
      const double x = ps.rho[a] / phase_rho0(params, ps.phase[a]) - mean;
      var += x * x;
    }
    d.density_rms = std::sqrt(var / std::max(count, 1.0));
  }
  return d;
}

#define SPH_CHECKS(D)                                                                           \
  template void check_blow_up<D>(const Particles<D>&, const SolverParams<D>&, double, double,   \
                                 long, double, const TimeStepLimits&, const TimeStepLimits&,    \
                                 StepTimings&);                                                 \
  template void check_density_rms<D>(double, const Particles<D>&, const SolverParams<D>&, long, \
                                     double);                                                   \
  template Diagnostics compute_diagnostics<D>(const Particles<D>&, const SolverParams<D>&,      \
                                              const OpenBoundaries<D>&);
SPH_CHECKS(1)
SPH_CHECKS(2)
SPH_CHECKS(3)
#undef SPH_CHECKS

}  // namespace sph
