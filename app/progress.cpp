#include "progress.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>

namespace sph::app {
namespace {

constexpr double kTerminalInterval = 0.2;  // s between redraws of the bar
constexpr double kPlainInterval = 5.0;     // s between plain lines

// The Progress whose bar line is on the terminal (at most one: runs in parallel are quiet).
std::atomic<Progress*> g_drawing{nullptr};

int terminal_columns(std::FILE* out) {
  winsize w{};
  if (::ioctl(::fileno(out), TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  return 80;
}

double seconds_between(std::chrono::steady_clock::time_point a,
                       std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

Progress::Mode Progress::choose(bool quiet, std::FILE* out) {
  if (quiet) return Mode::kQuiet;
  return ::isatty(::fileno(out)) ? Mode::kTerminal : Mode::kPlain;
}

Progress::Progress(Mode mode, double t_end, long step0, double time0, std::FILE* out)
    : mode_(mode),
      t_end_(t_end),
      step0_(step0),
      time0_(time0),
      out_(out),
      start_(Clock::now()),
      last_line_(start_),
      step_(step0),
      time_(time0) {}

Progress::~Progress() {
  if (drawn_ > 0) {
    std::fputc('\n', out_);
    std::fflush(out_);
    drawn_ = 0;
  }
  Progress* self = this;
  g_drawing.compare_exchange_strong(self, nullptr);
}

ProgressSample Progress::sample(Clock::time_point now) const {
  return progress_sample(step_, time_, dt_, t_end_, step0_, time0_, seconds_between(start_, now));
}

void Progress::update(long step, double time, double dt) {
  if (mode_ == Mode::kQuiet) return;
  step_ = step;
  time_ = time;
  dt_ = dt;
  const auto now = Clock::now();
  if (mode_ == Mode::kPlain) {
    if (seconds_between(last_line_, now) < kPlainInterval) return;
    last_line_ = now;
    std::fprintf(out_, "%s\n", plain_progress_line(sample(now)).c_str());
    std::fflush(out_);
    return;
  }
  if (any_update_ && seconds_between(last_line_, now) < kTerminalInterval) return;
  any_update_ = true;
  last_line_ = now;
  draw(sample(now));
}

void Progress::draw(const ProgressSample& s) {
  // The bar keeps its width from one draw to the next (a few cells of slack for the figures to
  // grow), narrowing only when the figures would not fit otherwise.
  const int columns = terminal_columns(out_);
  const std::size_t figures = terminal_figures(s).size();
  if (columns != columns_) {
    columns_ = columns;
    bar_ = terminal_bar_width(columns, figures + 6);
  }
  bar_ = std::min(bar_, terminal_bar_width(columns, figures));
  const std::string line = terminal_progress_line(s, columns, bar_);
  // Spaces over what is left of a longer line drawn before.
  const std::size_t pad = drawn_ > line.size() ? drawn_ - line.size() : 0;
  std::fprintf(out_, "\r%s%*s", line.c_str(), static_cast<int>(pad), "");
  if (pad > 0) std::fprintf(out_, "\r%s", line.c_str());
  std::fflush(out_);
  drawn_ = std::max<std::size_t>(line.size(), 1);
  g_drawing.store(this);
}

void Progress::finish() {
  if (mode_ != Mode::kTerminal || !any_update_) return;
  draw(sample(Clock::now()));
  std::fputc('\n', out_);
  std::fflush(out_);
  drawn_ = 0;
  any_update_ = false;  // a later update starts a new line
}

void Progress::erase() {
  if (drawn_ == 0) return;
  std::fprintf(out_, "\r%*s\r", static_cast<int>(drawn_), "");
  std::fflush(out_);
  drawn_ = 0;
}

void erase_progress_line() {
  if (Progress* p = g_drawing.load()) p->erase();
}

}  // namespace sph::app
