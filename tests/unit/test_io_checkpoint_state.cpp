// A solver's restart state through a checkpoint: SolverState -> to_checkpoint -> write/read ->
// state_from_checkpoint gives the same bits, a solver built from it continues bit for bit, and a
// checkpoint that does not fit the case is refused with its message.
#include <gtest/gtest.h>

#include "temp_dir_test.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "cases/scene.hpp"
#include "cases/schema.hpp"
#include "io/checkpoint_state.hpp"
#include "io/config.hpp"

namespace {

namespace fs = std::filesystem;
using sph::FieldInfo;
using sph::SolverState;
using sph::io::IoError;

#define EXPECT_HAS(msg, part) EXPECT_NE(std::string(msg).find(part), std::string::npos) << (msg)

// The same bits (NaN payloads and signed zeros included).
template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <int D>
void expect_same_state(const SolverState<D>& a, const SolverState<D>& b) {
  for_each_field(a.particles, b.particles, [](const FieldInfo& f, const auto& x, const auto& y) {
    EXPECT_TRUE(same_bits(x, y)) << f.name;
  });
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.last_dt, b.last_dt));
  EXPECT_EQ(a.wall_reflections, b.wall_reflections);
  ASSERT_EQ(a.open_boundaries.has_value(), b.open_boundaries.has_value());
  if (a.open_boundaries) {
    const auto &x = *a.open_boundaries, &y = *b.open_boundaries;
    EXPECT_TRUE(same_bits(x.slot_volume, y.slot_volume));
    EXPECT_TRUE(same_bits(x.mass_in, y.mass_in));
    EXPECT_TRUE(same_bits(x.mass_out, y.mass_out));
    EXPECT_EQ(x.next_id, y.next_id);
    EXPECT_EQ(x.rng, y.rng);
  }
}

template <int D>
sph::cases::Scene<D> shipped_scene(const std::string& name, std::vector<std::string> overrides) {
  const fs::path file = fs::path(SPH_SOURCE_DIR) / "cases" / (name + ".toml");
  return sph::cases::build_scene<D>(
      sph::io::Config::load(file, sph::cases::case_schema(), std::move(overrides)));
}

class StateCheckpoint : public sph::testing::TempDirTest {
 protected:
  // state -> checkpoint file -> state.
  template <int D>
  SolverState<D> round_trip(const SolverState<D>& s, const std::string& scene) {
    sph::io::write_checkpoint(file(), sph::io::to_checkpoint(s, scene, "[case]\n"));
    return sph::io::state_from_checkpoint<D>(sph::io::read_checkpoint(file()), file(), scene,
                                             "case.toml");
  }
  // Steps a solver of `scene` n times, round-trips its state through a checkpoint, and checks
  // that the state is the same and that the restarted solver takes the next n steps as the
  // original does, bit for bit.
  template <int D>
  void check_exact_restart(const sph::cases::Scene<D>& scene, int n) {
    sph::Solver<D> a(scene.params, scene.particles);
    for (int i = 0; i < n; ++i) a.step();
    const SolverState<D> saved = a.state();
    const SolverState<D> back = round_trip(saved, scene.name);
    expect_same_state(saved, back);
    auto b = std::make_unique<sph::Solver<D>>(scene.params, back);
    expect_same_state(saved, b->state());
    for (int i = 0; i < n; ++i) {
      a.step();
      b->step();
    }
    expect_same_state(a.state(), b->state());
  }
  fs::path file() const { return dir_ / "checkpoint.h5"; }
};

TEST_F(StateCheckpoint, InflowSceneRestartsBitForBit) {
  const auto scene = shipped_scene<2>("channel-inflow", {"particles.spacing=0.1"});
  sph::Solver<2> probe(scene.params, scene.particles);
  ASSERT_TRUE(probe.has_open_boundaries());
  check_exact_restart(scene, 15);
}

TEST_F(StateCheckpoint, OneDimensionalSceneRestartsBitForBit) {
  const auto scene = shipped_scene<1>("damping-1d", {});
  check_exact_restart(scene, 10);
}

TEST_F(StateCheckpoint, ThreeDimensionalStateRoundTrips) {
  SolverState<3> s;
  for (int i = 0; i < 20; ++i) {
    const double x = 0.1 + 0.2 * i;
    s.particles.push_back(sph::Vec<3>(x, 1.0 / 3.0, -0.0), sph::Vec<3>(1e-300, x / 7.0, 0.3),
                          1.0 / (i + 3.0), 1000.0 + x, i % 2, 5000000000LL + i);
    s.particles.p.back() = i == 0 ? std::numeric_limits<double>::quiet_NaN() : -x;
  }
  s.time = 0.1 + 0.2;
  s.step = 1234567;
  s.last_dt = 1.0 / 3.0e4;
  s.wall_reflections = 42;
  const SolverState<3> back = round_trip(s, "box");
  expect_same_state(s, back);
  EXPECT_FALSE(back.open_boundaries.has_value());
}

TEST_F(StateCheckpoint, CheckpointRecordsTheProgramVersionAndCounters) {
  SolverState<2> s;
  s.particles.push_back(sph::Vec<2>(0.5, 0.5), sph::Vec<2>::Zero(), 1.0, 1.0, 0, 9);
  s.wall_reflections = 3;
  s.open_boundaries = sph::OpenBoundaryState{{0.25, 0.5}, 1.5, 2.5, 7, "1 2 3"};
  const sph::io::Checkpoint c = sph::io::to_checkpoint(s, "inflow", "[case]\nname = \"x\"\n");
  EXPECT_EQ(c.program_version.rfind("sph ", 0), 0u) << c.program_version;
  EXPECT_GT(c.program_version.size(), 4u);
  EXPECT_EQ(c.scene, "inflow");
  EXPECT_EQ(c.case_text, "[case]\nname = \"x\"\n");
  EXPECT_EQ(c.next_id, 10);  // past the largest id, which is above the inlet's next id
  EXPECT_EQ(c.scalars.at("wall_reflections"), 3.0);
  EXPECT_EQ(c.scalars.at("mass_in"), 1.5);
  EXPECT_EQ(c.scalars.at("mass_out"), 2.5);
  EXPECT_EQ(c.rng_state, "1 2 3");
  EXPECT_EQ(c.solver_state, (std::vector<double>{0.25, 0.5}));
}

// Each refusal is an IoError naming the checkpoint file and the case.
TEST_F(StateCheckpoint, CheckpointOfAnotherDimensionOrSceneIsRefused) {
  SolverState<2> s;
  s.particles.push_back(sph::Vec<2>(0.5, 0.5), sph::Vec<2>::Zero(), 1.0, 1.0, 0, 0);
  sph::io::write_checkpoint(file(), sph::io::to_checkpoint(s, "cavity", ""));
  const sph::io::Checkpoint c = sph::io::read_checkpoint(file());
  try {
    sph::io::state_from_checkpoint<3>(c, file(), "cavity", "cases/cavity.toml");
    ADD_FAILURE() << "a 2-D checkpoint accepted for a 3-D case";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "checkpoint '" + file().string() +
                                         "': a 2-D run, but the case 'cases/cavity.toml' is 3-D");
  }
  try {
    sph::io::state_from_checkpoint<2>(c, file(), "couette", "cases/couette.toml");
    ADD_FAILURE() << "a checkpoint of another scene accepted";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()),
              "checkpoint '" + file().string() +
                  "': saved by scene 'cavity', not 'couette' (cases/couette.toml)");
  }
}

// The message of restarting the inflow scene from `c`, "" if it restarts.
std::string inflow_restart_error(const sph::cases::Scene<2>& scene, const sph::io::Checkpoint& c,
                                 const fs::path& file) {
  try {
    sph::io::restart_solver<2>(scene.params, c, file, scene.name, "channel.toml");
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

TEST_F(StateCheckpoint, InletStateThatDoesNotFitIsRefused) {
  const auto scene = shipped_scene<2>("channel-inflow", {"particles.spacing=0.1"});
  sph::Solver<2> a(scene.params, scene.particles);
  a.step();
  const sph::io::Checkpoint good = sph::io::to_checkpoint(a.state(), scene.name, "");
  const std::string f = "checkpoint '" + file().string() + "': ";
  EXPECT_EQ(inflow_restart_error(scene, good, file()), "");

  sph::io::Checkpoint no_rng = good;
  no_rng.rng_state.clear();
  EXPECT_EQ(inflow_restart_error(scene, no_rng, file()),
            f + "holds no inlet state (random-number state), but the case 'channel.toml' has "
                "open boundaries");

  sph::io::Checkpoint fewer_slots = good;
  ASSERT_FALSE(fewer_slots.solver_state.empty());
  fewer_slots.solver_state.pop_back();
  EXPECT_EQ(inflow_restart_error(scene, fewer_slots, file()),
            f + "the saved inlet state has " + std::to_string(good.solver_state.size() - 1) +
                " slots, the scene " + std::to_string(good.solver_state.size()));

  sph::io::Checkpoint bad_rng = good;
  bad_rng.rng_state = "not a random-number state";
  EXPECT_EQ(inflow_restart_error(scene, bad_rng, file()),
            f + "the saved random-number state cannot be read");
}

// Unusable parameters stay the Solver constructor's std::invalid_argument (a case error).
TEST_F(StateCheckpoint, UnusableParametersAreTheSolversError) {
  auto scene = shipped_scene<2>("channel-inflow", {"particles.spacing=0.1"});
  sph::Solver<2> a(scene.params, scene.particles);
  const sph::io::Checkpoint c = sph::io::to_checkpoint(a.state(), scene.name, "");
  scene.params.h = 0.0;
  EXPECT_THROW(sph::io::restart_solver<2>(scene.params, c, file(), scene.name, "channel.toml"),
               std::invalid_argument);
}

// A scene without open boundaries ignores an inlet state in the checkpoint, as before.
TEST_F(StateCheckpoint, InletStateOfAClosedSceneIsIgnored) {
  const auto scene = shipped_scene<1>("damping-1d", {});
  sph::Solver<1> a(scene.params, scene.particles);
  ASSERT_FALSE(a.has_open_boundaries());
  sph::io::Checkpoint c = sph::io::to_checkpoint(a.state(), scene.name, "");
  c.rng_state = "not a random-number state";
  c.solver_state = {1.0, 2.0};
  auto b = sph::io::restart_solver<1>(scene.params, c, file(), scene.name, "damping.toml");
  EXPECT_FALSE(b->has_open_boundaries());
}

}  // namespace
