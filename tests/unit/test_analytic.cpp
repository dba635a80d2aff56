// The analytic solutions that the validation cases compare with.
#include "cases/analytic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

namespace {

using sph::cases::erfcx;
using sph::cases::ViscousInterfaceWave;

TEST(Erfcx, MatchesRealErfcAndComplexValues) {
  for (double x : {-3.0, -0.7, 0.0, 0.4, 1.9, 2.6, 6.0})
    EXPECT_NEAR(erfcx({x, 0.0}).real(), std::exp(x * x) * std::erfc(x),
                1e-13 * std::exp(x * x) * std::erfc(x))
        << x;
  // exp(z^2) erfc(z) from mpmath at 30 digits, on both sides of the series/fraction switch.
  struct Ref {
    std::complex<double> z, w;
  };
  const Ref refs[] = {{{0.3, 1.2}, {0.27919901804814111, -0.42566729829387521}},
                      {{2.0, 3.0}, {0.092710766426443334, -0.12831696222826158}},
                      {{-1.0, 0.5}, {1.8964059595453003, -3.6899905885194492}},
                      {{0.1, 4.0}, {0.0039217520989642454, -0.14584316699790472}},
                      {{3.5, 0.2}, {0.15486825226838219, -0.0082433806159462735}},
                      {{0.2, -2.6}, {0.023653491664225121, 0.23583775212770927}}};
  for (const auto& r : refs) EXPECT_LT(std::abs(erfcx(r.z) - r.w), 1e-12 * std::abs(r.w)) << r.z;
}

// The Rayleigh-Taylor case's parameters: k = 2 pi, nu = 0.005, densities 1 below and 2 above, g
// = 1.
TEST(ViscousInterfaceWave, StartsAtRestAndGrowsAtTheNormalModeRate) {
  const double k = 2 * std::numbers::pi;
  const ViscousInterfaceWave w(k, 0.005, 1.0, 2.0, 1.0);
  EXPECT_NEAR(w.amplitude_ratio(0.0), 1.0, 1e-12);
  // From rest: da/dt = 0 at t = 0.
  EXPECT_NEAR((w.amplitude_ratio(1e-6) - 1.0) / 1e-6, 0.0, 1e-3);
  // The normal mode: the root of the 4 x 4 interface conditions' determinant (solved apart by
  // bisection), below the approximation sqrt(A k g + nu^2 k^4) - nu k^2 = 1.2632.
  EXPECT_NEAR(w.normal_mode_rate(), 1.1405873173726, 1e-9);
  const double late = std::log(w.amplitude_ratio(8.0) / w.amplitude_ratio(7.0));
  EXPECT_NEAR(late, w.normal_mode_rate(), 0.01);
  // Values of the formula evaluated with mpmath at 30 digits.
  EXPECT_NEAR(w.amplitude_ratio(1.0), 1.909839016, 1e-8);
  EXPECT_NEAR(w.amplitude_ratio(2.0), 5.684748473, 1e-8);
}

TEST(ViscousInterfaceWave, InviscidLimitIsTheCosh) {
  const double k = 2 * std::numbers::pi, sigma = std::sqrt(k / 3.0);
  const ViscousInterfaceWave w(k, 1e-9, 1.0, 2.0, 1.0);
  for (double t : {0.5, 1.0, 2.0})
    EXPECT_NEAR(w.amplitude_ratio(t), std::cosh(sigma * t), 2e-3 * std::cosh(sigma * t)) << t;
}

TEST(ViscousInterfaceWave, GravityWaveDampsAtLambsRate) {
  // A free surface (upper fluid 1e-6 as dense): a gravity wave of small viscosity decays at
  // 2 nu k^2 (Lamb 1932, section 348).
  const double k = 2 * std::numbers::pi, nu = 1e-4;
  const ViscousInterfaceWave w(k, nu, 1.0, 1e-6, 9.81);
  EXPECT_NEAR(w.normal_mode_rate(), -2 * nu * k * k, 0.03 * 2 * nu * k * k);
}

}  // namespace
