// The output-folder rule of `sph run` (a run never mixes its output with another's) and the command
// line's own answers (--version, "did you mean", the render switches' help).
#include "run_case.hpp"

#include "io/output_folder.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using sph::testing::fresh_dir;
using sph::testing::run_case;

const std::vector<std::string> kShort{"time.end=0.003", "output.interval=0"};

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every file below `dir`, relative, sorted.
std::vector<std::string> tree(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  return files;
}

// run_case with stderr captured.
int run_capturing(const std::string& case_file, const fs::path& out, std::string& err,
                  bool overwrite = false, const std::optional<fs::path>& restart = std::nullopt,
                  std::vector<std::string> overrides = kShort) {
  sph::app::RunOptions o;
  o.case_file = sph::testing::source_dir() / "cases" / case_file;
  o.out_dir = out;
  o.overrides = std::move(overrides);
  o.quiet = true;
  o.render = false;
  o.overwrite = overwrite;
  o.restart = restart;
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const int status = sph::app::run(o);
  ::testing::internal::GetCapturedStdout();
  err = ::testing::internal::GetCapturedStderr();
  return status;
}

// The `sph` program with `args`: its exit status, stdout and stderr.
struct Program {
  int status = -1;
  std::string out, err;
};
Program sph_program(const std::vector<std::string>& args, const fs::path& scratch) {
  fs::create_directories(scratch);
  std::string spawn_error;
  Program p;
  const pid_t pid = sph::testing::spawn_sph(args, scratch / "stdout.txt", scratch / "stderr.txt",
                                            scratch, spawn_error);
  EXPECT_GT(pid, 0) << spawn_error;
  if (pid <= 0) return p;
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  p.status = WIFEXITED(ws) ? WEXITSTATUS(ws) : -1;
  p.out = slurp(scratch / "stdout.txt");
  p.err = slurp(scratch / "stderr.txt");
  return p;
}

}  // namespace

TEST(OutputFolder, ASecondRunIntoTheSameFolderIsRefusedAndTouchesNothing) {
  const fs::path out = fresh_dir("folder-second-run");
  std::string err;
  ASSERT_EQ(run_capturing("couette.toml", out, err), sph::app::kOk) << err;
  const auto before = tree(out);
  const auto case_time = fs::last_write_time(out / "case.toml");
  EXPECT_EQ(run_capturing("couette.toml", out, err), sph::app::kBadInput);
  EXPECT_NE(
      err.find("sph: error: output folder '" + out.string() + "' holds the output of another run"),
      std::string::npos)
      << err;
  for (const std::string way : {"--overwrite", "--out", "--restart"})
    EXPECT_NE(err.find(way), std::string::npos) << "the message names " << way << ": " << err;
  EXPECT_EQ(tree(out), before);
  EXPECT_EQ(fs::last_write_time(out / "case.toml"), case_time);
}

TEST(OutputFolder, OverwriteRemovesExactlyTheProjectsFiles) {
  const fs::path out = fresh_dir("folder-overwrite");
  std::string err;
  ASSERT_EQ(run_capturing("couette.toml", out, err, false, std::nullopt,
                          {"time.end=0.005", "output.every=1"}),
            sph::app::kOk)
      << err;
  // A longer earlier run's extra files, a blow-up's list and a frame, and the user's own files.
  { std::ofstream(out / "blowup_particles.csv") << "id\n"; }
  fs::create_directories(out / "frames");
  { std::ofstream(out / "frames" / "frame_000042.png") << "png"; }
  { std::ofstream(out / "frames" / "my-sketch.png") << "the user's"; }
  { std::ofstream(out / "notes.csv") << "the user's"; }
  ASSERT_EQ(run_capturing("couette.toml", out, err, true), sph::app::kOk) << err;
  const auto files = tree(out);
  const std::set<std::string> have(files.begin(), files.end());
  EXPECT_TRUE(have.count("notes.csv"));
  EXPECT_TRUE(have.count("frames/my-sketch.png"));
  EXPECT_FALSE(have.count("blowup_particles.csv"));
  EXPECT_FALSE(have.count("frames/frame_000042.png"));
  // As many .vtu files as the .pvd lists: the earlier run's 6 are gone.
  const auto vtus = std::count_if(files.begin(), files.end(), [](const std::string& f) {
    return f.starts_with("particles_") && f.ends_with(".vtu");
  });
  EXPECT_EQ(static_cast<std::size_t>(vtus), sph::io::read_pvd(out / "particles.pvd").size());
}

TEST(OutputFolder, ARestartContinuesInItsOwnFolderOnly) {
  const fs::path out = fresh_dir("folder-restart");
  std::string err;
  ASSERT_EQ(run_capturing("couette.toml", out, err), sph::app::kOk) << err;
  const fs::path checkpoint = out / "checkpoint.h5";
  ASSERT_TRUE(fs::exists(checkpoint));
  // Into its own folder: allowed; --overwrite with it would remove what it continues.
  EXPECT_EQ(run_capturing("couette.toml", out, err, false, checkpoint,
                          {"time.end=0.004", "output.interval=0"}),
            sph::app::kOk)
      << err;
  EXPECT_EQ(run_capturing("couette.toml", out, err, true, checkpoint,
                          {"time.end=0.005", "output.interval=0"}),
            sph::app::kBadInput);
  EXPECT_NE(err.find("--overwrite"), std::string::npos) << err;
  // Into another run's folder: refused like any run.
  const fs::path other = fresh_dir("folder-restart-other");
  ASSERT_EQ(run_capturing("couette.toml", other, err), sph::app::kOk) << err;
  EXPECT_EQ(run_capturing("couette.toml", other, err, false, checkpoint,
                          {"time.end=0.004", "output.interval=0"}),
            sph::app::kBadInput);
  EXPECT_NE(err.find("holds the output of another run"), std::string::npos) << err;
}

TEST(OutputFolder, AFramesPathThatIsAFileIsStatusTwoNamingIt) {
  const fs::path out = fresh_dir("folder-frames-file");
  fs::create_directories(out);
  { std::ofstream(out / "frames") << "a file, not a folder\n"; }
  sph::app::RunOptions o;
  o.case_file = sph::testing::source_dir() / "cases" / "couette.toml";
  o.out_dir = out;
  o.overrides = kShort;
  o.quiet = true;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(sph::app::run(o), sph::app::kBadInput);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("sph: error: output folder '" + (out / "frames").string() + "' is a file"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.find("internal error"), std::string::npos) << err;
  EXPECT_EQ(tree(out), std::vector<std::string>{"frames"});
}

// Every file the shipped scenes write (tables, charts, frames) is one the folder rule knows: what
// --overwrite removes and what marks a folder as a run's.
TEST(OutputFolder, EveryFileTheScenesWriteIsRecognised) {
  for (const char* c : {"couette.toml", "damping-1d.toml", "cavity-re100.toml",
                        "channel-inflow.toml", "rayleigh-taylor.toml", "taylor-green.toml"}) {
    const fs::path out = fresh_dir(std::string("folder-names-") + c);
    ASSERT_EQ(run_case(c, out, {"time.max_steps=2"}, /*render=*/true), sph::app::kOk) << c;
    for (const auto& f : tree(out))
      EXPECT_TRUE(sph::io::is_run_output(f))
          << c << " writes " << f << ", which io/output_folder.cpp does not know";
    EXPECT_EQ(sph::io::run_outputs(out).size(), tree(out).size()) << c;
  }
  EXPECT_FALSE(sph::io::is_run_output("notes.csv"));
  EXPECT_FALSE(sph::io::is_run_output("frames/my-sketch.png"));
  EXPECT_FALSE(sph::io::is_run_output("sub/case.toml"));
  EXPECT_TRUE(sph::io::is_run_output(".particles.pvd.tmp.1234"));
}

TEST(CommandLine, ThreeDimensionalRunSaysItDrawsNoFrames) {
  const fs::path dir = fresh_dir("cli-3d");
  fs::create_directories(dir);
  std::ofstream(dir / "box3d.toml") << "[case]\nname = \"box3d\"\ndimension = 3\n"
                                       "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 1.0, 1.0]\n"
                                       "[particles]\nspacing = 0.25\n[fluid]\nviscosity = 1.0\n"
                                       "[scheme]\nsound_speed = 10.0\n"
                                       "[time]\nend = 0.01\nmax_steps = 2\n";
  const auto p = sph_program(
      {"run", (dir / "box3d.toml").string(), "--out", (dir / "out").string()}, dir / "scratch");
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.out.find("sph: frames are drawn for 2-D cases only; this 3-D run writes none"),
            std::string::npos)
      << p.out;
  EXPECT_EQ(p.err.find("error"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "frames"));
}

TEST(CommandLine, VersionNamesTheBuildsLibraries) {
  const auto p = sph_program({"--version"}, fresh_dir("cli-version"));
  EXPECT_EQ(p.status, 0);
  EXPECT_TRUE(p.out.starts_with("sph 0.")) << p.out;
  for (const char* part : {"\ncompiler: ", "\nVTK 9.", "\nSuiteSparse ", "(CHOLMOD "})
    EXPECT_NE(p.out.find(part), std::string::npos) << part << " in\n" << p.out;
}

TEST(CommandLine, AnUnknownOptionSuggestsTheNearest) {
  const fs::path scratch = fresh_dir("cli-suggest");
  const std::string couette = (sph::testing::source_dir() / "cases" / "couette.toml").string();
  auto p = sph_program({"run", couette, "--outdir", "x"}, scratch);
  EXPECT_EQ(p.status, 2);
  EXPECT_NE(p.err.find("--outdir"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("did you mean '--out'?"), std::string::npos) << p.err;
  EXPECT_EQ(p.out, "");
  p = sph_program({"render", "x", "--glyps"}, scratch);
  EXPECT_EQ(p.status, 2);
  EXPECT_NE(p.err.find("did you mean '--glyphs'?"), std::string::npos) << p.err;
  p = sph_program({"--verison"}, scratch);
  EXPECT_EQ(p.status, 2);
  EXPECT_NE(p.err.find("did you mean '--version'?"), std::string::npos) << p.err;
  // Nothing near: CLI11's own message, no guess.
  p = sph_program({"run", couette, "--zzzzzzzz"}, scratch);
  EXPECT_EQ(p.status, 2);
  EXPECT_EQ(p.err.find("did you mean"), std::string::npos) << p.err;
}

TEST(CommandLine, RenderSwitchesSayTheirDefault) {
  const auto p = sph_program({"render", "--help"}, fresh_dir("cli-render-help"));
  EXPECT_EQ(p.status, 0);
  EXPECT_EQ(p.out.find("{false}"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("default: as render.glyphs in the run's case.toml"), std::string::npos)
      << p.out;
  EXPECT_NE(p.out.find("OUT_DIR/rendered"), std::string::npos) << p.out;
}
