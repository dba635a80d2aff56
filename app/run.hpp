// The run loop and the commands of the `sph` program.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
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

struct RunOptions {
  std::filesystem::path case_file;
  std::optional<std::filesystem::path> out_dir;
  std::vector<std::string> overrides;  // --set key=value
  bool quiet = false;
  bool render = true;  // --no-render turns frames and charts off
  std::optional<std::filesystem::path> restart;  // --restart checkpoint.h5: continue that run
};

int run(const RunOptions& options);
int check(const RunOptions& options);
// Prints the case-file format documentation (Markdown), generated from the schema.
std::string case_format_markdown();

}  // namespace sph::app
