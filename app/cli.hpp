// What every `sph` command shares: its messages on stderr, its exit statuses, the mapping of
// exceptions to them and the choice of the template instance for the case's dimension.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sph::app {

// Exit statuses of `sph`, distinct so that scripts can tell failures apart.
enum ExitStatus : int {
  kOk = 0,
  kInternalError = 1,
  kBadInput = 2,     // case file, override, output folder or checkpoint refused
  kBlowUp = 3,       // the run became unstable and was stopped
  kInterrupted = 4,  // SIGINT / SIGTERM
};

// "sph: error: MSG", "sph: warning: MSG", "sph: hint: MSG" on stderr, each on a line of its own:
// a progress bar on the terminal is erased first and stdout flushed, so that the message stands
// where it belongs among the lines printed before it.
void error(const std::string& msg);
void warn(const std::string& msg);
void hint(const std::string& msg);

// The candidate nearest to `word` for a "did you mean" (command-line options: "--outdir" gives
// "--out"): the smallest edit distance within a typo's reach (two edits, a third of a long name),
// or a candidate that `word` starts with or that starts with `word`; "" when none is near.
std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates);

// A user-facing problem of a command's arguments or files: one error line, exit kBadInput.
class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How guarded() words and maps what the commands differ in.
struct GuardOptions {
  // Appended to "rendering failed: ..." (sph run: how to do without the renderer).
  const char* render_advice = "";
  // std::filesystem errors are the user's (a folder that cannot be read) rather than internal.
  bool filesystem_is_input = false;
};

// Runs the command (returning an ExitStatus) and maps what it throws to one error line and an
// exit status: refused input (CommandError, io::CaseError, io::IoError) kBadInput, a failed
// renderer and anything else kInternalError.
int guarded(const std::function<int()>& command, const GuardOptions& options = {});

// f(std::integral_constant<int, D>{}) for D = dim: 1, 2, or 3 (the schema allows no other).
template <class F>
decltype(auto) with_dimension(int dim, F&& f) {
  switch (dim) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    default:
      return f(std::integral_constant<int, 3>{});
  }
}

}  // namespace sph::app
