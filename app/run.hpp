// `sph run` and `sph check`: a case file run (run_loop.hpp, run_observers.hpp) or checked.
#pragma once

#include "cli.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sph::app {

struct RunOptions {
  std::filesystem::path case_file;
  std::optional<std::filesystem::path> out_dir;
  std::vector<std::string> overrides;  // --set key=value
  bool quiet = false;
  bool render = true;                            // --no-render turns frames and charts off
  std::optional<std::filesystem::path> restart;  // --restart checkpoint.h5: continue that run
};

int run(const RunOptions& options);
int check(const RunOptions& options);
// Prints the case-file format documentation (Markdown), generated from the schema.
std::string case_format_markdown();

}  // namespace sph::app
