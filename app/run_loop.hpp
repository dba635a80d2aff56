// The run loop: steps the solver from its state to the scene's end time (or a stop) and tells the
// observers (observers.hpp) what happened.
#pragma once

#include "interrupt.hpp"
#include "observers.hpp"
#include "steady_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace sph::app {

// Schedules events every `interval` of simulated time and/or every `every` steps.
// The instants are whole multiples of the interval from t = 0, computed the same way whether the
// run started at 0 or was restarted, so a restarted run takes the same steps.
struct Schedule {
  double interval = 0;
  long every = 0;
  double next_time = 0;
  // The first multiple of the interval after t (t itself excluded, up to a tolerance tol).
  double next_after(double t, double tol) const {
    double k = std::floor((t + tol) / interval) + 1;
    while (k * interval <= t + tol) ++k;
    return k * interval;
  }
  void start(double t) { next_time = interval > 0 ? next_after(t, 1e-12 * interval) : INFINITY; }
  bool due(double t, long step, double dt) {
    bool d = every > 0 && step % every == 0;
    if (interval > 0 && t >= next_time - 1e-9 * dt) {
      d = true;
      next_time = next_after(t, 1e-9 * dt);
    }
    return d;
  }
};

// The output instants: every output.every steps, the multiples of output.interval and the
// analysis' own instants. The steps are shortened to land exactly on them and on the end time.
class OutputInstants {
 public:
  OutputInstants(const io::Config& cfg, std::vector<double> analysis_times, double t_end)
      : outputs_{cfg.get_float("output.interval"), static_cast<long>(cfg.get_int("output.every"))},
        extra_(std::move(analysis_times)),
        t_end_(t_end) {
    std::sort(extra_.begin(), extra_.end());
  }
  void start(double time) { outputs_.start(time); }

  // The step dt from `time`, shortened so as not to pass the next instant or the end time.
  double clip(double time, double dt) {
    double instant = INFINITY;  // the next output or analysis instant
    while (next_extra_ < extra_.size() && extra_[next_extra_] <= time * (1 + 1e-12)) ++next_extra_;
    if (next_extra_ < extra_.size()) instant = extra_[next_extra_];
    if (outputs_.interval > 0) instant = std::min(instant, outputs_.next_time);
    const double target = std::min(t_end_, instant), natural = dt;
    if (time + dt > target * (1 - 1e-12)) dt = target - time;
    shortened_for_end_ = dt != natural && t_end_ < instant;
    return dt;
  }
  // Whether the last clip() changed the step only to land on the end time, which a longer run
  // (a later time.end) does not land on.
  bool shortened_for_end() const { return shortened_for_end_; }
  // Whether the state after a step of dt, at `time` and `step`, is an output instant.
  bool due(double time, long step, double dt) {
    bool d = outputs_.due(time, step, dt);
    if (next_extra_ < extra_.size() &&
        std::abs(time - extra_[next_extra_]) <= 1e-9 * std::max(1.0, t_end_))
      d = true;
    if (d) last_output_step_ = step;
    return d;
  }
  // Whether the state of `step` is still to be output (the first and the last state); from now on
  // it counts as output.
  bool claim(long step) {
    if (step == last_output_step_) return false;
    last_output_step_ = step;
    return true;
  }
  double interval() const { return outputs_.interval; }

 private:
  Schedule outputs_;
  std::vector<double> extra_;  // sorted
  std::size_t next_extra_ = 0;
  double t_end_;
  long last_output_step_ = -1;
  bool shortened_for_end_ = false;
};

// The steady-state stop: the drift rate of the kinetic energy over the last K samples
// (SteadyWindow), sampled at every output interval (or a hundredth of the run) from the state the
// loop starts from, below scene.steady_tolerance.
template <int D>
class SteadyState {
 public:
  SteadyState(double tolerance, double output_interval, double t_end, const Solver<D>& s)
      : tol_(tolerance),
        every_(output_interval > 0 ? output_interval : t_end / 100),
        next_(s.time() + every_) {
    if (tol_ > 0) window_.add(s.time(), s.diagnostics().kinetic_energy);
  }

  // The stop reason once the state after a step is steady.
  std::optional<std::string> reached(const Solver<D>& s) {
    if (!(tol_ > 0 && s.time() >= next_)) return std::nullopt;
    next_ += every_;
    const double rate = window_.add(s.time(), s.diagnostics().kinetic_energy);
    if (rate >= 0 && rate < tol_)
      return fmt::format("steady state: KE drift over the last {} samples {:.3g} < {:.3g}",
                         SteadyWindow::kSamples, rate, tol_);
    return std::nullopt;
  }

 private:
  double tol_, every_, next_;
  SteadyWindow window_;
};

// Steps the solver until the scene's end time, time.max_steps, a steady state or an interrupt
// (SIGINT, SIGTERM: checked before every step), notifying the observers in their order. Returns
// kOk, kInterrupted or kBlowUp.
template <int D>
int run_loop(Solver<D>& solver, const RunContext<D>& ctx, OutputInstants& instants,
             const std::vector<RunObserver<D>*>& observers) {
  const Solver<D>& s = solver;  // what the observers see
  instants.start(s.time());
  const bool first_output = instants.claim(s.step_count()) && !ctx.restarted;
  for (auto* o : observers) {
    o->on_start(s);
    if (first_output) o->on_output(s);
  }
  const double t_end = ctx.scene.end_time;
  SteadyState<D> steady(ctx.scene.steady_tolerance, instants.interval(), t_end, s);
  RunEnd end;
  try {
    while (s.time() < t_end * (1 - 1e-12)) {
      if ((end.interrupted_by = interrupt_signal()) != 0) {
        end.reason = "interrupted by " + interrupt_source(end.interrupted_by);
        break;
      }
      if (ctx.scene.max_steps > 0 && s.step_count() >= ctx.scene.max_steps) {
        end.reason = "time.max_steps reached";
        break;
      }
      const double dt = instants.clip(s.time(), s.next_dt());
      if (instants.shortened_for_end())
        for (auto* o : observers) o->on_end_step(s);
      solver.step(dt);
      const bool output = instants.due(s.time(), s.step_count(), dt);
      for (auto* o : observers) {
        o->on_step(s, dt);
        if (output) o->on_output(s);
      }
      if (auto reason = steady.reached(s)) {
        end.reason = *reason;
        break;
      }
    }
    solver.check_density();  // the final state (every step checks the state it starts from)
  } catch (const BlowUp& b) {
    for (auto* o : observers) o->on_blow_up(s, b);
    return kBlowUp;
  }
  const bool last_output = instants.claim(s.step_count());
  for (auto* o : observers) {
    if (last_output) o->on_output(s);
    o->on_finish(s, end);
  }
  return end.interrupted() ? kInterrupted : kOk;
}

}  // namespace sph::app
