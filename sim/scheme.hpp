// The pressure schemes and equations of state by name: the one table that the solver, the case
// schema, the scene builder and `sph sweep` read.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace sph {

enum class Scheme {
  Wcsph,              // equation of state, no Poisson solve
  Projection,         // divergence projection, eq. (3.4), only
  ProjectionDensity,  // density correction of positions (3.12), then the projection (3.4)
};
enum class Eos {
  Isothermal,  // p = c^2 rho (the paper's 1-D test, p / rho = const)
  Tait,        // p = (rho0 c^2 / gamma) ((rho / rho0)^gamma - 1)
};

struct SchemeName {
  Scheme scheme;
  const char* name;
};
inline constexpr std::array<SchemeName, 3> kSchemeNames{{
    {Scheme::Wcsph, "wcsph"},
    {Scheme::Projection, "projection"},
    {Scheme::ProjectionDensity, "projection-density"},
}};

struct EosName {
  Eos eos;
  const char* name;
};
inline constexpr std::array<EosName, 2> kEosNames{{
    {Eos::Isothermal, "isothermal"},
    {Eos::Tait, "tait"},
}};

// The particle regulariser (sim/particle_shifting.hpp).
enum class Shifting {
  None,     // the paper's method: particles move with the flow only
  Fickian,  // Fickian shifting down the gradient of the particle concentration (Lind et al. 2012)
};
struct ShiftingName {
  Shifting shifting;
  const char* name;
};
inline constexpr std::array<ShiftingName, 2> kShiftingNames{{
    {Shifting::None, "none"},
    {Shifting::Fickian, "fickian"},
}};

inline const char* to_string(Shifting s) {
  for (const auto& n : kShiftingNames)
    if (n.shifting == s) return n.name;
  return "?";
}
inline std::optional<Shifting> parse_shifting(std::string_view name) {
  for (const auto& n : kShiftingNames)
    if (name == n.name) return n.shifting;
  return std::nullopt;
}

inline const char* to_string(Scheme s) {
  for (const auto& n : kSchemeNames)
    if (n.scheme == s) return n.name;
  return "?";
}
inline const char* to_string(Eos e) {
  for (const auto& n : kEosNames)
    if (n.eos == e) return n.name;
  return "?";
}
inline std::optional<Scheme> parse_scheme(std::string_view name) {
  for (const auto& n : kSchemeNames)
    if (name == n.name) return n.scheme;
  return std::nullopt;
}
inline std::optional<Eos> parse_eos(std::string_view name) {
  for (const auto& n : kEosNames)
    if (name == n.name) return n.eos;
  return std::nullopt;
}

}  // namespace sph
