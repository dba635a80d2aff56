// A direct solver for the filled box's constant-coefficient Poisson problem (eqs. 3.4 and 3.12 on
// an AuxMesh without a geometry): the finite-volume operator M = -A of PoissonSolver (the
// (2D+1)-point stencil, unit coefficient) is a sum over the axes of 1-D operators,
//   M = sum_a I x .. x T_a x .. x I,
// each T_a symmetric tridiagonal (cyclic on a periodic axis): 2 / dx_a^2 on the diagonal and
// -1 / dx_a^2 beside it, minus 1 / dx_a^2 for a wall face (no flux), plus 2 / dx_a^2 for a
// Dirichlet face (the ghost value minus the cell's). With T_a = Q_a diag(lambda_a) Q_a^T (Eigen's
// SelfAdjointEigenSolver, once), M^{-1} b is the transform of b along every axis with Q_a^T, a
// division by the eigenvalue sums, and the transform back with Q_a. Where both ends of an axis
// are alike (walls, Dirichlet faces, periodic) T_a commutes with the axis' reflection, and its
// even and odd halves are decomposed apart: a transform is then a sum and difference of mirrored
// cells and two products of half the size (half the work).
//   Dense        every axis by dense products (Eigen);
//   Tridiagonal  the axes but the last by dense products, then per mode of those axes the
//                tridiagonal system (T_last + Lambda I) along the last axis (its L U factors made
//                once): half the products (not on a periodic last axis).
// On the singular (all-Neumann / periodic) problem the zero mode, the constant, is dropped: the
// result is the zero-mean solution for the right-hand side with its mean removed (the pseudo-
// inverse). The products run in blocks fixed by the mesh's sizes, each block a product of its own
// (Eigen's own threading off), so the result is the same bit for bit for any number of threads.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace sph {

// One axis of the box (as AuxMesh has it): cells, spacing, periodic or its two faces walls or
// Dirichlet faces ([0] the low one).
struct SeparableAxis {
  int cells = 1;
  double spacing = 1.0;
  bool periodic = false;
  std::array<bool, 2> dirichlet{};
};

template <int D>
class SeparablePoisson {
 public:
  enum class Method { Dense, Tridiagonal };
  using Axes = std::array<SeparableAxis, D>;

  // Throws std::invalid_argument for Tridiagonal on a periodic last axis (best_method() chooses).
  SeparablePoisson(const Axes& axes, Method method);
  static Method best_method(const Axes& axes);
  // The products' work per cell of a solve, in multiply-adds per cell and transform direction:
  // the transformed axes' cells (half of them on an axis with a mirror).
  static double work_per_cell(const Axes& axes, Method method);

  // x = M^+ b (b and x one value per cell, x fastest; they may not alias). Singular: the zero mode
  // of b is dropped and x has zero mean (to round-off).
  void solve(std::span<const double> b, std::span<double> x);

  // The 1-D operator T_a of an axis (n_a x n_a), and its eigen-decomposition as used.
  static Eigen::MatrixXd axis_operator(const SeparableAxis& axis);
  const Eigen::VectorXd& eigenvalues(int axis) const { return lambda_[axis]; }
  const Eigen::MatrixXd& eigenvectors(int axis) const { return q_[axis]; }
  bool singular() const { return singular_; }
  Method method() const { return method_; }

 private:
  // Does T_a commute with the axis' reflection (both ends alike: walls, Dirichlet faces or
  // periodic)? Then its even and odd halves are decomposed apart.
  static bool has_mirror(const SeparableAxis& axis) {
    return axis.dirichlet[0] == axis.dirichlet[1] && axis.cells > 1;
  }
  void decompose(int axis, const SeparableAxis& spec);  // lambda_, q_, even_, odd_ of an axis
  // The sum of the eigenvalues of mode `mode` of the first `axes` axes (x fastest).
  double eigenvalue_sum(std::size_t mode, int axes) const;
  // out = in transformed along `axis` with Q_a^T (forward) or Q_a (back); `scratch` as large.
  void transform(int axis, bool forward, const double* in, double* out, double* scratch) const;
  // The same on one panel: the n_a x w matrices x -> y (columns: lines along the axis).
  template <class X, class Y, class S>
  void transform_panel(int axis, bool forward, const X& x, Y&& y, S&& s) const;
  void divide(double* c) const;       // Dense: by the eigenvalue sums
  void tridiagonal_solve(double* c);  // Tridiagonal: along the last axis, in place
  void factor_tridiagonal();          // the L U factors of every mode's system
  void zero_mode_of_last_axis(
      double* c);  // the singular mode's 1-D problem, by T_last's pseudo-inverse

  std::array<int, D> n_{};
  std::size_t size_ = 0;
  Method method_ = Method::Dense;
  bool singular_ = false;
  // Per axis the eigenvalues and eigenvectors (columns, in the order of the modes' coefficients:
  // with a mirror, the even ones first), and with a mirror the eigenvectors' first halves: the
  // even ones' top ceil(n/2) rows and the odd ones' top floor(n/2) rows.
  std::array<Eigen::VectorXd, D> lambda_;
  std::array<Eigen::MatrixXd, D> q_, even_, odd_;
  std::array<bool, D> mirror_{};
  std::vector<double> inv_sum_;  // Dense: 1 / (sum of the eigenvalues) per mode, 0 at the zero mode
  // Tridiagonal: T_last's diagonal and off-diagonal; per step k along the last axis and mode m of
  // the other axes (at k * modes + m) the elimination's multiplier and inverse pivot.
  std::vector<double> diag_, off_, mult_, inv_pivot_;
  std::size_t modes_ = 1;  // product of the cells of the axes but the last
  std::vector<double> work_, mode0_;
};

}  // namespace sph
