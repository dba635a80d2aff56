// A closed tank of one fluid at rest under gravity stays at rest with the incompressible schemes,
// and the pressure written is hydrostatic (the constant g along a bounded axis is a gauge of the
// pressure, not a force the projection has to hold: solver.cpp, compute_accelerations).
#include "io/checkpoint.hpp"
#include "run_case.hpp"

#include <cmath>

namespace sph::testing {
namespace {

constexpr const char* kTank = R"(
[case]
name = "tank"
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
[particles]
spacing = 0.05
h_factor = 1.6
[fluid]
density = 2.0
viscosity = 0.01
[physics]
body_force = [0.0, -3.0]
[time]
end = 3.0
[output]
interval = 1.0
)";

TEST(Hydrostatic, ATankAtRestStaysAtRestWithAHydrostaticPressure) {
  for (const char* scheme : {"projection", "projection-density"}) {
    const auto out = fresh_dir(std::string("tank-") + scheme);
    std::filesystem::create_directories(out);
    {
      std::ofstream f(out / "tank.toml");
      f << kTank;
    }
    app::RunOptions o;
    o.case_file = out / "tank.toml";
    o.out_dir = out / "run";
    o.overrides = {std::string("scheme.name=") + scheme};
    o.quiet = true;
    o.render = false;
    ASSERT_EQ(app::run(o), 0) << scheme;
    const auto c = io::read_checkpoint(out / "run" / "checkpoint.h5");
    double umax = 0;
    for (double u : c.u) umax = std::max(umax, std::abs(u));
    EXPECT_LT(umax, 1e-9) << scheme;  // g dt = 0.03 per step: a wall that leaked would show it
    // p = p0 - rho g y, rho g = 6: between any two particles dp = -6 dy.
    for (std::size_t a = 1; a < c.size(); ++a)
      EXPECT_NEAR(c.p[a] - c.p[0], -6.0 * (c.r[2 * a + 1] - c.r[1]), 1e-9) << scheme;
    EXPECT_EQ(read_summary(out / "run").at("wall_reflections"), 0.0) << scheme;
  }
}

}  // namespace
}  // namespace sph::testing
