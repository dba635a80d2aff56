// A solver's restart state to and from a checkpoint: the particle fields by the list of
// sim/particles.hpp, the counters and the open boundaries' state by name.
#include "io/checkpoint_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <type_traits>

namespace sph::io {
namespace {

// Checkpoint datasets hold vectors flattened particle-major (n*D values).
template <int D, class Values, class Flat>
void flatten(const Values& from, Flat& to) {
  using V = typename Values::value_type;
  if constexpr (requires { V::RowsAtCompileTime; }) {
    to.resize(from.size() * D);
    for (std::size_t a = 0; a < from.size(); ++a)
      for (int k = 0; k < D; ++k) to[a * D + static_cast<std::size_t>(k)] = from[a][k];
  } else {
    to.assign(from.begin(), from.end());
  }
}

template <int D, class Flat, class Values>
void unflatten(const Flat& from, std::size_t n, Values& to) {
  using V = typename Values::value_type;
  to.resize(n, zero_value<V>());
  if constexpr (requires { V::RowsAtCompileTime; }) {
    for (std::size_t a = 0; a < n; ++a)
      for (int k = 0; k < D; ++k) to[a][k] = from[a * D + static_cast<std::size_t>(k)];
  } else {
    std::copy(from.begin(), from.begin() + static_cast<std::ptrdiff_t>(n), to.begin());
  }
}

double scalar_or_zero(const Checkpoint& c, const char* name) {
  const auto it = c.scalars.find(name);
  return it == c.scalars.end() ? 0.0 : it->second;
}

}  // namespace

template <int D>
Checkpoint to_checkpoint(const SolverState<D>& state, const std::string& scene,
                         const std::string& case_text) {
  Checkpoint c;
  c.dimension = D;
  c.scene = scene;
  c.case_text = case_text;
  c.program_version = "sph " SPH_VERSION;
  c.time = state.time;
  c.step = state.step;
  c.dt = state.last_dt;
  const Particles<D>& ps = state.particles;
  for_each_field(ps, c, [](const FieldInfo& f, const auto& from, auto& to) {
    if (f.checkpoint != nullptr) flatten<D>(from, to);  // derived fields are not saved
  });
  c.next_id = ps.size() ? *std::max_element(ps.id.begin(), ps.id.end()) + 1 : 0;
  c.scalars["wall_reflections"] = static_cast<double>(state.wall_reflections);
  c.scheme_state = state.scheme_state;
  if (state.open_boundaries) {  // the inlet state: slots, mass counters, ids, random numbers
    const OpenBoundaryState& ob = *state.open_boundaries;
    c.solver_state = ob.slot_volume;
    c.scalars["mass_in"] = ob.mass_in;
    c.scalars["mass_out"] = ob.mass_out;
    c.next_id = std::max(c.next_id, ob.next_id);
    c.rng_state = ob.rng;
  }
  return c;
}

template <int D>
SolverState<D> state_from_checkpoint(const Checkpoint& c, const std::filesystem::path& file,
                                     const std::string& scene, const std::string& case_origin) {
  if (c.dimension != D)
    throw IoError(fmt::format("checkpoint '{}': a {}-D run, but the case '{}' is {}-D",
                              file.string(), c.dimension, case_origin, D));
  if (c.scene != scene)
    throw IoError(fmt::format("checkpoint '{}': saved by scene '{}', not '{}' ({})", file.string(),
                              c.scene, scene, case_origin));
  SolverState<D> state;
  for_each_field(c, state.particles, [&](const FieldInfo& f, const auto& from, auto& to) {
    if (f.checkpoint != nullptr)
      unflatten<D>(from, c.size(), to);
    else
      to.assign(c.size(), zero_value<typename std::decay_t<decltype(to)>::value_type>());
  });
  state.time = c.time;
  state.step = c.step;
  state.last_dt = c.dt;
  state.wall_reflections = static_cast<long>(scalar_or_zero(c, "wall_reflections"));
  state.scheme_state = c.scheme_state;
  if (!c.rng_state.empty()) {
    OpenBoundaryState ob;
    ob.slot_volume = c.solver_state;
    ob.mass_in = scalar_or_zero(c, "mass_in");
    ob.mass_out = scalar_or_zero(c, "mass_out");
    ob.next_id = c.next_id;
    ob.rng = c.rng_state;
    state.open_boundaries = std::move(ob);
  }
  return state;
}

IoError restart_error(const StateMismatch& e, const std::filesystem::path& file,
                      const std::string& case_origin) {
  if (e.reason == StateMismatch::Reason::NoOpenBoundaryState)
    return IoError(fmt::format("checkpoint '{}': {}, but the case '{}' has open boundaries",
                               file.string(), e.what(), case_origin));
  return IoError(fmt::format("checkpoint '{}': {}", file.string(), e.what()));
}

#define SPH_INSTANTIATE(D)                                                        \
  template Checkpoint to_checkpoint<D>(const SolverState<D>&, const std::string&, \
                                       const std::string&);                       \
  template SolverState<D> state_from_checkpoint<D>(                               \
      const Checkpoint&, const std::filesystem::path&, const std::string&, const std::string&);
SPH_INSTANTIATE(1)
SPH_INSTANTIATE(2)
SPH_INSTANTIATE(3)
#undef SPH_INSTANTIATE

}  // namespace sph::io
