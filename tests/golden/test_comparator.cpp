// Tests of the golden comparator itself, so that the golden tests cannot pass vacuously: a change
// of one value by 1e-9 relative fails its field, a malformed reference or a run with other
// particles is an error, and a directory without references is a failure.
#include "golden.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sph::golden {
namespace {

const std::filesystem::path kDir = SPH_GOLDEN_SOURCE_DIR;
const std::string kName = "wcsph-cavity";  // any reference serves; this one is 2-D, 400 rows

Reference reference() { return load_reference(kDir / (kName + ".ref")); }

// The text of the reference with data row `n` (from 0) of the first block removed or replaced.
std::string edit_row(const std::string& text, std::size_t n, const std::string* replacement) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  std::size_t row = 0;
  int columns_seen = 0;
  bool first_rows = false;
  while (std::getline(in, line)) {
    if (line.rfind("columns", 0) == 0) {
      first_rows = ++columns_seen == 1;
    } else if (line.rfind("block", 0) == 0) {
      first_rows = false;
    } else if (first_rows && row++ == n) {
      if (replacement) out << *replacement << "\n";
      continue;
    }
    out << line << "\n";
  }
  return out.str();
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(GoldenComparator, ReferenceAgainstItselfIsExact) {
  const Reference ref = reference();
  ASSERT_EQ(ref.blocks.size(), 2u);
  EXPECT_GT(ref.blocks[0].ids.size(), 100u);
  const Comparison cmp = compare(ref, ref.blocks);
  EXPECT_TRUE(cmp.passed()) << cmp.report();
  EXPECT_TRUE(cmp.exact()) << cmp.report();
  // Every field of both blocks, and the times, were compared.
  EXPECT_EQ(cmp.fields.size(), 2 * (fields(ref.dimension).size() + 1));
}

TEST(GoldenComparator, FormatParsesBackToTheSameBits) {
  const Reference ref = reference();
  const Reference again = parse_reference(format_reference(ref), "formatted");
  EXPECT_TRUE(compare(ref, again.blocks).exact());
  EXPECT_EQ(again.tolerance, ref.tolerance);
  EXPECT_EQ(again.steps, ref.steps);
  EXPECT_EQ(again.case_file, ref.case_file);
}

// Changing the largest value of any one field of any block by 1e-9 relative fails that field
// and no other; a change of about 1e-15 relative passes but is not bit-exact.
TEST(GoldenComparator, OneValueChangedBy1e9RelativeFails) {
  const Reference ref = reference();
  for (std::size_t bi = 0; bi < ref.blocks.size(); ++bi) {
    std::size_t col = 0;
    for (const auto& fd : fields(ref.dimension)) {
      std::size_t best_row = 0, best_col = col;
      double best = -1.0;
      const auto& rows = ref.blocks[bi].rows;
      for (std::size_t i = 0; i < rows.size(); ++i)
        for (int k = 0; k < fd.components; ++k)
          if (std::abs(rows[i][col + k]) > best) {
            best = std::abs(rows[i][col + k]);
            best_row = i;
            best_col = col + k;
          }
      for (double rel : {1e-9, 1e-15}) {
        auto run = ref.blocks;
        double& v = run[bi].rows[best_row][best_col];
        v = v == 0.0 ? rel : v * (1.0 + rel);
        const Comparison cmp = compare(ref, run);
        const std::string what = ref.blocks[bi].name + " " + fd.name + " by " + std::to_string(rel);
        EXPECT_FALSE(cmp.exact()) << what;
        if (rel == 1e-9 || best == 0.0) {
          EXPECT_FALSE(cmp.passed()) << what << "\n" << cmp.report();
          for (const auto& f : cmp.fields)
            EXPECT_EQ(f.ok, !(f.block == ref.blocks[bi].name && f.field == fd.name)) << what;
        } else {
          EXPECT_TRUE(cmp.passed()) << what << "\n" << cmp.report();
        }
      }
      col += static_cast<std::size_t>(fd.components);
    }
  }
}

TEST(GoldenComparator, ChangedTimeFails) {
  const Reference ref = reference();
  auto run = ref.blocks;
  run[1].time *= 1.0 + 1e-9;
  EXPECT_FALSE(compare(ref, run).passed());
}

TEST(GoldenComparator, NanFails) {
  const Reference ref = reference();
  auto run = ref.blocks;
  run[0].rows[5][3] = std::nan("");
  EXPECT_FALSE(compare(ref, run).passed());
}

TEST(GoldenComparator, RunWithAMissingOrExtraParticleIsAnError) {
  const Reference ref = reference();
  auto run = ref.blocks;
  run[1].ids.erase(run[1].ids.begin() + 7);
  run[1].rows.erase(run[1].rows.begin() + 7);
  Comparison cmp = compare(ref, run);
  EXPECT_FALSE(cmp.passed());
  ASSERT_EQ(cmp.errors.size(), 1u);
  EXPECT_NE(cmp.errors[0].find("missing"), std::string::npos) << cmp.errors[0];

  run = ref.blocks;
  run[0].ids.back() += 1000;  // another particle in place of the last
  cmp = compare(ref, run);
  EXPECT_FALSE(cmp.passed());
  ASSERT_EQ(cmp.errors.size(), 1u);
  EXPECT_NE(cmp.errors[0].find("not in the reference"), std::string::npos) << cmp.errors[0];

  run = ref.blocks;
  run.pop_back();
  EXPECT_FALSE(compare(ref, run).passed());
}

TEST(GoldenComparator, MalformedReferencesAreErrors) {
  const std::string text = read_text(kDir / (kName + ".ref"));
  const Reference ref = parse_reference(text, "intact");  // the edits below break an intact file
  const std::size_t n = ref.blocks[0].ids.size();
  const std::string rows = "rows " + std::to_string(n) + "\n";
  const std::string fewer = "rows " + std::to_string(n - 1) + "\n";
  auto fails = [](const std::string& t, const std::string& what) {
    EXPECT_THROW(parse_reference(t, what), GoldenError) << what;
  };
  fails(edit_row(text, 3, nullptr), "a row removed, the count left");
  fails(replace_once(text, rows, fewer), "the count lowered, the rows left");
  fails(replace_once(text, rows, "rows " + std::to_string(n + 1) + "\n"), "the count raised");
  const std::string dup = std::to_string(ref.blocks[0].ids[2]) + " 0 1 2 3 4 5 6 7 8 9";
  fails(edit_row(text, 3, &dup), "a duplicate id");
  const std::string shorter = std::to_string(ref.blocks[0].ids[3]) + " 0 1";
  fails(edit_row(text, 3, &shorter), "a short row");
  const std::string word = std::to_string(ref.blocks[0].ids[3]) + " 0 1 2 3 4 x 6 7 8 9";
  fails(edit_row(text, 3, &word), "a non-number");
  fails(replace_once(text, "\ntolerance ", "\ntolerances "), "a misspelt header key");
  fails(replace_once(text, "\nsteps ", "\n# steps "), "a missing header key");
  fails(replace_once(text, "columns id phase", "columns id phase2"), "other columns");
  fails(replace_once(text, "block end", "block finish"), "another block");
  fails(text.substr(0, text.find("block end")), "the end block cut off");
  fails("", "an empty file");

  // A row removed together with its count parses, but the run is then not comparable.
  const Reference short_ref =
      parse_reference(replace_once(edit_row(text, 3, nullptr), rows, fewer), "one row fewer");
  EXPECT_FALSE(compare(short_ref, ref.blocks).passed());
}

TEST(GoldenComparator, NoReferencesIsAFailure) {
  const auto empty = std::filesystem::temp_directory_path() / "golden-comparator-empty";
  std::filesystem::remove_all(empty);
  std::filesystem::create_directories(empty);
  EXPECT_TRUE(reference_names(empty).empty());
  EXPECT_NE(check_reference_set(empty), "");
  EXPECT_NE(check_reference_set(empty / "does-not-exist"), "");
  std::filesystem::remove_all(empty);
  EXPECT_EQ(check_reference_set(kDir), "") << check_reference_set(kDir);
}

}  // namespace
}  // namespace sph::golden
