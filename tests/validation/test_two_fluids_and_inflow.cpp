// The two-fluid and open-boundary scenes at CI resolution: the Rayleigh-Taylor interface grows as
// linear theory says and stays sharp (and a flat interface stays flat); the channel with an inlet
// and an outlet balances the mass fluxes and develops Poiseuille's profile; ids stay unique.
#include "io/checkpoint.hpp"
#include "run_case.hpp"

#include <set>

namespace sph::testing {
namespace {

// 40 x 40 particles to t = 2.5 (the linear regime and the start of the roll-up).
const std::vector<std::string> kRt = {"particles.spacing=0.025", "time.end=2.5",
                                      "output.interval=0.1"};

TEST(RayleighTaylor, PerturbationGrowsAtTheLinearRateAndTheInterfaceStaysSharp) {
  const auto out = fresh_dir("rt-perturbed");
  ASSERT_EQ(run_case("rayleigh-taylor.toml", out, kRt), 0);
  const auto s = read_summary(out);
  // Growth: at least 4x the initial amplitude by t = 2.5; the rate fitted in the linear regime
  // within 7 % of the same fit to the exact linear solution from rest (Prosperetti 1981: 1.291;
  // measured 1.239 at 40 x 40, 1.271 at 80 x 80, 1.266 at 160 x 160, the rest of the gap being
  // the finite amplitude). The viscous normal mode (1.141) and the inviscid rate (1.447) are both
  // more than 10 % away.
  EXPECT_GT(s.at("amplitude_final"), 4.0 * s.at("amplitude_initial"));
  ASSERT_TRUE(s.count("growth_rate_measured"));
  EXPECT_NEAR(s.at("growth_rate_theory"), 1.291, 0.001);
  EXPECT_NEAR(s.at("growth_rate_measured"), s.at("growth_rate_theory"),
              0.07 * s.at("growth_rate_theory"));
  // Sharp: at most 6 % of the particles have mostly the other fluid around them.
  EXPECT_LT(s.at("mixing_max"), 0.06);
  // Each fluid keeps its mass exactly (particles carry it) and its volume within 1 %.
  EXPECT_EQ(s.at("mass_drift_light"), 0.0);
  EXPECT_EQ(s.at("mass_drift_heavy"), 0.0);
  EXPECT_LT(s.at("volume_drift_light"), 0.01);
  EXPECT_LT(s.at("volume_drift_heavy"), 0.01);
  // The first row at the no-slip floor keeps its lattice distance dx/2 from it and dx from the
  // second row (the shift's wall-normal part holds it there; without it the row settled onto the
  // floor, a gap of 1.7 dx above it).
  const auto c = io::read_checkpoint(out / "checkpoint.h5");
  const double dx = 0.025;
  double sum1 = 0, sum2 = 0;
  int n1 = 0, n2 = 0;
  for (std::size_t a = 0; a < c.size(); ++a) {
    const double y = c.r[2 * a + 1];
    if (y < dx) {
      sum1 += y;
      ++n1;
    } else if (y < 2 * dx) {
      sum2 += y;
      ++n2;
    }
  }
  ASSERT_GT(n1, 0);
  ASSERT_GT(n2, 0);
  EXPECT_NEAR(sum1 / n1, 0.5 * dx, 0.1 * dx);
  EXPECT_NEAR(sum2 / n2 - sum1 / n1, dx, 0.15 * dx);
}

TEST(RayleighTaylor, AFlatInterfaceDoesNotGrow) {
  const auto out = fresh_dir("rt-flat");
  auto args = kRt;
  args.push_back("constants.A=0");
  ASSERT_EQ(run_case("rayleigh-taylor.toml", out, args), 0);
  const auto s = read_summary(out);
  EXPECT_LT(s.at("amplitude_final"), 0.005);  // the perturbed run reaches > 0.2
  EXPECT_LT(s.at("mixing_max"), 0.01);
}

// 20 particles across, 80 along, to t = 6 (Re = 10: developed after about one height).
const std::vector<std::string> kInflow = {"particles.spacing=0.05", "time.end=6",
                                          "output.interval=0.25"};

TEST(ChannelInflow, MassFluxInEqualsOutAndTheProfileIsPoiseuille) {
  const auto out = fresh_dir("inflow");
  ASSERT_EQ(run_case("channel-inflow.toml", out, kInflow), 0);
  const auto s = read_summary(out);
  // Over the last quarter: both rates within 2 % of rho0 Q and of each other.
  EXPECT_NEAR(s.at("mass_rate_in"), s.at("inflow_flux_expected"),
              0.02 * s.at("inflow_flux_expected"));
  EXPECT_LT(s.at("mass_balance_rel_error"), 0.02);
  // Developed profile at x = 3.2 within 2 % (max) of Poiseuille's u_max.
  EXPECT_LT(s.at("profile_max_error_over_umax"), 0.02);
  // Ids stay unique while particles are created and removed.
  const auto c = io::read_checkpoint(out / "checkpoint.h5");
  const std::set<std::int64_t> ids(c.id.begin(), c.id.end());
  EXPECT_EQ(ids.size(), c.id.size());
  EXPECT_GT(c.next_id, static_cast<std::int64_t>(c.id.size()));  // particles were created
}

TEST(ChannelInflow, TheComparisonCanFail) {
  // Stopped at t = 0.2: the wall layers of the impulsively started channel have not yet filled it,
  // the profile at x = 3.2 is still flatter than Poiseuille's (9 % off), beyond the tolerance.
  const auto out = fresh_dir("inflow-short");
  ASSERT_EQ(run_case("channel-inflow.toml", out,
                     {"particles.spacing=0.05", "time.end=0.2", "output.interval=0.05"}),
            0);
  EXPECT_GT(read_summary(out).at("profile_max_error_over_umax"), 0.02);
}

}  // namespace
}  // namespace sph::testing
