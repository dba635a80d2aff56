// io/output_folder: which files of an output folder are the project's, and removing exactly those.
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "temp_dir_test.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace {

namespace fs = std::filesystem;
using sph::io::is_run_output;

TEST(OutputFolderNames, TheProjectsNamesOnly) {
  for (const char* f :
       {"case.toml", "particles.pvd", "particles_000042.vtu", "diagnostics.csv", "summary.csv",
        "checkpoint.h5", "blowup_particles.csv", "profiles.png", "ghia_errors.csv",
        "rt_history.csv", "frames/frame_000000.png", "rendered/frame_001000.png",
        ".summary.csv.tmp.123", "frames/.frame_000002.png.tmp.77", ".sph-write-test.99"})
    EXPECT_TRUE(is_run_output(f)) << f;
  for (const char* f : {"notes.csv", "particles_.vtu", "particles_12a.vtu", "frame_000000.png",
                        "frames/sketch.png", "other/frame_000000.png", "runs/a/case.toml",
                        ".notes.csv.tmp.1", ".summary.csv.tmp.x", "frames/frame_1.png.bak"})
    EXPECT_FALSE(is_run_output(f)) << f;
}

class OutputFolder : public sph::testing::TempDirTest {};

TEST_F(OutputFolder, RemovesTheProjectsFilesAndKeepsTheUsers) {
  auto touch = [&](const fs::path& rel) {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel) << "x";
  };
  for (const char* f : {"case.toml", "particles_000000.vtu", "frames/frame_000000.png",
                        "rendered/frame_000000.png", "notes.txt", "frames/sketch.png"})
    touch(f);
  const auto found = sph::io::run_outputs(dir_);
  ASSERT_EQ(found.size(), 4u);
  EXPECT_EQ(found.front(), fs::path("case.toml"));
  sph::io::remove_run_outputs(dir_);
  EXPECT_TRUE(sph::io::run_outputs(dir_).empty());
  EXPECT_TRUE(fs::exists(dir_ / "notes.txt"));
  EXPECT_TRUE(fs::exists(dir_ / "frames" / "sketch.png"));
  EXPECT_FALSE(fs::exists(dir_ / "rendered")) << "emptied: removed";
  EXPECT_TRUE(sph::io::run_outputs(dir_ / "missing").empty());
}

TEST_F(OutputFolder, AFileWhereAFolderBelongsIsRefusedByName) {
  std::ofstream(dir_ / "frames") << "x";
  try {
    sph::io::refuse_file_as_subfolder(dir_, "frames");
    ADD_FAILURE() << "no error";
  } catch (const sph::io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find((dir_ / "frames").string() + "' is a file"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(sph::io::ensure_writable_dir(dir_ / "frames"), sph::io::IoError);
  sph::io::refuse_file_as_subfolder(dir_, "rendered");  // absent: fine
}

}  // namespace
