// The complete restart state of a Solver as one value: what a checkpoint holds and a restarted
// run is built from, so that it takes the same steps bit for bit.
#pragma once

#include "particles.hpp"
#include "solver.hpp"  // Solver, SolverParams, OpenBoundaryState

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace sph {

template <int D>
struct SolverState {
  Particles<D> particles;
  double time = 0.0;
  long step = 0;              // steps taken
  double last_dt = 0.0;       // the last step taken
  long wall_reflections = 0;  // particles reflected back into the domain since the start
  // The state of the inlets and outlets; empty for a scene without open boundaries.
  std::optional<OpenBoundaryState> open_boundaries;
};

// Thrown by make_solver when a saved state cannot continue the run of the scene's solver: the
// scene has open boundaries but the state holds none, or their state does not fit the scene's.
class StateMismatch : public std::runtime_error {
 public:
  enum class Reason { NoOpenBoundaryState, OpenBoundaryState };
  StateMismatch(Reason reason, const std::string& what)
      : std::runtime_error(what), reason(reason) {}
  Reason reason;
};

// The restart state of `s`.
template <int D>
SolverState<D> solver_state(const Solver<D>& s) {
  SolverState<D> state;
  state.particles = s.particles();
  state.time = s.time();
  state.step = s.step_count();
  state.last_dt = s.last_dt();
  state.wall_reflections = s.wall_reflections();
  if (s.has_open_boundaries()) state.open_boundaries = s.open_boundary_state();
  return state;
}

// A solver of `params` that continues from `state`. Throws std::invalid_argument as the Solver
// constructor does for unusable parameters, and StateMismatch if the scene has open boundaries
// and the state has none or no random-number state (Reason::NoOpenBoundaryState), or one that does
// not fit, e.g. another
// number of inlet slots (Reason::OpenBoundaryState, with the solver's message). The open-boundary
// state of a scene without open boundaries is ignored.
template <int D>
std::unique_ptr<Solver<D>> make_solver(const SolverParams<D>& params, SolverState<D> state) {
  auto s = std::make_unique<Solver<D>>(params, std::move(state.particles), state.time, state.step);
  s->restore_counters(state.last_dt, state.wall_reflections);
  if (s->has_open_boundaries()) {
    if (!state.open_boundaries || state.open_boundaries->rng.empty()) {
      throw StateMismatch(StateMismatch::Reason::NoOpenBoundaryState,
                          "holds no inlet state (random-number state)");
    }
    try {
      s->restore_open_boundary_state(*state.open_boundaries);
    } catch (const std::invalid_argument& e) {
      throw StateMismatch(StateMismatch::Reason::OpenBoundaryState, e.what());
    }
  }
  return s;
}

}  // namespace sph
