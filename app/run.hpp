// `sph run` and `sph check`: a case file run (run_loop.hpp, run_observers.hpp) or checked.
#pragma once

#include "cli.hpp"
#include "run_options.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sph::app {

int run(const RunOptions& options);
int check(const RunOptions& options);
// Prints the case-file format documentation (Markdown), generated from the schema.
std::string case_format_markdown();

}  // namespace sph::app
