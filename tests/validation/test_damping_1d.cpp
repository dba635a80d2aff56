// The 1-D damping test (paper section 5.1): the density rms decays; the inviscid particle
// oscillation persists while the viscous one decays; a time step well above the stability limit is
// detected and the run stops with a clear status instead of writing NaN output.
#include "run_case.hpp"

#include <cmath>
#include <fstream>

namespace sph::testing {
namespace {

TEST(Damping1D, DensityRmsDecays) {
  const auto out = fresh_dir("damping-viscous");
  ASSERT_EQ(run_case("damping-1d.toml", out), 0);
  const auto s = read_summary(out);
  ASSERT_TRUE(s.count("density_rms_initial"));
  EXPECT_LT(s.at("density_rms_final"), 0.5 * s.at("density_rms_initial"));
}

TEST(Damping1D, InviscidOscillationPersistsViscousOneDecays) {
  const auto inv = fresh_dir("damping-inviscid");
  const auto vis = fresh_dir("damping-nu");
  ASSERT_EQ(run_case("damping-1d.toml", inv, {"fluid.viscosity=0"}), 0);
  ASSERT_EQ(run_case("damping-1d.toml", vis, {"fluid.viscosity=3e-3"}), 0);
  const auto si = read_summary(inv), sv = read_summary(vis);
  const double inv_ratio =
      si.at("velocity_amplitude_last_quarter") / si.at("velocity_amplitude_first_quarter");
  const double vis_ratio =
      sv.at("velocity_amplitude_last_quarter") / sv.at("velocity_amplitude_first_quarter");
  // Measured: inviscid 1.27 -> 0.42 (ratio 0.33; the first peak is the nonlinear expansion into
  // the emptied cell), nu = 3e-3: 0.89 -> 0.0009 (ratio 0.001).
  EXPECT_GT(inv_ratio, 0.1) << "inviscid: the oscillation must persist";
  EXPECT_LT(vis_ratio, 0.02 * inv_ratio) << "viscous: the oscillation must decay";
}

TEST(Damping1D, TooLargeTimeStepIsDetectedAndStopsCleanly) {
  const auto out = fresh_dir("damping-unstable");
  const int status = run_case("damping-1d.toml", out, {"time.dt=4e-3", "fluid.viscosity=0"});
  EXPECT_EQ(status, app::kBlowUp);
  EXPECT_TRUE(std::filesystem::exists(out / "blowup_particles.csv"));
  // The outputs written before the blow-up hold finite values only.
  for (const auto& e : std::filesystem::directory_iterator(out)) {
    if (e.path().extension() != ".vtu") continue;
    const auto d = io::read_vtu(e.path());
    for (double v : d.ux) EXPECT_TRUE(std::isfinite(v)) << e.path();
    for (double v : d.density) EXPECT_TRUE(std::isfinite(v)) << e.path();
  }
}

}  // namespace
}  // namespace sph::testing
