// What `sph run` is asked to do: the case, the output folder, the overrides and the flags.
#pragma once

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
  bool overwrite = false;  // --overwrite: replace the project's files of an earlier run in out_dir
  bool render = true;      // --no-render turns frames and charts off
  std::optional<std::filesystem::path> restart;  // --restart checkpoint.h5: continue that run
  bool force_restart = false;  // --force-restart: even with a case that changes the run
};

}  // namespace sph::app
