// Moving least squares (MLS) at a point x from weighted samples (r_i, f_i): the fit
// f(r) = c . q(r - x) minimising sum_i w_i (f_i - c . q(r_i - x))^2, with the basis q(d) = (1, d)
// (linear, N = D + 1: exact for a linear field, second order where the samples lie on one side of
// x, as at a wall) or (1, d, the second-degree monomials of d) (quadratic, 2-D: N = 6). Its value
// at x is c_0. The moments A = sum w q q^T and b = sum w f q are accumulated sample by sample.
#pragma once

#include "types.hpp"

#include <Eigen/Dense>

namespace sph {

template <int D, int N = D + 1>
struct MlsMoments {
  static_assert(N == D + 1 || (D == 2 && N == 6), "a linear basis, or the quadratic one in 2-D");
  using Basis = Eigen::Matrix<double, N, 1>;
  Eigen::Matrix<double, N, N> a = Eigen::Matrix<double, N, N>::Zero();
  Basis b = Basis::Zero();

  static Basis basis(const Vec<D>& d) {
    Basis q;
    q(0) = 1.0;
    for (int k = 0; k < D; ++k) q(k + 1) = d[k];
    if constexpr (N == 6) {
      q(3) = d[0] * d[0];
      q(4) = d[0] * d[1];
      q(5) = d[1] * d[1];
    }
    return q;
  }
  // A sample at offset d = r - x from the point, with weight w and value f.
  void add(const Vec<D>& d, double w, double f) {
    const Basis q = basis(d);
    a += (w * q) * q.transpose();
    b += (w * f) * q;
  }
  // The fit's value at the point, or NaN where there is no sample or the fit is singular (A's
  // reciprocal condition number below min_rcond).
  double value(double min_rcond) const {
    if (!(a(0, 0) > 0)) return NAN;
    const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(a);
    if (ldlt.info() != Eigen::Success || ldlt.rcond() < min_rcond) return NAN;
    return ldlt.solve(b)(0);
  }
  // The same, falling back to the weighted mean b_0 / A_00 where the fit is singular (no check of
  // the factorisation's sign), and to 0 without a sample.
  double value_or_mean(double min_rcond) const {
    const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(a);
    if (!(a(0, 0) > 0) || ldlt.rcond() < min_rcond) return a(0, 0) > 0 ? b(0) / a(0, 0) : 0.0;
    return ldlt.solve(b)(0);
  }
};

}  // namespace sph
