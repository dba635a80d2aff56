// The Taylor-Green vortex (cases/taylor-green.toml) at a coarse resolution that fits in CI: the
// amplitude's decay rate against -8 pi^2 nu and the velocity field against the exact one.
#include "run_case.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace sph::testing {
namespace {

// 25 x 25 particles, to t = 1 (the case's h, scheme, shifting, step and jittered start; its mesh of
// 1.5 dx). Measured: decay rate -0.002 % off -8 pi^2 nu, L2 velocity error 1.7 % at the end,
// 2.6 % at most; from the perfect lattice -0.6 %, 1.8 % and 4.2 % (the squeezed rows at the saddle
// points break all at once at t = 0.15); without the shifting +3.6 % and 18 %. A solver without
// the viscous term (rate 0), with twice the viscosity (+100 %), without the particle shifting, with
// a velocity field off the vortex's shape or starting from the perfect lattice fails.
constexpr double kDecayRateTolerance = 0.03;  // relative
constexpr double kL2Tolerance = 0.035;        // relative to the exact field's norm
const std::vector<std::string> k25 = {"particles.spacing=0.04", "scheme.aux_spacing=0.06"};

std::vector<std::string> at25(std::vector<std::string> more) {
  more.insert(more.begin(), k25.begin(), k25.end());
  return more;
}

TEST(TaylorGreen, DecaysAtTheViscousRateAt25x25) {
  const auto out = fresh_dir("taylor-green-25");
  ASSERT_EQ(run_case("taylor-green.toml", out, at25({"time.end=1", "output.interval=0.05"})), 0);
  const auto s = read_summary(out);
  for (const char* k :
       {"decay_rate", "decay_rate_error", "l2_velocity_error_final", "l2_velocity_error_max"}) {
    ASSERT_TRUE(s.count(k)) << k;
    ::testing::Test::RecordProperty(k, std::to_string(s.at(k)));
  }
  const double nu = 0.01, exact_rate = -8 * std::numbers::pi * std::numbers::pi * nu;
  EXPECT_NEAR(s.at("decay_rate_exact"), exact_rate, 1e-12);
  EXPECT_NEAR(s.at("decay_rate_error"), (s.at("decay_rate") - exact_rate) / exact_rate, 1e-12);
  EXPECT_LT(std::abs(s.at("decay_rate_error")), kDecayRateTolerance);
  EXPECT_LT(s.at("l2_velocity_error_max"), kL2Tolerance);
  EXPECT_LE(s.at("l2_velocity_error_final"), s.at("l2_velocity_error_max"));

  // taylor_green.csv: one row per output from t = 0 (amplitude 1, no error: the velocity is the
  // exact one at the jittered positions) to the
  // end; the exact amplitude is e^(-8 pi^2 nu t); the measured one decays throughout.
  const auto t = io::read_csv(out / "taylor_green.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"time", "amplitude", "exact_amplitude",
                                                "l2_velocity_error"}));
  ASSERT_EQ(t.rows.size(), 21u);
  EXPECT_EQ(t.rows.front()[0], 0.0);
  EXPECT_NEAR(t.rows.front()[1], 1.0, 1e-12);
  EXPECT_NEAR(t.rows.front()[3], 0.0, 1e-12);
  EXPECT_NEAR(t.rows.back()[0], 1.0, 1e-12);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& r = t.rows[i];
    EXPECT_NEAR(r[2], std::exp(exact_rate * r[0]), 1e-12) << "row " << i;
    if (i > 0) {
      EXPECT_LT(r[1], t.rows[i - 1][1]) << "row " << i;
    }
  }
}

// The comparison sees a field that is not the vortex: a uniform drift of 0.5 added to it leaves the
// fitted amplitude at 1 (on the lattice the drift is orthogonal to the vortex's shape) but makes
// the L2 error |0.5| / |phi|_2 = 0.5 / (1/2)^(1/2) = 0.71.
TEST(TaylorGreen, TheL2ErrorSeesAFieldOffTheExactOne) {
  const auto out = fresh_dir("taylor-green-drift");
  ASSERT_EQ(run_case("taylor-green.toml", out,
                     at25({"time.end=0.02", "output.interval=0.01", "analysis.charts=false",
                           "particles.layout=\"lattice\"",
                           "initial.velocity=[\"0.5-cos(2*pi*x)*sin(2*pi*y)\", "
                           "\"sin(2*pi*x)*cos(2*pi*y)\"]"})),
            0);
  const auto s = read_summary(out);
  EXPECT_NEAR(s.at("amplitude_initial"), 1.0, 1e-9);
  EXPECT_GT(s.at("l2_velocity_error_max"), 0.6);
  EXPECT_GT(s.at("l2_velocity_error_max"), 5 * kL2Tolerance);
}

// The start: from the perfect lattice the velocity error peaks when the rows squeezed at the saddle
// points break, all at once (4.2 % at t = 0.15 at 25 x 25); the jittered start of the case breaks
// the symmetry from the first step and the rows rearrange a particle at a time (2.6 % at most, the
// start's own error at this resolution). Early outputs every 0.05 to t = 0.4.
double early_l2_max(const std::string& name, const std::string& layout) {
  const auto out = fresh_dir(name);
  EXPECT_EQ(run_case("taylor-green.toml", out,
                     at25({"time.end=0.4", "output.interval=0.05", "output.vtu=false",
                           "analysis.charts=false", "particles.layout=\"" + layout + "\""})),
            0);
  const double e = read_summary(out).at("l2_velocity_error_max");
  ::testing::Test::RecordProperty(layout + "_l2_velocity_error_max", std::to_string(e));
  return e;
}

TEST(TaylorGreen, TheJitteredStartAvoidsTheLatticeBreakdown) {
  const double lattice = early_l2_max("taylor-green-start-lattice", "lattice");
  const double jittered = early_l2_max("taylor-green-start-jittered", "jittered");
  EXPECT_GT(lattice, kL2Tolerance);
  EXPECT_LT(jittered, kL2Tolerance);
  EXPECT_LT(jittered, 0.75 * lattice);
}

// The disorder warning of the run: without the shifting the lattice collapses into lines at the
// saddle points (disorder rms 0.2 by t = 0.3 at 25 x 25) and the run says so; with it (at most
// 0.017) the run stays quiet.
std::string run_stderr(const std::string& name, const std::string& shifting) {
  const auto out = fresh_dir(name);
  ::testing::internal::CaptureStderr();
  const int status =
      run_case("taylor-green.toml", out,
               at25({"time.end=0.5", "output.interval=0.1", "output.vtu=false",
                     "analysis.charts=false", "scheme.shifting=\"" + shifting + "\""}));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 0) << err;
  return err;
}

TEST(TaylorGreen, TheDisorderWarningFiresWithoutShiftingOnly) {
  const std::string warning = "the particles cluster or open holes";
  EXPECT_NE(run_stderr("taylor-green-none", "none").find(warning), std::string::npos);
  EXPECT_EQ(run_stderr("taylor-green-fickian", "fickian").find(warning), std::string::npos);
}

}  // namespace
}  // namespace sph::testing
