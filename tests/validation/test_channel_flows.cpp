// Couette and Poiseuille start-up flows (paper section 5.3) against the analytic series at every
// output time 4 (nu t)^(1/2) / L = 0.25, 0.5, 1, 1.5, 2 and at the end (steady state), with the
// paper's resolution (20 particles across) and time step (1e-3 T0).
//
// Tolerance: the maximum over the channel of |u_sph - u_exact| must stay below 1 % of the steady
// maximum velocity at every output time.
#include "run_case.hpp"

namespace sph::testing {
namespace {

constexpr double kTolerance = 0.01;  // of the steady maximum velocity

void check_channel(const std::string& scene) {
  const auto out = fresh_dir(scene);
  ASSERT_EQ(run_case(scene + ".toml", out), 0);
  const auto errors = io::read_csv(out / "profile_errors.csv");
  ASSERT_EQ(errors.rows.size(), 6u) << "five output times and the steady state";
  const int col = errors.column("max_error_over_umax");
  ASSERT_GE(col, 0);
  for (const auto& row : errors.rows) {
    EXPECT_LT(row[col], kTolerance) << scene << " at 4(nu t)^1/2/L = " << row[0];
    ::testing::Test::RecordProperty(scene + "_tau_" + std::to_string(row[0]),
                                    std::to_string(row[col]));
  }
}

TEST(ChannelFlows, CouetteMatchesTheAnalyticSeriesWithinOnePercent) { check_channel("couette"); }

TEST(ChannelFlows, PoiseuilleMatchesTheAnalyticSeriesWithinOnePercent) {
  check_channel("poiseuille");
}

TEST(ChannelFlows, ComparisonCanFail) {
  // The same comparison must see a wrong flow: with a free-slip upper wall the profile is no longer
  // Poiseuille's, so the error is far above the tolerance.
  const auto out = fresh_dir("poiseuille-wrong");
  ASSERT_EQ(run_case("poiseuille.toml", out, {"boundary.y_hi.kind=free-slip"}), 0);
  const auto errors = io::read_csv(out / "profile_errors.csv");
  const int col = errors.column("max_error_over_umax");
  EXPECT_GT(errors.rows.back()[col], 10 * kTolerance);
}

}  // namespace
}  // namespace sph::testing
