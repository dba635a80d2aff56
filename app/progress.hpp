// Progress of a run on stdout. On a terminal, one line redrawn in place (at most 5 times a second):
//
//   [#########-----------]  45.2 %  step 1805  t = 9.04  dt = 0.005  310 steps/s  ETA 3m05s
//
// otherwise (a file, a pipe, CI) a plain line every 5 s in one stable format:
//
//   sph: step 1805 t = 9.04 (45.2 %) dt = 0.005 310 steps/s ETA 185 s
//
// and nothing with --quiet. Percent and ETA are of time.end. The line formatting is inline here
// (pure functions, no allocation beyond the returned string) so that the unit tests need not link
// the app library; the Progress class is in progress.cpp.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace sph::app {

// One reading of the progress of a run.
struct ProgressSample {
  long step = 0;
  double time = 0;              // simulated time
  double dt = 0;                // the last step
  double fraction = 0;          // of time.end, 0..1
  double steps_per_second = 0;  // since the run (or the restart) began
  double eta_seconds = NAN;     // wall seconds to time.end; NaN while not known
};

// The reading at `step`, `time` after `elapsed` wall seconds of a run that began (or was
// restarted) at step0, time0 and ends at t_end. The ETA extrapolates the simulated-time rate.
inline ProgressSample progress_sample(long step, double time, double dt, double t_end, long step0,
                                      double time0, double elapsed) {
  ProgressSample s;
  s.step = step;
  s.time = time;
  s.dt = dt;
  s.fraction = t_end > 0 ? std::clamp(time / t_end, 0.0, 1.0) : 0.0;
  if (elapsed > 0) {
    s.steps_per_second = static_cast<double>(step - step0) / elapsed;
    const double rate = (time - time0) / elapsed;  // simulated time per wall second
    if (rate > 0) s.eta_seconds = std::max(0.0, t_end - time) / rate;
  }
  return s;
}

// "12s", "3m05s", "1h02m" (whole seconds below an hour, whole minutes above); "--" when unknown.
inline std::string format_eta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  char buf[32];
  const long long s = std::llround(seconds);
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    const long long m = std::llround(seconds / 60);
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", m / 60, m % 60);
  }
  return buf;
}

// Steps per second: whole numbers from 100 up, three significant digits below.
inline std::string format_rate(double steps_per_second) {
  char buf[32];
  if (!std::isfinite(steps_per_second) || steps_per_second < 0) return "--";
  if (steps_per_second >= 100)
    std::snprintf(buf, sizeof buf, "%.0f", steps_per_second);
  else
    std::snprintf(buf, sizeof buf, "%.3g", steps_per_second);
  return buf;
}

// "[####------]": `width` cells between the brackets, filled in proportion to `fraction` (a cell
// is filled when wholly reached); "" for width < 1.
inline std::string progress_bar(double fraction, int width) {
  if (width < 1) return "";
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  const int filled = std::min(width, static_cast<int>(std::floor(f * width + 1e-9)));
  std::string s(static_cast<std::size_t>(width) + 2, '-');
  s.front() = '[';
  s.back() = ']';
  std::fill_n(s.begin() + 1, filled, '#');
  return s;
}

// The line printed every 5 s when stdout is not a terminal (no newline):
// "sph: step N t = T (P %) dt = DT S steps/s ETA E s", E in whole seconds or "--".
inline std::string plain_progress_line(const ProgressSample& s) {
  char eta[32];
  if (std::isfinite(s.eta_seconds))
    std::snprintf(eta, sizeof eta, "%.0f", s.eta_seconds);
  else
    std::snprintf(eta, sizeof eta, "--");
  char buf[256];
  std::snprintf(buf, sizeof buf, "sph: step %ld t = %.5g (%.1f %%) dt = %.3g %s steps/s ETA %s s",
                s.step, s.time, 100 * s.fraction, s.dt, format_rate(s.steps_per_second).c_str(),
                eta);
  return buf;
}

// Widest bar of the terminal line.
inline constexpr int kProgressBarMaxWidth = 30;

// The figures of the terminal line: " 45.2 %  step 1805  t = 9.04  dt = 0.005  310 steps/s  ETA
// 3m05s".
inline std::string terminal_figures(const ProgressSample& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%5.1f %%  step %ld  t = %.5g  dt = %.3g  %s steps/s  ETA %s",
                100 * s.fraction, s.step, s.time, s.dt, format_rate(s.steps_per_second).c_str(),
                format_eta(s.eta_seconds).c_str());
  return buf;
}

// The cells of a bar that fits before `figures` characters in `columns` (the last column is left
// free so that the terminal never wraps), at most `at_most`; below 5 there is no bar.
inline int terminal_bar_width(int columns, std::size_t figures,
                              int at_most = kProgressBarMaxWidth) {
  const int fit = std::max(columns, 1) - 1 - static_cast<int>(figures) - 3;
  return std::min(at_most, fit);
}

// The terminal line (no "\r", no newline): the bar, of at most `bar_at_most` cells and as wide as
// fits, then the figures; at most columns - 1 characters (without a bar, the figures cut to fit).
inline std::string terminal_progress_line(const ProgressSample& s, int columns,
                                          int bar_at_most = kProgressBarMaxWidth) {
  std::string figures = terminal_figures(s);
  const int bar = terminal_bar_width(columns, figures.size(), bar_at_most);
  if (bar >= 5) return progress_bar(s.fraction, bar) + ' ' + figures;
  const auto first = figures.find_first_not_of(' ');
  figures.erase(0, first == std::string::npos ? figures.size() : first);
  const auto room = static_cast<std::size_t>(std::max(columns, 1) - 1);
  if (figures.size() > room) figures.resize(room);
  return figures;
}

// The progress display of one run, fed after every step.
class Progress {
 public:
  enum class Mode { kQuiet, kPlain, kTerminal };
  // kQuiet when quiet, kTerminal when `out` is a terminal, kPlain otherwise.
  static Mode choose(bool quiet, std::FILE* out = stdout);

  // A run from step0, time0 (the restart point, or 0) to t_end; the clock starts now.
  Progress(Mode mode, double t_end, long step0, double time0, std::FILE* out = stdout);
  ~Progress();  // ends a bar line left open (without redrawing it)
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // After every step: one clock reading, and a line when one is due (terminal: 0.2 s after the
  // last, plain: 5 s).
  void update(long step, double time, double dt);
  // The end of the run: the bar is redrawn with the last reading and ended with a newline.
  void finish();
  // Erases the bar line (for a message); the next update draws it again.
  void erase();

 private:
  using Clock = std::chrono::steady_clock;
  void draw(const ProgressSample& s);
  ProgressSample sample(Clock::time_point now) const;

  Mode mode_;
  double t_end_;
  long step0_;
  double time0_;
  std::FILE* out_;
  Clock::time_point start_, last_line_;
  bool any_update_ = false;
  long step_ = 0;
  double time_ = 0, dt_ = 0;
  std::size_t drawn_ = 0;  // characters of the bar line on the screen, 0 when none
  int columns_ = 0;        // of the terminal at the last draw
  int bar_ = 0;            // cells of the bar: set when the width changes, then only shrinks
};

// Erases the bar line of the Progress drawing on the terminal, if any, so that a warning or an
// error can be printed (the run's own messages call this).
void erase_progress_line();

}  // namespace sph::app
