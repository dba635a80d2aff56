#include "pressure_schemes.hpp"

#include "equation_of_state.hpp"
#include "mesh_corrections.hpp"

namespace sph {

template <int D>
std::unique_ptr<PressureScheme<D>> make_pressure_scheme(const SchemeContext<D>& context) {
  if (context.params.scheme == Scheme::Wcsph) return std::make_unique<EquationOfState<D>>(context);
  return std::make_unique<MeshCorrections<D>>(context);
}

template std::unique_ptr<PressureScheme<1>> make_pressure_scheme(const SchemeContext<1>&);
template std::unique_ptr<PressureScheme<2>> make_pressure_scheme(const SchemeContext<2>&);
template std::unique_ptr<PressureScheme<3>> make_pressure_scheme(const SchemeContext<3>&);

}  // namespace sph
