// Helpers for validation tests: run a case file through the real run loop into a fresh folder and
// read back what it wrote.
#pragma once

#include "app/run.hpp"
#include "io/output.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <unistd.h>

#include <cstring>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace sph::testing {

inline std::filesystem::path source_dir() { return SPH_SOURCE_DIR; }

// A fresh, empty output folder under the build tree for one test.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "sph-validation" / name;
  std::filesystem::remove_all(dir);
  return dir;
}

inline int run_case(const std::string& case_file, const std::filesystem::path& out,
                    std::vector<std::string> overrides = {}, bool render = false,
                    const std::optional<std::filesystem::path>& restart = std::nullopt) {
  app::RunOptions o;
  o.case_file = source_dir() / "cases" / case_file;
  o.out_dir = out;
  o.overrides = std::move(overrides);
  o.quiet = true;
  o.render = render;
  o.restart = restart;
  return app::run(o);
}

// Starts the `sph` program (SPH_BINARY) with `args` as a child: stdin from /dev/null, stdout and
// stderr into the given files, in `cwd` if not empty, with SIGINT and SIGTERM at their default
// actions and unblocked whatever the test runner set. Returns the pid, or -1 with `error` set.
inline pid_t spawn_sph(const std::vector<std::string>& args, const std::filesystem::path& out,
                       const std::filesystem::path& err, const std::filesystem::path& cwd,
                       std::string& error) {
  std::vector<std::string> argv_s{SPH_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  sigset_t dfl;
  sigemptyset(&dfl);
  sigaddset(&dfl, SIGINT);
  sigaddset(&dfl, SIGTERM);
  posix_spawnattr_setsigdefault(&at, &dfl);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&at, &none);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, &at, argv.data(), environ);
  posix_spawnattr_destroy(&at);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    error = std::string("posix_spawn ") + SPH_BINARY + ": " + std::strerror(rc);
    return -1;
  }
  return pid;
}

// The summary.csv of the run in `out` as a map key -> value.
inline std::map<std::string, double> read_summary(const std::filesystem::path& out) {
  return io::read_summary(out / "summary.csv");
}

}  // namespace sph::testing
