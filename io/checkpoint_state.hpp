// A solver's restart state (sim/solver_state.hpp) to and from a checkpoint (io/checkpoint.hpp).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include "io/checkpoint.hpp"
#include "sim/solver.hpp"

namespace sph::io {

// The checkpoint of `state`, saved by the scene named `scene` (case.name) whose fully resolved
// case is `case_text`; program_version is this program's ("sph <project version>").
template <int D>
Checkpoint to_checkpoint(const SolverState<D>& state, const std::string& scene,
                         const std::string& case_text);

// The state saved in `c`, read from `file`. Throws IoError("checkpoint '<file>': ...") naming the
// case (`case_origin`, e.g. its file) unless `c` is a D-dimensional run of the scene `scene`.
// The open-boundary state is present when the checkpoint holds a random-number state.
template <int D>
SolverState<D> state_from_checkpoint(const Checkpoint& c, const std::filesystem::path& file,
                                     const std::string& scene, const std::string& case_origin);

// The IoError of a checkpoint (`file`) whose state does not fit the case (`case_origin`).
IoError restart_error(const StateMismatch& e, const std::filesystem::path& file,
                      const std::string& case_origin);

// A solver of `params` continuing the run saved in `c` (read from `file`): state_from_checkpoint
// then the Solver constructor from the state, the state's mismatches with the scene as IoErrors
// (restart_error). Throws std::invalid_argument as the Solver constructor does for unusable
// parameters.
template <int D>
std::unique_ptr<Solver<D>> restart_solver(const SolverParams<D>& params, const Checkpoint& c,
                                          const std::filesystem::path& file,
                                          const std::string& scene,
                                          const std::string& case_origin) {
  SolverState<D> state = state_from_checkpoint<D>(c, file, scene, case_origin);
  try {
    return std::make_unique<Solver<D>>(params, std::move(state));
  } catch (const StateMismatch& e) {
    throw restart_error(e, file, case_origin);
  }
}

}  // namespace sph::io
