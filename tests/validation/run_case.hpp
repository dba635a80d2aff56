// Helpers for validation tests: run a case file through the real run loop into a fresh folder and
// read back what it wrote.
#pragma once

#include "app/run.hpp"
#include "io/output.hpp"

#include <gtest/gtest.h>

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

// summary.csv as a map key -> value.
inline std::map<std::string, double> read_summary(const std::filesystem::path& out) {
  std::map<std::string, double> m;
  std::ifstream in(out / "summary.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    m[line.substr(0, comma)] = std::stod(line.substr(comma + 1));
  }
  return m;
}

}  // namespace sph::testing
