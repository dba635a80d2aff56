// The golden tests: every reference file <name>.ref in tests/golden/ is compared with a fresh run
// of its case cases/<name>.toml. With SPH_GOLDEN_REGENERATE=1 the references are written instead
// (tests/golden/README.md); with SPH_GOLDEN_EXACT=1 only a bit-exact match passes. SPH_GOLDEN_DIR
// replaces the directory (the test that the driver fails without references uses an empty one).
#include "golden.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace sph::golden {
namespace {

std::filesystem::path golden_dir() {
  if (const char* d = std::getenv("SPH_GOLDEN_DIR"); d && *d) return d;
  return SPH_GOLDEN_SOURCE_DIR;
}

bool env_is_1(const char* name) {
  const char* v = std::getenv(name);
  return v && std::string(v) == "1";
}

bool regenerating() { return env_is_1("SPH_GOLDEN_REGENERATE"); }

// Compare: one test per reference file; regenerate: one per case file.
std::vector<std::string> test_names() {
  return regenerating() ? case_names(golden_dir()) : reference_names(golden_dir());
}

// An empty set of references is a failure, not a vacuous pass; so is a case without its
// reference or a reference without its case.
TEST(Golden, ReferencesFound) {
  if (regenerating()) {
    EXPECT_FALSE(case_names(golden_dir()).empty()) << "no cases in " << golden_dir() / "cases";
    return;
  }
  const std::string why = check_reference_set(golden_dir());
  EXPECT_TRUE(why.empty()) << why;
}

class GoldenCase : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenCase, MatchesReference) {
  const std::string name = GetParam();
  if (regenerating()) {
    const Reference ref = regenerate(golden_dir(), name, 1e-12);
    std::cout << "wrote " << name << ".ref: " << ref.blocks[0].ids.size() << " / "
              << ref.blocks[1].ids.size() << " particles, steps " << ref.steps << "\n";
    return;
  }
  const Comparison cmp = check(golden_dir(), name);
  std::cout << name << ":\n" << cmp.report();
  EXPECT_TRUE(cmp.passed()) << name << ".ref does not match its case's run (report above)";
  // SPH_GOLDEN_EXACT=1 (a restructuring): nothing but the same bits passes.
  if (env_is_1("SPH_GOLDEN_EXACT")) {
    EXPECT_TRUE(cmp.exact()) << name << ": not bit-exact (report above)";
  }
  RecordProperty("bit_exact", cmp.exact() ? "yes" : "no");
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (auto& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(References, GoldenCase, ::testing::ValuesIn(test_names()), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(GoldenCase);  // Golden.ReferencesFound fails then

}  // namespace
}  // namespace sph::golden
