// The run loop's observers: what a run writes and prints, each a part that reads the solver at the
// loop's events and never changes it.
#pragma once

#include "run_options.hpp"

#include "cases/scene.hpp"
#include "io/config.hpp"
#include "sim/solver.hpp"

#include <chrono>
#include <filesystem>
#include <string>

namespace sph::app {

// What every observer may know about the run, fixed before the first step.
template <int D>
struct RunContext {
  const io::Config& cfg;  // the resolved case
  const cases::Scene<D>& scene;
  const RunOptions& options;
  std::filesystem::path out;  // the output folder
  bool restarted = false;     // continues a checkpoint, whose state the run that saved it output
  std::chrono::steady_clock::time_point start;  // when the run began (before the scene was built)

  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
};

// How a run ended, when not by a blow-up.
struct RunEnd {
  std::string reason = "end time reached";  // or "steady state: ...", "interrupted by SIGINT", ...
  int interrupted_by = 0;  // the signal that stopped the run (interrupt.hpp), 0 if none
  bool interrupted() const { return interrupted_by != 0; }
};

// The loop calls each observer in the order of its list, event by event: on_start then (on a
// fresh run) on_output for the state the run starts from; after every step on_step then, when the
// step landed on an output instant, on_output; before a step shortened only to land on the end time
// (an instant a longer run does not land on) on_end_step; after the last step on_output (unless
// that state was output already) then on_finish; or on_blow_up when a step failed its checks.
template <int D>
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_start(const Solver<D>&) {}
  virtual void on_step(const Solver<D>&, double /*dt*/) {}
  virtual void on_output(const Solver<D>&) {}
  virtual void on_end_step(const Solver<D>&) {}
  virtual void on_finish(const Solver<D>&, const RunEnd&) {}
  virtual void on_blow_up(const Solver<D>&, const BlowUp&) {}
};

}  // namespace sph::app
