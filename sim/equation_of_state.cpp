#include "equation_of_state.hpp"

#include <cmath>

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
}

template class EquationOfState<1>;
template class EquationOfState<2>;
template class EquationOfState<3>;

}  // namespace sph
