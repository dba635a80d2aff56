// The pressure schemes by name: the strategy that SolverParams::scheme names (the equation of
// state for wcsph, the auxiliary-mesh corrections for projection and projection-density).
#pragma once

#include "pressure_scheme.hpp"

#include <memory>

namespace sph {

// The scheme context.params.scheme names, working on `context`.
template <int D>
std::unique_ptr<PressureScheme<D>> make_pressure_scheme(const SchemeContext<D>& context);

}  // namespace sph
