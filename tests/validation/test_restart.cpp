// Exact restart: 2N steps straight and N steps + restart from checkpoint.h5 + N steps give
// bit-identical particle arrays; a checkpoint of another scene or a corrupt one is refused.
#include "io/checkpoint.hpp"
#include "run_case.hpp"

#include <cstring>

namespace sph::testing {
namespace {

int run_with_restart(const std::string& case_file, const std::filesystem::path& out,
                     std::vector<std::string> overrides, const std::filesystem::path& restart) {
  return run_case(case_file, out, std::move(overrides), /*render=*/false, restart);
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

void check_exact_restart(const std::string& case_file, std::vector<std::string> common, int n) {
  const auto straight = fresh_dir(case_file + "-straight"), half = fresh_dir(case_file + "-half");
  auto args = [&](int steps) {
    auto a = common;
    a.push_back("time.max_steps=" + std::to_string(steps));
    return a;
  };
  ASSERT_EQ(run_case(case_file, straight, args(2 * n)), 0);
  ASSERT_EQ(run_case(case_file, half, args(n)), 0);
  ASSERT_EQ(run_with_restart(case_file, half, args(2 * n), half / "checkpoint.h5"), 0);
  const auto a = io::read_checkpoint(straight / "checkpoint.h5");
  const auto b = io::read_checkpoint(half / "checkpoint.h5");
  EXPECT_EQ(a.step, 2 * n);
  EXPECT_EQ(b.step, 2 * n);
  EXPECT_EQ(a.time, b.time);
  EXPECT_TRUE(same_bits(a.r, b.r)) << "positions";
  EXPECT_TRUE(same_bits(a.u, b.u)) << "velocities";
  EXPECT_TRUE(same_bits(a.rho, b.rho)) << "densities";
  EXPECT_TRUE(same_bits(a.p, b.p)) << "pressures";
  EXPECT_TRUE(same_bits(a.id, b.id)) << "ids";
  EXPECT_TRUE(same_bits(a.solver_state, b.solver_state)) << "inlet slots";
  EXPECT_EQ(a.next_id, b.next_id);
  EXPECT_EQ(a.rng_state, b.rng_state);
  EXPECT_EQ(a.scalars, b.scalars);
}

TEST(Restart, WallBoundedIncompressibleSceneIsBitIdentical) {
  check_exact_restart("cavity-re100.toml",
                      {"particles.spacing=0.05", "output.interval=0.05", "time.end=100"}, 25);
}

TEST(Restart, InflowSceneIsBitIdentical) {
  // Particles are created (random positions, the generator's state in the checkpoint) and removed
  // across the restart.
  check_exact_restart("channel-inflow.toml", {"particles.spacing=0.05", "output.interval=0.05"},
                      60);
}

TEST(Restart, TwoFluidSceneIsBitIdentical) {
  check_exact_restart("rayleigh-taylor.toml",
                      {"particles.spacing=0.05", "output.interval=0.05", "time.end=100"}, 25);
}

TEST(Restart, PeriodicWeaklyCompressibleSceneIsBitIdentical) {
  check_exact_restart("poiseuille.toml", {"output.interval=0.01"}, 40);
}

TEST(Restart, CheckpointOfAnotherSceneOrCorruptIsRefused) {
  const auto out = fresh_dir("restart-source");
  ASSERT_EQ(run_case("cavity-re100.toml", out, {"particles.spacing=0.05", "time.max_steps=3"}), 0);
  EXPECT_EQ(run_with_restart("couette.toml", fresh_dir("restart-other"), {}, out / "checkpoint.h5"),
            app::kBadInput);
  const auto bad = fresh_dir("restart-corrupt");
  std::filesystem::create_directories(bad);
  {
    std::ofstream f(bad / "checkpoint.h5");
    f << "not a checkpoint";
  }
  EXPECT_EQ(run_with_restart("cavity-re100.toml", fresh_dir("restart-corrupt-out"), {},
                             bad / "checkpoint.h5"),
            app::kBadInput);
}

}  // namespace
}  // namespace sph::testing
