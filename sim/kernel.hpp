// Cubic-spline kernel, paper eq. (2.4), support 2h.
#pragma once

#include "types.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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
