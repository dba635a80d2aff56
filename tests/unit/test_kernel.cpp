// Kernel tests: normalisation, gradient antisymmetry and second moments in 1-D, 2-D and 3-D.
#include "sim/kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sph {
namespace {

// Integrates f over a D-cube of half-width 2h with the midpoint rule on n^D points.
template <int D, class F>
double integrate(double h, int n, F&& f) {
  const double a = 2.0 * h;
  const double dx = 2.0 * a / n;
  double sum = 0.0;
  std::array<int, 3> idx{0, 0, 0};
  const long total = static_cast<long>(std::pow(n, D));
  for (long k = 0; k < total; ++k) {
    long rem = k;
    Vec<D> x;
    for (int d = 0; d < D; ++d) {
      idx[d] = static_cast<int>(rem % n);
      rem /= n;
      x[d] = -a + (idx[d] + 0.5) * dx;
    }
    sum += f(x);
  }
  return sum * std::pow(dx, D);
}

template <int D>
void check_normalisation(int n, double tol) {
  const double h = 0.37;
  CubicSpline<D> w(h);
  const double integral = integrate<D>(h, n, [&](const Vec<D>& x) { return w.value(x.norm()); });
  EXPECT_NEAR(integral, 1.0, tol) << "dimension " << D;
}

TEST(Kernel, NormalisationIsOneIn1D) { check_normalisation<1>(4000, 1e-6); }
TEST(Kernel, NormalisationIsOneIn2D) { check_normalisation<2>(400, 1e-4); }
TEST(Kernel, NormalisationIsOneIn3D) { check_normalisation<3>(100, 1e-3); }

template <int D>
void check_second_moment(int n, double tol) {
  // For a radially symmetric kernel, int x_i x_j W = delta_ij * c h^2; the first moment vanishes.
  const double h = 0.5;
  CubicSpline<D> w(h);
  const double m1 = integrate<D>(h, n, [&](const Vec<D>& x) { return x[0] * w.value(x.norm()); });
  EXPECT_NEAR(m1, 0.0, tol);
  const double m2 =
      integrate<D>(h, n, [&](const Vec<D>& x) { return x.squaredNorm() * w.value(x.norm()); });
  EXPECT_GT(m2, 0.0);
  EXPECT_LT(m2, 4.0 * D * h * h);
  if constexpr (D == 1) {
    // 1-D closed form: 2 (2/(3h)) [int_0^h x^2 (1 - 1.5 q^2 + 0.75 q^3) dx
    //                               + int_h^2h x^2 (2 - q)^3 / 4 dx] = h^2 / 3.
    EXPECT_NEAR(m2, h * h / 3.0, tol);
  }
}

TEST(Kernel, MomentsIn1D) { check_second_moment<1>(4000, 1e-6); }
TEST(Kernel, MomentsIn2D) { check_second_moment<2>(400, 1e-4); }
TEST(Kernel, MomentsIn3D) { check_second_moment<3>(80, 1e-3); }

template <int D>
void check_gradient() {
  const double h = 0.8;
  CubicSpline<D> w(h);
  std::srand(7);
  for (int k = 0; k < 200; ++k) {
    Vec<D> rab = Vec<D>::Random() * 1.2 * h;
    const double r = rab.norm();
    const Vec<D> gab = w.gradient(rab, r);
    const Vec<D> gba = w.gradient(-rab, r);
    // grad_a W_ab = - grad_b W_ba: antisymmetric, and points towards b (W decreases with r).
    EXPECT_LT((gab + gba).norm(), 1e-14);
    if (r < 2 * h) {
      EXPECT_LE(gab.dot(rab), 0.0);
    }
    // Against a central finite difference of the value.
    const double eps = 1e-6;
    for (int d = 0; d < D; ++d) {
      Vec<D> e = Vec<D>::Zero();
      e[d] = eps;
      const double fd = (w.value((rab + e).norm()) - w.value((rab - e).norm())) / (2 * eps);
      EXPECT_NEAR(gab[d], fd, 1e-6 / std::pow(h, D + 1));
    }
  }
  // Continuity of value and derivative at q = 1 and compact support at q = 2.
  EXPECT_NEAR(w.value(h * (1 - 1e-12)), w.value(h * (1 + 1e-12)), 1e-9);
  EXPECT_NEAR(w.derivative(h * (1 - 1e-12)), w.derivative(h * (1 + 1e-12)), 1e-9);
  EXPECT_EQ(w.value(2 * h), 0.0);
  EXPECT_EQ(w.derivative(2 * h), 0.0);
}

TEST(Kernel, GradientIsAntisymmetricAndMatchesFiniteDifferences1D) { check_gradient<1>(); }
TEST(Kernel, GradientIsAntisymmetricAndMatchesFiniteDifferences2D) { check_gradient<2>(); }
TEST(Kernel, GradientIsAntisymmetricAndMatchesFiniteDifferences3D) { check_gradient<3>(); }

}  // namespace
}  // namespace sph
