#include "cli.hpp"

#include "progress.hpp"

#include "io/config.hpp"
#include "io/output.hpp"
#include "render/render.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

namespace sph::app {
namespace {

void message(const char* kind, const std::string& msg) {
  erase_progress_line();
  std::fflush(stdout);
  fmt::print(stderr, "sph: {}: {}\n", kind, msg);
}

}  // namespace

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
