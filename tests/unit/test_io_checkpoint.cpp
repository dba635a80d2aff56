// HDF5 checkpoints: bit-exact round trip, atomic writes, refusal of corrupt or mismatched files.
#include <gtest/gtest.h>

#include <hdf5.h>
#include <unistd.h>
#include "temp_dir_test.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "io/checkpoint.hpp"

namespace {

namespace fs = std::filesystem;
using sph::io::Checkpoint;
using sph::io::IoError;

#define EXPECT_HAS(msg, part) EXPECT_NE(std::string(msg).find(part), std::string::npos) << (msg)

// The same bits, NaN payloads and signed zeros included.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Values that a decimal round trip would get wrong, plus random ones.
std::vector<double> tricky(std::size_t n, std::mt19937_64& rng) {
  const std::vector<double> special = {0.1,
                                       -0.0,
                                       1.0 / 3.0,
                                       std::numeric_limits<double>::denorm_min(),
                                       std::numeric_limits<double>::max(),
                                       -std::numeric_limits<double>::min(),
                                       std::nextafter(1.0, 2.0)};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i < special.size() ? special[i] : u(rng);
  return v;
}

Checkpoint sample(int dim, std::size_t n, bool extras) {
  std::mt19937_64 rng(1234 + static_cast<unsigned>(dim));
  Checkpoint c;
  c.dimension = dim;
  c.scene = "dam-break";
  c.case_text = "[case]\nname = \"dam-break\"\n# ünïcode, quotes \" and\ttabs\n";
  c.program_version = "sph 0.1.0";
  c.time = 0.1 + 0.2;
  c.step = 123456789012L;
  c.dt = 1.0 / 3.0e4;
  // Every particle field of the list: floating-point ones tricky, integer ones spread out.
  sph::for_each_field(c, [&](const sph::FieldInfo& f, auto& v) {
    if (f.checkpoint == nullptr) return;  // a derived field: not checkpointed
    using T = typename std::decay_t<decltype(v)>::value_type;
    const std::size_t count = n * static_cast<std::size_t>(f.components(dim));
    if constexpr (std::is_floating_point_v<T>) {
      v = tricky(count, rng);
      if (!f.finite && count > 0) v[0] = std::numeric_limits<T>::quiet_NaN();  // not checked
    } else if constexpr (sizeof(T) == 4) {
      for (std::size_t i = 0; i < count; ++i) v.push_back(static_cast<T>(i % 3) - 1);
    } else {
      for (std::size_t i = 0; i < count; ++i) v.push_back(static_cast<T>(i) * 4000000000LL);
    }
  });
  c.next_id = static_cast<std::int64_t>(n) * 4000000000LL;
  if (extras) {
    std::ostringstream os;
    os << rng;
    c.rng_state = os.str();
    c.solver_state = tricky(17, rng);
    c.scalars = {{"inlet.phase", 0.25}, {"inlet.next_layer", 7.0}, {"tiny", 5e-324}};
  }
  return c;
}

void expect_bit_identical(const Checkpoint& a, const Checkpoint& b) {
  EXPECT_EQ(a.dimension, b.dimension);
  EXPECT_EQ(a.scene, b.scene);
  EXPECT_EQ(a.case_text, b.case_text);
  EXPECT_EQ(a.program_version, b.program_version);
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.dt, b.dt));
  sph::for_each_field(a, b, [](const sph::FieldInfo& f, const auto& x, const auto& y) {
    EXPECT_TRUE(same_bits(x, y)) << f.name;
  });
  EXPECT_EQ(a.next_id, b.next_id);
  EXPECT_EQ(a.rng_state, b.rng_state);
  EXPECT_TRUE(same_bits(a.solver_state, b.solver_state));
  ASSERT_EQ(a.scalars.size(), b.scalars.size());
  for (const auto& [k, v] : a.scalars) {
    ASSERT_TRUE(b.scalars.count(k)) << k;
    EXPECT_TRUE(same_bits(v, b.scalars.at(k))) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// Editing a checkpoint with the HDF5 API, to make broken ones.

class H5Edit {
 public:
  explicit H5Edit(const fs::path& f) : file_(H5Fopen(f.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    EXPECT_GE(file_, 0) << f;
  }
  ~H5Edit() { H5Fclose(file_); }
  H5Edit(const H5Edit&) = delete;
  H5Edit& operator=(const H5Edit&) = delete;

  void remove(const char* path) { EXPECT_GE(H5Ldelete(file_, path, H5P_DEFAULT), 0) << path; }
  void remove_attr(const char* name) { EXPECT_GE(H5Adelete(file_, name), 0) << name; }

  void set_attr(const char* name, hid_t type, const void* value) {
    if (H5Aexists(file_, name) > 0) remove_attr(name);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(file_, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(a, type, value), 0) << name;
    H5Aclose(a);
    H5Sclose(space);
  }
  void set_attr(const char* name, std::int64_t v) { set_attr(name, H5T_NATIVE_INT64, &v); }
  void set_attr(const char* name, const std::string& v) {
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, v.size() + 1);  // fixed length, as other writers might do
    set_attr(name, t, v.c_str());
    H5Tclose(t);
  }

  // Replaces dataset `path` by one of shape `dims` holding `values`.
  template <class T>
  void replace(const char* path, std::vector<hsize_t> dims, const std::vector<T>& values,
               hid_t type) {
    if (H5Lexists(file_, path, H5P_DEFAULT) > 0) remove(path);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t d = H5Dcreate2(file_, path, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(d, 0) << path;
    if (!values.empty()) {
      EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0) << path;
    }
    H5Dclose(d);
    H5Sclose(space);
  }

 private:
  hid_t file_;
};

// A fresh folder per test, removed afterwards.
class CheckpointTest : public sph::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    file_ = dir_ / "checkpoint.h5";
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    return out;
  }
  // Reading must fail with an IoError naming the file and containing `why`, printing nothing.
  void expect_refused(const fs::path& f, const std::string& why) {
    ::testing::internal::CaptureStderr();
    std::string msg;
    try {
      sph::io::read_checkpoint(f);
    } catch (const IoError& e) {
      msg = e.what();
    }
    const std::string printed = ::testing::internal::GetCapturedStderr();
    ASSERT_FALSE(msg.empty()) << "read_checkpoint accepted " << f << " (expected: " << why << ")";
    EXPECT_HAS(msg, f.string());
    EXPECT_HAS(msg, why);
    EXPECT_EQ(printed, "") << "HDF5 printed its error stack";
  }

  fs::path file_;
};

// ---------------------------------------------------------------------------------------------

using CheckpointRoundTrip = CheckpointTest;

TEST_F(CheckpointRoundTrip, TwoDimensionalBitExact) {
  const Checkpoint c = sample(2, 50, true);
  sph::io::write_checkpoint(file_, c);
  const Checkpoint back = sph::io::read_checkpoint(file_);
  EXPECT_EQ(back.size(), 50u);
  expect_bit_identical(c, back);
}

TEST_F(CheckpointRoundTrip, OneDimensionalWithoutExtrasBitExact) {
  const Checkpoint c = sample(1, 33, false);
  ASSERT_TRUE(c.solver_state.empty() && c.scalars.empty() && c.rng_state.empty());
  sph::io::write_checkpoint(file_, c);
  const Checkpoint back = sph::io::read_checkpoint(file_);
  expect_bit_identical(c, back);
  EXPECT_TRUE(back.solver_state.empty());
  EXPECT_TRUE(back.scalars.empty());
}

TEST_F(CheckpointRoundTrip, ThreeDimensionalBitExact) {
  const Checkpoint c = sample(3, 20, true);
  sph::io::write_checkpoint(file_, c);
  expect_bit_identical(c, sph::io::read_checkpoint(file_));
}

TEST_F(CheckpointRoundTrip, ZeroParticles) {
  for (bool extras : {false, true}) {
    const Checkpoint c = sample(2, 0, extras);
    sph::io::write_checkpoint(file_, c);
    const Checkpoint back = sph::io::read_checkpoint(file_);
    EXPECT_EQ(back.size(), 0u);
    expect_bit_identical(c, back);
  }
}

TEST_F(CheckpointRoundTrip, RngStateRestoresTheGenerator) {
  std::mt19937_64 rng(99);
  for (int i = 0; i < 1000; ++i) rng();
  Checkpoint c = sample(2, 3, false);
  std::ostringstream os;
  os << rng;
  c.rng_state = os.str();
  sph::io::write_checkpoint(file_, c);
  std::mt19937_64 restored;
  std::istringstream is(sph::io::read_checkpoint(file_).rng_state);
  is >> restored;
  ASSERT_FALSE(is.fail());
  EXPECT_EQ(restored, rng);
  EXPECT_EQ(restored(), rng());
}

TEST_F(CheckpointRoundTrip, OverwriteReplacesTheOldCheckpoint) {
  sph::io::write_checkpoint(file_, sample(2, 10, true));
  Checkpoint c = sample(2, 4, false);
  c.step = 7;
  sph::io::write_checkpoint(file_, c);
  expect_bit_identical(c, sph::io::read_checkpoint(file_));
}

// ---------------------------------------------------------------------------------------------

using CheckpointAtomic = CheckpointTest;

TEST_F(CheckpointAtomic, NoTemporaryFilesLeft) {
  sph::io::write_checkpoint(file_, sample(2, 10, true));
  sph::io::write_checkpoint(file_, sample(2, 12, true));
  EXPECT_EQ(names(), std::vector<std::string>{"checkpoint.h5"});
}

TEST_F(CheckpointAtomic, FolderThatVanishedFailsNamingTheFile) {
  const fs::path sub = dir_ / "gone";
  fs::create_directories(sub);
  fs::remove_all(sub);
  const fs::path f = sub / "checkpoint.h5";
  try {
    sph::io::write_checkpoint(f, sample(2, 5, true));
    FAIL() << "write into a missing folder succeeded";
  } catch (const IoError& e) {
    EXPECT_HAS(e.what(), f.string());
    EXPECT_HAS(e.what(), "does not exist");
  }
  EXPECT_FALSE(fs::exists(sub));
}

TEST_F(CheckpointAtomic, FailedWriteKeepsTheOldCheckpoint) {
  const Checkpoint old = sample(2, 10, true);
  sph::io::write_checkpoint(file_, old);
  const std::string bytes = slurp(file_);
  // Fails half-way, once the temporary file holds the particles.
  Checkpoint bad = sample(2, 11, true);
  bad.scalars[""] = 1.0;
  EXPECT_THROW(sph::io::write_checkpoint(file_, bad), IoError);
  // Refused before any file is touched.
  Checkpoint short_r = sample(2, 11, true);
  short_r.r.pop_back();
  EXPECT_THROW(sph::io::write_checkpoint(file_, short_r), IoError);
  EXPECT_EQ(slurp(file_), bytes);
  EXPECT_EQ(names(), std::vector<std::string>{"checkpoint.h5"});
  expect_bit_identical(old, sph::io::read_checkpoint(file_));
}

TEST_F(CheckpointAtomic, WriteRefusesInconsistentData) {
  auto refused = [&](const Checkpoint& c, const std::string& why) {
    try {
      sph::io::write_checkpoint(file_, c);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const IoError& e) {
      EXPECT_HAS(e.what(), file_.string());
      EXPECT_HAS(e.what(), why);
    }
  };
  Checkpoint c = sample(2, 6, false);
  c.dimension = 4;
  refused(c, "dimension 4");
  c = sample(2, 6, false);
  c.u.push_back(1.0);
  refused(c, "velocity has 13 values, expected particles x dimension = 12");
  c = sample(2, 6, false);
  c.phase.pop_back();
  refused(c, "phase has 5 values");
  c = sample(2, 6, false);
  c.r[5] = std::numeric_limits<double>::infinity();
  refused(c, "position of particle 2 (component 1) is inf");
  EXPECT_FALSE(fs::exists(file_));
  EXPECT_TRUE(names().empty());
}

// ---------------------------------------------------------------------------------------------

using CheckpointRefused = CheckpointTest;

TEST_F(CheckpointRefused, MissingFile) { expect_refused(dir_ / "nope.h5", "no such file"); }

TEST_F(CheckpointRefused, GarbageFile) {
  std::ofstream(file_) << "this is not HDF5 at all\n" << std::string(4096, 'x');
  expect_refused(file_, "not an HDF5 file");
  std::ofstream(file_, std::ios::trunc).close();  // empty
  expect_refused(file_, "not an HDF5 file");
}

TEST_F(CheckpointRefused, TruncatedFile) {
  sph::io::write_checkpoint(file_, sample(2, 200, true));
  const std::string bytes = slurp(file_);
  std::ofstream(file_, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  expect_refused(file_, "truncated or corrupt");
}

TEST_F(CheckpointRefused, NotAnSphCheckpoint) {
  const hid_t f = H5Fcreate(file_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(f);
  expect_refused(file_, "missing attribute '/format'");
}

TEST_F(CheckpointRefused, WrongFormatTagOrVersion) {
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).set_attr("format", std::string("vtk-thing"));
  expect_refused(file_, "format is 'vtk-thing', expected 'sph-checkpoint'");

  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).set_attr("format_version", std::int64_t{2});
  expect_refused(file_, "format_version 2 is not supported");
}

TEST_F(CheckpointRefused, DimensionOutOfRange) {
  for (std::int64_t d : {0, 4, -1}) {
    sph::io::write_checkpoint(file_, sample(2, 5, true));
    H5Edit(file_).set_attr("dimension", d);
    expect_refused(file_, "dimension " + std::to_string(d) + " (must be 1, 2 or 3)");
  }
}

TEST_F(CheckpointRefused, MissingDatasetOrAttribute) {
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).remove("/particles/velocity");
  expect_refused(file_, "missing dataset '/particles/velocity'");

  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).remove("/solver_state");
  expect_refused(file_, "missing dataset '/solver_state'");

  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).remove("/particles");
  expect_refused(file_, "missing group '/particles'");

  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).remove_attr("time");
  expect_refused(file_, "missing attribute '/time'");
}

TEST_F(CheckpointRefused, InconsistentSizes) {
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).set_attr("particles", std::int64_t{6});
  expect_refused(file_, "has shape [5, 2], expected [6, 2]");

  // Dimension says 3, arrays are 2-D.
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).set_attr("dimension", std::int64_t{3});
  expect_refused(file_, "dataset '/particles/position' has shape [5, 2], expected [5, 3]");

  // Position flattened to n * dimension values in one row.
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).replace("/particles/position", {10}, std::vector<double>(10, 0.5),
                        H5T_NATIVE_DOUBLE);
  expect_refused(file_, "dataset '/particles/position' has shape [10], expected [5, 2]");

  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).replace("/particles/mass", {4}, std::vector<double>(4, 1.0), H5T_NATIVE_DOUBLE);
  expect_refused(file_, "dataset '/particles/mass' has shape [4], expected [5]");
}

TEST_F(CheckpointRefused, WrongTypes) {
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).replace("/particles/id", {5}, std::vector<double>(5, 1.0), H5T_NATIVE_DOUBLE);
  expect_refused(file_, "dataset '/particles/id' is not integer");

  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).set_attr("time", std::string("noon"));
  expect_refused(file_, "attribute '/time' is not a floating-point number");
}

TEST_F(CheckpointRefused, NonFiniteValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> r(10, 0.5);
  r[7] = nan;
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).replace("/particles/position", {5, 2}, r, H5T_NATIVE_DOUBLE);
  expect_refused(file_, "position of particle 3 (component 1) is nan");

  std::vector<double> u(10, 0.0);
  u[0] = -inf;
  sph::io::write_checkpoint(file_, sample(2, 5, true));
  H5Edit(file_).replace("/particles/velocity", {5, 2}, u, H5T_NATIVE_DOUBLE);
  expect_refused(file_, "velocity of particle 0 (component 0) is -inf");
}

// A checkpoint written elsewhere (h5py, say) with fixed-length strings still reads.
TEST_F(CheckpointRefused, AcceptsFixedLengthStrings) {
  const Checkpoint c = sample(2, 5, true);
  sph::io::write_checkpoint(file_, c);
  H5Edit(file_).set_attr("scene", std::string("dam-break"));
  expect_bit_identical(c, sph::io::read_checkpoint(file_));
}

// ---------------------------------------------------------------------------------------------

using CheckpointH5dump = CheckpointTest;

TEST_F(CheckpointH5dump, ShowsTheLayout) {
  if (std::system("command -v h5dump >/dev/null 2>&1") != 0) GTEST_SKIP() << "no h5dump";
  sph::io::write_checkpoint(file_, sample(2, 8, true));
  const fs::path out = dir_ / "h5dump.txt";
  const std::string cmd = "h5dump -H '" + file_.string() + "' > '" + out.string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out);
  const std::string text = slurp(out);
  for (const char* name : {"ATTRIBUTE \"format\"",
                           "ATTRIBUTE \"format_version\"",
                           "ATTRIBUTE \"dimension\"",
                           "ATTRIBUTE \"particles\"",
                           "ATTRIBUTE \"time\"",
                           "ATTRIBUTE \"step\"",
                           "ATTRIBUTE \"dt\"",
                           "ATTRIBUTE \"next_id\"",
                           "DATASET \"case\"",
                           "DATASET \"rng_state\"",
                           "DATASET \"solver_state\"",
                           "GROUP \"particles\"",
                           "DATASET \"position\"",
                           "DATASET \"velocity\"",
                           "DATASET \"mass\"",
                           "DATASET \"density\"",
                           "DATASET \"pressure\"",
                           "DATASET \"phase\"",
                           "DATASET \"id\"",
                           "GROUP \"scalars\"",
                           "( 8, 2 )"}) {
    EXPECT_HAS(text, name);
  }
}

}  // namespace
