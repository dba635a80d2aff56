// The complete restart state of a Solver as one value: what a checkpoint holds and a restarted
// run is built from, so that it takes the same steps bit for bit.
#pragma once

#include "open_boundaries.hpp"  // OpenBoundaryState
#include "particles.hpp"

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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
  // What the pressure scheme carries between steps (PressureScheme::carried_state; empty: none).
  std::vector<double> scheme_state;
};

// Thrown by the Solver constructor from a state when a saved state cannot continue the run of the
// scene's solver: the scene has open boundaries but the state holds none, or their state does not
// fit the scene's.
class StateMismatch : public std::runtime_error {
 public:
  enum class Reason { NoOpenBoundaryState, OpenBoundaryState, SchemeState };
  StateMismatch(Reason reason, const std::string& what)
      : std::runtime_error(what), reason(reason) {}
  Reason reason;
};

}  // namespace sph
