#include "equation_of_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

namespace sph {

template <int D>
void EquationOfState<D>::pressure_from_density() {
  const auto& params = c_.params;
  auto& ps = c_.ps;
  const bool multiphase = !params.phases.empty();
  const double c2 = params.sound_speed * params.sound_speed;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    if (params.eos == Eos::Isothermal) {
      ps.p[a] = c2 * ps.rho[a];
    } else {
      const double g = params.tait_gamma;
      const double r0 = multiphase ? phase_rho0(params, ps.phase[a]) : params.rho0;
      ps.p[a] = r0 * c2 / g * (std::pow(ps.rho[a] / r0, g) - 1.0);
    }
  }
  // With a free surface the kernel sums of the particles near it lack the empty side's share, so
  // their density, and Tait's pressure, falls below the reference: a tension that is not there
  // (the surface is at the atmosphere's p = 0). Clipped at zero (bench/results/history-surface.md:
  // the dam break's front runs far ahead without).
  if (params.free_surface)
    for (auto& p : ps.p) p = std::max(p, 0.0);
}

template <int D>
void set_hydrostatic_densities(Particles<D>& ps, const SolverParams<D>& params, double dx) {
  int axis = -1;
  for (int k = 0; k < D; ++k)
    if (params.gravity[k] != 0.0) {
      if (axis >= 0)
        throw std::invalid_argument("a hydrostatic start needs gravity along one axis");
      axis = k;
    }
  // No gravity: rho0 is at rest; along a periodic axis gravity is a drive, not a weight.
  if (axis < 0 || params.sides[axis][0].kind == SideKind::Periodic) return;
  if (params.eos != Eos::Tait)
    throw std::invalid_argument("a hydrostatic start needs the Tait equation of state");
  const double up = params.gravity[axis] < 0 ? 1.0 : -1.0, g = std::abs(params.gravity[axis]);
  // The column of a particle: its lattice indices across gravity.
  auto column = [&](const Vec<D>& x) {
    std::array<long, D> c{};
    for (int k = 0; k < D; ++k)
      c[static_cast<std::size_t>(k)] =
          k == axis ? 0 : std::lround(std::floor((x[k] - params.domain.lo[k]) / dx));
    return c;
  };
  std::map<std::array<long, D>, double> top;
  for (const auto& x : ps.r) {
    auto [it, fresh] = top.try_emplace(column(x), up * x[axis]);
    if (!fresh) it->second = std::max(it->second, up * x[axis]);
  }
  const double c2 = params.sound_speed * params.sound_speed, gamma = params.tait_gamma;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const double depth = top.at(column(ps.r[a])) + 0.5 * dx - up * ps.r[a][axis];
    const double r0 = params.phases.empty() ? params.rho0 : phase_rho0(params, ps.phase[a]);
    ps.rho[a] = r0 * std::pow(1.0 + gamma * g * depth / c2, 1.0 / gamma);
  }
}

template void set_hydrostatic_densities<1>(Particles<1>&, const SolverParams<1>&, double);
template void set_hydrostatic_densities<2>(Particles<2>&, const SolverParams<2>&, double);
template void set_hydrostatic_densities<3>(Particles<3>&, const SolverParams<3>&, double);

template class EquationOfState<1>;
template class EquationOfState<2>;
template class EquationOfState<3>;

}  // namespace sph
