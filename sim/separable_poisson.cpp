// The filled box's constant-coefficient Poisson problem by the eigen-decompositions of its 1-D
// operators (separable_poisson.hpp).
#include "separable_poisson.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace sph {

namespace {

using Matrix = Eigen::MatrixXd;
using Strided = Eigen::Map<Matrix, 0, Eigen::OuterStride<>>;
using ConstStrided = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;

// The blocks the work is cut into: fixed by the mesh's sizes only (the same products, so the same
// bits, for any number of threads), about 8 columns or rows of cells each.
constexpr std::size_t kBlock = 32;
// Below this many cells a solve runs on one thread (the products are too small to share).
constexpr std::size_t kParallelCells = 2048;

}  // namespace

template <int D>
Eigen::MatrixXd SeparablePoisson<D>::axis_operator(const SeparableAxis& axis) {
  const int n = axis.cells;
  const double w = 1.0 / (axis.spacing * axis.spacing);
  Matrix t = Matrix::Zero(n, n);
  auto face = [&](int i, int j) {  // a face between cells i and j: flux w (phi_j - phi_i)
    t(i, i) += w;
    t(j, j) += w;
    t(i, j) -= w;
    t(j, i) -= w;
  };
  for (int i = 0; i + 1 < n; ++i) face(i, i + 1);
  if (axis.periodic && n > 1) face(n - 1, 0);  // n = 2: a second face between the same two
  if (axis.dirichlet[0]) t(0, 0) += 2.0 * w;   // the ghost value is minus the cell's
  if (axis.dirichlet[1]) t(n - 1, n - 1) += 2.0 * w;
  return t;
}

template <int D>
typename SeparablePoisson<D>::Method SeparablePoisson<D>::best_method(const Axes& axes) {
  return axes[D - 1].periodic ? Method::Dense : Method::Tridiagonal;
}

template <int D>
double SeparablePoisson<D>::work_per_cell(const Axes& axes, Method method) {
  double work = 0.0;
  for (int a = 0; a < (method == Method::Dense ? D : D - 1); ++a) {
    work += has_mirror(axes[a]) ? axes[a].cells / 2 : axes[a].cells;
  }
  return work;
}

template <int D>
SeparablePoisson<D>::SeparablePoisson(const Axes& axes, Method method) : method_(method) {
  static_assert(D >= 2, "SeparablePoisson: the 1-D problem stays with PoissonSolver's factor");
  if (method == Method::Tridiagonal && axes[D - 1].periodic)
    throw std::invalid_argument("SeparablePoisson: tridiagonal solves on a periodic last axis");
  // Eigen would split a large product among the OpenMP threads by itself, differently for each
  // number of threads: the partition here is the only one.
  Eigen::setNbThreads(1);
  size_ = 1;
  singular_ = true;
  for (int a = 0; a < D; ++a) {
    if (axes[a].cells < 1 || !(axes[a].spacing > 0.0) ||
        (axes[a].periodic && (axes[a].dirichlet[0] || axes[a].dirichlet[1])))
      throw std::invalid_argument("SeparablePoisson: axis " + std::to_string(a) + " is invalid");
    n_[a] = axes[a].cells;
    size_ *= static_cast<std::size_t>(n_[a]);
    decompose(a, axes[a]);
    singular_ = singular_ && !axes[a].dirichlet[0] && !axes[a].dirichlet[1];
  }
  if (method_ == Method::Dense) {
    inv_sum_.resize(size_);
    for (std::size_t id = 0; id < size_; ++id)  // the zero mode dropped
      inv_sum_[id] = (singular_ && id == 0) ? 0.0 : 1.0 / eigenvalue_sum(id, D);
  } else {
    const Matrix t = axis_operator(axes[D - 1]);
    const int nl = n_[D - 1];
    diag_.resize(static_cast<std::size_t>(nl));
    off_.assign(static_cast<std::size_t>(nl), 0.0);
    for (int k = 0; k < nl; ++k) {
      diag_[static_cast<std::size_t>(k)] = t(k, k);
      if (k + 1 < nl) off_[static_cast<std::size_t>(k)] = t(k, k + 1);
    }
    modes_ = size_ / static_cast<std::size_t>(nl);
    factor_tridiagonal();
    if (singular_) mode0_.resize(static_cast<std::size_t>(nl));
  }
  work_.resize(3 * size_);
}

// Eigen-decomposition of T_a: whole, or with a mirror (ends alike) its even part on the vectors
// (x_i + x_{n-1-i}) / sqrt 2 (and x_{n/2} alone for n odd) and its odd part on the differences.
template <int D>
void SeparablePoisson<D>::decompose(int a, const SeparableAxis& spec) {
  const Matrix t = axis_operator(spec);
  const int n = spec.cells, half = n / 2, ne = n - half;
  mirror_[a] = has_mirror(spec);
  auto eigen = [](const Matrix& m, Eigen::VectorXd& values, Matrix& vectors) {
    Eigen::SelfAdjointEigenSolver<Matrix> eig(m);
    if (eig.info() != Eigen::Success)
      throw std::runtime_error("SeparablePoisson: eigen-decomposition failed");
    values = eig.eigenvalues();  // ascending
    vectors = eig.eigenvectors();
  };
  if (!mirror_[a]) {
    eigen(t, lambda_[a], q_[a]);
  } else {
    Matrix e = Matrix::Zero(n, ne), o = Matrix::Zero(n, half);  // orthonormal even and odd bases
    const double r = std::sqrt(0.5);
    for (int i = 0; i < half; ++i) {
      e(i, i) = e(n - 1 - i, i) = o(i, i) = r;
      o(n - 1 - i, i) = -r;
    }
    if (ne > half) e(half, half) = 1.0;
    Eigen::VectorXd le, lo;
    Matrix ve, vo;
    eigen(e.transpose() * t * e, le, ve);
    eigen(o.transpose() * t * o, lo, vo);
    lambda_[a].resize(n);
    lambda_[a] << le, lo;
    q_[a].resize(n, n);
    q_[a] << e * ve, o * vo;
  }
  const bool axis_singular = !spec.dirichlet[0] && !spec.dirichlet[1];
  if (axis_singular) {
    // Walls or periodic: the constant is the null space (simple: the cells are a connected
    // chain). Set it exactly, so that dropping it is removing the mean.
    const double scale = lambda_[a].cwiseAbs().maxCoeff() + 1.0 / (spec.spacing * spec.spacing);
    const double c = 1.0 / std::sqrt(static_cast<double>(n));
    const double sign = q_[a].col(0).sum() < 0.0 ? -1.0 : 1.0;
    const double off = (sign * q_[a].col(0).array() - c).abs().maxCoeff();
    const double next =
        n > 1 ? lambda_[a].tail(n - 1).minCoeff() : std::numeric_limits<double>::infinity();
    if (std::abs(lambda_[a][0]) > 1e-10 * scale || next < 1e-8 * scale || off > 1e-8)
      throw std::logic_error("SeparablePoisson: axis " + std::to_string(a) +
                             ": the null space is not the constant alone");
    lambda_[a][0] = 0.0;
    q_[a].col(0).setConstant(c);
  }
  if (mirror_[a]) {
    even_[a] = q_[a].topLeftCorner(ne, ne);
    odd_[a] = q_[a].block(0, ne, half, half);
  }
}

template <int D>
double SeparablePoisson<D>::eigenvalue_sum(std::size_t mode, int axes) const {
  double sum = 0.0;
  for (int a = 0; a < axes; ++a) {
    sum += lambda_[a][static_cast<Eigen::Index>(mode % static_cast<std::size_t>(n_[a]))];
    mode /= static_cast<std::size_t>(n_[a]);
  }
  return sum;
}

// Per mode m of the axes but the last (eigenvalue sum Lambda): the L U factors of the tridiagonal
// T_last + Lambda I, L with unit diagonal (multipliers), U with the pivots and T's off-diagonal.
template <int D>
void SeparablePoisson<D>::factor_tridiagonal() {
  const auto nl = static_cast<std::size_t>(n_[D - 1]);
  mult_.assign(nl * modes_, 0.0);
  inv_pivot_.assign(nl * modes_, 0.0);
  for (std::size_t m = 0; m < modes_; ++m) {
    if (singular_ && m == 0) continue;  // singular: zero_mode_of_last_axis()
    const double lambda = eigenvalue_sum(m, D - 1);
    double pivot = diag_[0] + lambda;
    inv_pivot_[m] = 1.0 / pivot;
    for (std::size_t k = 1; k < nl; ++k) {
      const double l = off_[k - 1] / pivot;
      mult_[k * modes_ + m] = l;
      pivot = diag_[k] + lambda - l * off_[k - 1];
      inv_pivot_[k * modes_ + m] = 1.0 / pivot;
    }
  }
}

template <int D>
template <class X, class Y, class S>
void SeparablePoisson<D>::transform_panel(int axis, bool forward, const X& x, Y&& y, S&& s) const {
  const Matrix& q = q_[axis];
  if (!mirror_[axis]) {
    if (forward)
      y.noalias() = q.transpose() * x;
    else
      y.noalias() = q * x;
    return;
  }
  const Matrix &e = even_[axis], &o = odd_[axis];
  const Eigen::Index half = o.rows(), ne = e.rows();
  if (forward) {  // sums and differences of the mirrored cells, then the halves' products
    s.topRows(half) = x.topRows(half) + x.bottomRows(half).colwise().reverse();
    if (ne > half) s.row(half) = x.row(half);
    s.bottomRows(half) = x.topRows(half) - x.bottomRows(half).colwise().reverse();
    y.topRows(ne).noalias() = e.transpose() * s.topRows(ne);
    y.bottomRows(half).noalias() = o.transpose() * s.bottomRows(half);
  } else {
    s.topRows(ne).noalias() = e * x.topRows(ne);
    s.bottomRows(half).noalias() = o * x.bottomRows(half);
    y.topRows(half) = s.topRows(half) + s.bottomRows(half);
    if (ne > half) y.row(half) = s.row(half);
    y.bottomRows(half) = (s.topRows(half) - s.bottomRows(half)).colwise().reverse();
  }
}

template <int D>
void SeparablePoisson<D>::transform(int axis, bool forward, const double* in, double* out,
                                    double* scratch) const {
  const auto na = static_cast<std::size_t>(n_[axis]);
  std::size_t inner = 1;
  for (int b = 0; b < axis; ++b) inner *= static_cast<std::size_t>(n_[b]);
  const std::size_t outer = size_ / (inner * na);
  const auto ena = static_cast<Eigen::Index>(na);
  if (axis == 0) {  // the columns of the na x outer matrix, kBlock at a time
    const auto blocks = static_cast<std::int64_t>((outer + kBlock - 1) / kBlock);
#pragma omp for schedule(static)
    for (std::int64_t t = 0; t < blocks; ++t) {
      const std::size_t c0 = static_cast<std::size_t>(t) * kBlock;
      const auto w = static_cast<Eigen::Index>(std::min(kBlock, outer - c0));
      transform_panel(axis, forward, Eigen::Map<const Matrix>(in + c0 * na, ena, w),
                      Eigen::Map<Matrix>(out + c0 * na, ena, w),
                      Eigen::Map<Matrix>(scratch + c0 * na, ena, w));
    }
    return;
  }
  // Each of the `outer` slices is an inner x na matrix: its rows, kBlock at a time, as the
  // transposed panel (na x rows).
  const std::size_t row_blocks = (inner + kBlock - 1) / kBlock;
  const auto blocks = static_cast<std::int64_t>(outer * row_blocks);
#pragma omp for schedule(static)
  for (std::int64_t t = 0; t < blocks; ++t) {
    const std::size_t o = static_cast<std::size_t>(t) / row_blocks;
    const std::size_t r0 = (static_cast<std::size_t>(t) % row_blocks) * kBlock;
    const auto h = static_cast<Eigen::Index>(std::min(kBlock, inner - r0));
    const std::size_t at = o * inner * na + r0;
    const Eigen::OuterStride<> stride(static_cast<Eigen::Index>(inner));
    Strided y(out + at, h, ena, stride), s(scratch + at, h, ena, stride);
    transform_panel(axis, forward, ConstStrided(in + at, h, ena, stride).transpose(), y.transpose(),
                    s.transpose());
  }
}

template <int D>
void SeparablePoisson<D>::divide(double* c) const {
  const auto blocks = static_cast<std::int64_t>((size_ + 1023) / 1024);
#pragma omp for schedule(static)
  for (std::int64_t t = 0; t < blocks; ++t) {
    const std::size_t i0 = static_cast<std::size_t>(t) * 1024, i1 = std::min(size_, i0 + 1024);
    for (std::size_t i = i0; i < i1; ++i) c[i] *= inv_sum_[i];
  }
}

// Forward and back substitution of every mode's tridiagonal system, the modes side by side (the
// inner loops run along contiguous memory), kBlock modes per task.
template <int D>
void SeparablePoisson<D>::tridiagonal_solve(double* c) {
  const auto nl = static_cast<std::size_t>(n_[D - 1]);
  const std::size_t mm = modes_;
  const auto blocks = static_cast<std::int64_t>((mm + kBlock - 1) / kBlock);
#pragma omp for schedule(static)
  for (std::int64_t t = 0; t < blocks; ++t) {
    const std::size_t m0 = static_cast<std::size_t>(t) * kBlock, m1 = std::min(mm, m0 + kBlock);
    if (singular_ && m0 == 0)
      for (std::size_t k = 0; k < nl; ++k) mode0_[k] = c[k * mm];
    for (std::size_t k = 1; k < nl; ++k)
      for (std::size_t m = m0; m < m1; ++m)
        c[k * mm + m] -= mult_[k * mm + m] * c[(k - 1) * mm + m];
    for (std::size_t m = m0; m < m1; ++m) c[(nl - 1) * mm + m] *= inv_pivot_[(nl - 1) * mm + m];
    for (std::size_t k = nl - 1; k-- > 0;)
      for (std::size_t m = m0; m < m1; ++m)
        c[k * mm + m] = (c[k * mm + m] - off_[k] * c[(k + 1) * mm + m]) * inv_pivot_[k * mm + m];
    if (singular_ && m0 == 0) zero_mode_of_last_axis(c);
  }
}

// The singular mode (all the other axes' constants): T_last c = r by T_last's pseudo-inverse, its
// constant dropped.
template <int D>
void SeparablePoisson<D>::zero_mode_of_last_axis(double* c) {
  const Matrix& q = q_[D - 1];
  const Eigen::VectorXd& lambda = lambda_[D - 1];
  Eigen::VectorXd s = q.transpose() * Eigen::Map<const Eigen::VectorXd>(mode0_.data(), q.rows());
  s[0] = 0.0;
  for (Eigen::Index k = 1; k < s.size(); ++k) s[k] /= lambda[k];
  const Eigen::VectorXd r = q * s;
  for (Eigen::Index k = 0; k < r.size(); ++k) c[static_cast<std::size_t>(k) * modes_] = r[k];
}

template <int D>
void SeparablePoisson<D>::solve(std::span<const double> b, std::span<double> x) {
  if (b.size() != size_ || x.size() != size_)
    throw std::invalid_argument("SeparablePoisson::solve: field size differs from the mesh");
  const int transformed = method_ == Method::Dense ? D : D - 1;
#pragma omp parallel if (size_ >= kParallelCells)
  {
    double* buffer[2] = {work_.data(), work_.data() + size_};
    double* scratch = work_.data() + 2 * size_;
    const double* from = b.data();
    int next = 0;
    for (int a = 0; a < transformed; ++a) {  // b -> the modes' coefficients
      transform(a, true, from, buffer[next], scratch);
      from = buffer[next];
      next ^= 1;
    }
    double* c = buffer[next ^ 1];
    if (method_ == Method::Dense)
      divide(c);
    else
      tridiagonal_solve(c);
    for (int a = transformed - 1; a >= 0; --a) {  // and back
      double* to = a == 0 ? x.data() : buffer[next];
      transform(a, false, c, to, scratch);
      c = to;
      next ^= 1;
    }
  }
}

template class SeparablePoisson<2>;
template class SeparablePoisson<3>;

}  // namespace sph
