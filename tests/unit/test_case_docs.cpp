// The case-file documentation cannot drift from the code: cases/README.md is the schema's own
// Markdown, and every shipped case file loads against the schema.
#include "cases/scene.hpp"
#include "cases/schema.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace sph::cases {
namespace {

const std::filesystem::path kSource = SPH_SOURCE_DIR;

TEST(CaseDocs, ReadmeIsGeneratedFromTheSchema) {
  std::ifstream in(kSource / "cases" / "README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), case_format_markdown()) << "cases/README.md is stale: regenerate it with "
                                                 "`build/release/app/sph docs > cases/README.md`";
}

TEST(CaseDocs, EveryShippedCaseLoadsAndBuilds) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(kSource / "cases")) {
    if (e.path().extension() != ".toml") continue;
    ++count;
    SCOPED_TRACE(e.path().string());
    const auto cfg = io::Config::load(e.path(), case_schema());
    const auto dim = cfg.get_int("case.dimension");
    const std::size_t n =
        dim == 1 ? build_scene<1>(cfg).particles.size() : build_scene<2>(cfg).particles.size();
    EXPECT_GT(n, 0u);
  }
  EXPECT_GE(count, 6);
}

}  // namespace
}  // namespace sph::cases
