// Cubic-spline kernel, paper eq. (2.4), support 2h.
#pragma once

#include "types.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#if defined(__SSE2__) && defined(__x86_64__) && defined(__GNUC__)
#define SPH_KERNEL_AVX2 1
#include <immintrin.h>
#endif

namespace sph {

template <int D>
class CubicSpline {
 public:
  explicit CubicSpline(double h) : h_(h), inv_h_(1.0 / h), c_(normalisation(h)) {}

  double h() const { return h_; }
  double support() const { return 2.0 * h_; }

  // Normalisation C of eq. (2.4): 2/(3h) in 1-D, 10/(7 pi h^2) in 2-D, 1/(pi h^3) in 3-D.
  static double normalisation(double h) {
    if constexpr (D == 1) return 2.0 / (3.0 * h);
    if constexpr (D == 2) return 10.0 / (7.0 * std::numbers::pi * h * h);
    if constexpr (D == 3) return 1.0 / (std::numbers::pi * h * h * h);
  }

  // W(r, h) for a distance r >= 0. Written without branches as W = C [(2 - q)_+^3 / 4 - (1 -
  // q)_+^3] (x_+ = max(x, 0)), which is eq. (2.4) piece by piece: in a disordered particle set the
  // branch on q < 1 is unpredictable and costs more than the arithmetic.
  double value(double r) const {
    const double q = r * inv_h_;
    const double t = std::max(2.0 - q, 0.0), s = std::max(1.0 - q, 0.0);
    return c_ * (0.25 * t * t * t - s * s * s);
  }

  // dW/dr for a distance r >= 0 (negative inside the support), branch-free like value().
  double derivative(double r) const {
    const double q = r * inv_h_;
    const double t = std::max(2.0 - q, 0.0), s = std::max(1.0 - q, 0.0);
    return c_ * inv_h_ * (3.0 * s * s - 0.75 * t * t);
  }

#if defined(SPH_KERNEL_AVX2)
  // value() and derivative() of four distances (for loops compiled for AVX2): the same operations
  // in the same order, so the same bits (no FMA; the max of a lane with 0 differs from std::max
  // only for -0 and NaN, which 2 - q and 1 - q are not).
  [[gnu::target("avx2")]] __m256d value4(__m256d r) const {
    const __m256d q = _mm256_mul_pd(r, _mm256_set1_pd(inv_h_)), zero = _mm256_setzero_pd();
    const __m256d t = _mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(2.0), q), zero);
    const __m256d s = _mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), q), zero);
    const __m256d t3 = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(0.25), t), t), t);
    const __m256d s3 = _mm256_mul_pd(_mm256_mul_pd(s, s), s);
    return _mm256_mul_pd(_mm256_set1_pd(c_), _mm256_sub_pd(t3, s3));
  }
  [[gnu::target("avx2")]] __m256d derivative4(__m256d r) const {
    const __m256d q = _mm256_mul_pd(r, _mm256_set1_pd(inv_h_)), zero = _mm256_setzero_pd();
    const __m256d t = _mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(2.0), q), zero);
    const __m256d s = _mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), q), zero);
    const __m256d s2 = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(3.0), s), s);
    const __m256d t2 = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(0.75), t), t);
    return _mm256_mul_pd(_mm256_set1_pd(c_ * inv_h_), _mm256_sub_pd(s2, t2));
  }
#endif

  // grad_a W(r_a - r_b) for rab = r_a - r_b at distance r = |rab|.
  Vec<D> gradient(const Vec<D>& rab, double r) const {
    if (r <= 0.0) return Vec<D>::Zero();
    return (derivative(r) / r) * rab;
  }

 private:
  double h_;
  double inv_h_;
  double c_;
};

}  // namespace sph
