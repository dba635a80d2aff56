#include "cli.hpp"

#include "progress.hpp"

#include "io/config.hpp"
#include "io/output.hpp"
#include "render/render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace sph::app {
namespace {

void message(const char* kind, const std::string& msg) {
  erase_progress_line();
  std::fflush(stdout);
  fmt::print(stderr, "sph: {}: {}\n", kind, msg);
}

// The name without its leading dashes ("--out" -> "out").
std::string bare(const std::string& s) {
  return s.substr(std::min(s.find_first_not_of('-'), s.size()));
}

}  // namespace

std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string w = bare(word);
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::string b = bare(c);
    const std::size_t reach = std::max<std::size_t>(2, std::max(w.size(), b.size()) / 3);
    const bool prefix = std::min(w.size(), b.size()) >= 3 && (w.starts_with(b) || b.starts_with(w));
    std::size_t d = io::edit_distance(w, b);
    if (d > reach && !prefix) continue;
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

void error(const std::string& msg) { message("error", msg); }
void warn(const std::string& msg) { message("warning", msg); }
void hint(const std::string& msg) { message("hint", msg); }

int guarded(const std::function<int()>& command, const GuardOptions& options) {
  try {
    return command();
  } catch (const CommandError& e) {
    error(e.what());
  } catch (const io::CaseError& e) {
    error(e.what());
  } catch (const io::IoError& e) {
    error(e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    if (!options.filesystem_is_input) {
      error(fmt::format("internal error: {}", e.what()));
      return kInternalError;
    }
    error(e.what());
  } catch (const render::RenderError& e) {
    error(fmt::format("rendering failed: {}{}", e.what(), options.render_advice));
    return kInternalError;
  } catch (const std::exception& e) {
    error(fmt::format("internal error: {}", e.what()));
    return kInternalError;
  }
  return kBadInput;
}

}  // namespace sph::app
