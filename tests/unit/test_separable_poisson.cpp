// The filled box's separable Poisson solver (sim/separable_poisson.hpp): its 1-D eigen-
// decompositions against the closed forms, its solutions against the CHOLMOD factor's on random
// right-hand sides for every kind of box side, second order through
// PoissonSolver, and the same bits for 1, 2 and 3 threads.
#include "sim/aux_mesh.hpp"
#include "sim/separable_poisson.hpp"
#include "solver_comparison.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace sph {
namespace {

constexpr double kPi = std::numbers::pi;
using BoxSolver = PoissonSolver<2>::BoxSolver;

using testing::random_values;
using testing::relative_difference;

// ------------------------------------------------------------------------------------------------
// The 1-D operators' eigen-decompositions

struct ClosedForm {
  SeparableAxis axis;
  // Eigenvalue k times dx^2 and eigenvector k at cell i (unnormalised); degenerate: no vectors.
  std::function<double(int)> lambda;
  std::function<double(int, int)> vector;
};

TEST(SeparablePoisson, EigenDecompositionsEqualTheClosedForms) {
  const int n = 13;
  const double h = 0.1;
  auto s2 = [](double x) { return std::sin(x) * std::sin(x); };
  std::vector<ClosedForm> forms = {
      // walls: the cosines of the DCT-II
      {{n, h, false, {false, false}},
       [&](int k) { return 4 * s2(kPi * k / (2.0 * n)); },
       [&](int k, int i) { return std::cos(kPi * k * (i + 0.5) / n); }},
      // two Dirichlet faces: sines
      {{n, h, false, {true, true}},
       [&](int k) { return 4 * s2(kPi * (k + 1) / (2.0 * n)); },
       [&](int k, int i) { return std::sin(kPi * (k + 1) * (i + 0.5) / n); }},
      // a wall below, a Dirichlet face above: quarter-wave cosines
      {{n, h, false, {false, true}},
       [&](int k) { return 4 * s2(kPi * (2 * k + 1) / (4.0 * n)); },
       [&](int k, int i) { return std::cos(kPi * (k + 0.5) * (i + 0.5) / n); }},
      // periodic: 4 sin^2(pi j / n), each but j = 0 twice (j and n - j)
      {{n + 1, h, true, {false, false}},
       [&](int k) { return 4 * s2(kPi * ((k + 1) / 2) / (n + 1.0)); },
       nullptr},
  };
  for (const ClosedForm& f : forms) {
    SeparablePoisson<2> s({f.axis, SeparableAxis{3, 1.0, false, {false, false}}},
                          SeparablePoisson<2>::Method::Dense);
    const auto& lambda = s.eigenvalues(0);
    const auto& q = s.eigenvectors(0);
    const int m = f.axis.cells;
    ASSERT_EQ(lambda.size(), m);
    const Eigen::MatrixXd t = SeparablePoisson<2>::axis_operator(f.axis);
    EXPECT_LT((t * q - q * lambda.asDiagonal()).norm(), 1e-10 * t.norm());
    EXPECT_LT((q.transpose() * q - Eigen::MatrixXd::Identity(m, m)).norm(), 1e-13);
    // The modes in ascending order (the solver keeps the even ones first).
    std::vector<int> order(static_cast<std::size_t>(m));
    for (int k = 0; k < m; ++k) order[static_cast<std::size_t>(k)] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](int i, int j) { return lambda[i] < lambda[j]; });
    for (int k = 0; k < m; ++k) {
      const int j = order[static_cast<std::size_t>(k)];
      EXPECT_NEAR(lambda[j] * h * h, f.lambda(k), 1e-12) << "k " << k;
      if (!f.vector) continue;
      Eigen::VectorXd v(m);
      for (int i = 0; i < m; ++i) v[i] = f.vector(k, i);
      EXPECT_NEAR(std::abs(v.normalized().dot(q.col(j))), 1.0, 1e-12) << "k " << k;
    }
    const bool singular = !f.axis.dirichlet[0] && !f.axis.dirichlet[1];
    if (singular) {  // the zero mode: exactly zero and exactly the constant
      EXPECT_EQ(lambda[0], 0.0);
      for (int i = 0; i < m; ++i) EXPECT_EQ(q(i, 0), 1.0 / std::sqrt(static_cast<double>(m)));
    }
  }
}

// ------------------------------------------------------------------------------------------------
// Against the CHOLMOD factor

// phi of PoissonSolver with the given box solver (constant coefficient beta).
template <int D>
std::vector<double> poisson(const AuxMesh<D>& mesh, typename PoissonSolver<D>::BoxSolver box,
                            const std::vector<double>& q, double beta = 1.0) {
  PoissonSolver<D> solver(mesh);
  solver.set_box_solver(box);
  solver.set_constant_coefficient(beta);
  std::vector<double> phi(mesh.size());
  solver.solve(q, phi);
  EXPECT_EQ(solver.uses_separable(), box == PoissonSolver<D>::BoxSolver::Separable);
  EXPECT_EQ(solver.numeric_factorisations(), box == PoissonSolver<D>::BoxSolver::Separable ? 0 : 1);
  EXPECT_LT(solver.last_residual(), 1e-11);
  return phi;
}

// Both methods directly and through PoissonSolver, against the factor: to round-off.
template <int D>
void expect_equals_cholmod(const AuxMesh<D>& mesh, unsigned seed) {
  using B = typename PoissonSolver<D>::BoxSolver;
  using M = typename SeparablePoisson<D>::Method;
  const auto q = random_values(mesh.size(), seed);
  const auto reference = poisson<D>(mesh, B::Cholmod, q, 2.5);
  EXPECT_LT(relative_difference(poisson<D>(mesh, B::Separable, q, 2.5), reference), 1e-12);
  // SeparablePoisson: M x = -(q - mean) / beta, the zero-mean solution.
  double mean = 0.0;
  for (double v : q) mean += v;
  mean = mesh.has_dirichlet() ? 0.0 : mean / static_cast<double>(q.size());
  std::vector<double> b(q.size()), x(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) b[i] = -(q[i] - mean) / 2.5;
  for (M method : {M::Dense, M::Tridiagonal}) {
    if (method == M::Tridiagonal && mesh.periodic(D - 1)) continue;
    SeparablePoisson<D> s(separable_axes(mesh), method);
    s.solve(b, x);
    EXPECT_LT(relative_difference(x, reference), 1e-12)
        << (method == M::Dense ? "dense" : "tridiagonal");
    if (s.singular()) {
      double xm = 0.0;
      for (double v : x) xm += v;
      EXPECT_LT(std::abs(xm / static_cast<double>(x.size())), 1e-14);
    }
  }
}

template <int D>
Box<D> box(const Vec<D>& hi) {
  return Box<D>{Vec<D>::Zero(), hi};
}

TEST(SeparablePoisson, EqualsCholmodForEveryKindOfSide) {
  using Faces = std::array<std::array<bool, 2>, 2>;
  const Box<2> square = box<2>(Vec<2>(1.0, 1.0));
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {false, false}), 1);  // walls
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {true, false}), 2);   // periodic x
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {false, true}), 3);   // periodic y
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {true, true}), 4);    // both
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {false, false}, Faces{{{false, true}, {}}}),
                        5);  // a Dirichlet face (an outlet at x = 1)
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {true, false}, Faces{{{}, {true, false}}}),
                        6);  // periodic x, an outlet at y = 0
  expect_equals_cholmod(AuxMesh<2>(square, 1.0 / 24, {false, false}, Faces{{{true, true}, {}}}),
                        7);  // two Dirichlet faces
  // Anisotropic: 30 x 17 cells of 0.1 x 0.2 (dx != dy, nx != ny) and the transposed box.
  expect_equals_cholmod(AuxMesh<2>(box<2>(Vec<2>(3.0, 1.7)), 0.1, {false, false}), 8);
  expect_equals_cholmod(AuxMesh<2>(box<2>(Vec<2>(1.7, 3.0)), 0.1, {true, false}), 9);
  // Degenerate axes: one cell across, and a periodic axis of two cells (two faces, one pair).
  expect_equals_cholmod(AuxMesh<2>(box<2>(Vec<2>(0.1, 1.0)), 0.1, {false, false}), 10);
  expect_equals_cholmod(AuxMesh<2>(box<2>(Vec<2>(1.0, 0.1)), 0.1, {false, true}), 11);
  expect_equals_cholmod(AuxMesh<2>(box<2>(Vec<2>(0.2, 1.0)), 0.1, {true, false}), 12);
  // 3-D: walls, mixed periodic, a Dirichlet face, anisotropic.
  const Box<3> cube = box<3>(Vec<3>(1.0, 1.0, 1.0));
  expect_equals_cholmod(AuxMesh<3>(cube, 1.0 / 9, {false, false, false}), 13);
  expect_equals_cholmod(AuxMesh<3>(cube, 1.0 / 9, {true, false, true}), 14);
  std::array<std::array<bool, 2>, 3> outlet{};
  outlet[2][1] = true;
  expect_equals_cholmod(AuxMesh<3>(cube, 1.0 / 9, {true, false, false}, outlet), 15);
  expect_equals_cholmod(AuxMesh<3>(box<3>(Vec<3>(1.2, 0.7, 0.5)), 0.1, {false, true, false}), 16);
}

// The preconditioner of PreconditionedCG: the same iterates to round-off, so the same iterations
// and solution.
TEST(SeparablePoisson, PreconditionerEqualsTheFactors) {
  using S = PoissonSolver<2>::VariableStrategy;
  for (bool periodic : {false, true}) {
    const AuxMesh<2> mesh(box<2>(Vec<2>(1.0, 1.0)), 1.0 / 32, {periodic, false});
    const auto q = random_values(mesh.size(), 21);
    auto beta = random_values(mesh.size(), 22);
    for (double& b : beta) b = 1.0 + 0.05 * b;
    std::vector<std::vector<double>> phi(2, std::vector<double>(mesh.size()));
    std::vector<int> iterations;
    for (BoxSolver box : {BoxSolver::Cholmod, BoxSolver::Separable}) {
      PoissonSolver<2> solver(mesh);
      solver.set_box_solver(box);
      solver.set_cg_tolerance(1e-12);
      solver.set_coefficient(beta, S::PreconditionedCG);
      solver.solve(q, phi[iterations.size()]);
      EXPECT_LT(solver.last_residual(), 1e-11);
      iterations.push_back(solver.last_iterations());
    }
    EXPECT_EQ(iterations[0], iterations[1]);
    EXPECT_GT(iterations[0], 1);
    EXPECT_LT(relative_difference(phi[1], phi[0]), 1e-11);
  }
}

// ------------------------------------------------------------------------------------------------
// Through PoissonSolver: the conventions and the order of the method

template <int D>
double manufactured_error(int n, const std::array<bool, D>& periodic,
                          const std::array<std::array<bool, 2>, D>& dirichlet,
                          const std::function<double(const Vec<D>&)>& phi,
                          const std::function<double(const Vec<D>&)>& q) {
  const AuxMesh<D> mesh(Box<D>{Vec<D>::Zero(), Vec<D>::Ones()}, 1.0 / n, periodic, dirichlet);
  PoissonSolver<D> solver(mesh);
  solver.set_box_solver(PoissonSolver<D>::BoxSolver::Separable);
  std::vector<double> qc(mesh.size()), exact(mesh.size()), out(mesh.size());
  double mean = 0.0;
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    qc[i] = q(mesh.centre(i));
    exact[i] = phi(mesh.centre(i));
    mean += exact[i];
  }
  mean = mesh.has_dirichlet() ? 0.0 : mean / static_cast<double>(mesh.size());
  solver.solve(qc, out);
  EXPECT_TRUE(solver.uses_separable());
  double e = 0.0;
  for (std::size_t i = 0; i < mesh.size(); ++i) e = std::max(e, std::abs(out[i] - exact[i] + mean));
  return e;
}

TEST(SeparablePoisson, ManufacturedSolutionsConvergeSecondOrder) {
  auto order = [](const std::vector<double>& e) {
    for (std::size_t k = 1; k < e.size(); ++k) EXPECT_GE(std::log2(e[k - 1] / e[k]), 1.8);
  };
  using F2 = std::array<std::array<bool, 2>, 2>;
  std::vector<double> walls, outlet, mixed;
  for (int n : {16, 32, 64}) {
    walls.push_back(manufactured_error<2>(
        n, {false, false}, F2{},
        [](const Vec<2>& x) { return std::cos(kPi * x[0]) * std::cos(kPi * x[1]); },
        [](const Vec<2>& x) {
          return -2 * kPi * kPi * std::cos(kPi * x[0]) * std::cos(kPi * x[1]);
        }));
    outlet.push_back(manufactured_error<2>(
        n, {false, false}, F2{{{false, true}, {}}},
        [](const Vec<2>& x) { return std::cos(kPi * x[0] / 2) * std::cos(kPi * x[1]); },
        [](const Vec<2>& x) {
          return -1.25 * kPi * kPi * std::cos(kPi * x[0] / 2) * std::cos(kPi * x[1]);
        }));
    mixed.push_back(manufactured_error<2>(
        n, {true, false}, F2{},
        [](const Vec<2>& x) { return std::sin(2 * kPi * x[0]) * std::cos(kPi * x[1]); },
        [](const Vec<2>& x) {
          return -5 * kPi * kPi * std::sin(2 * kPi * x[0]) * std::cos(kPi * x[1]);
        }));
  }
  order(walls);
  order(outlet);
  order(mixed);
  EXPECT_LT(walls.back(), 1e-3);
  EXPECT_LT(outlet.back(), 2e-3);
  std::vector<double> e3;
  for (int n : {8, 16})
    e3.push_back(manufactured_error<3>(
        n, {false, true, false}, {},
        [](const Vec<3>& x) {
          return std::cos(kPi * x[0]) * std::sin(2 * kPi * x[1]) * std::cos(kPi * x[2]);
        },
        [](const Vec<3>& x) {
          return -6 * kPi * kPi * std::cos(kPi * x[0]) * std::sin(2 * kPi * x[1]) *
                 std::cos(kPi * x[2]);
        }));
  order(e3);
}

// Auto: the separable solve where its work per cell is small (the threshold in sim/aux_mesh.cpp),
// never with a geometry nor in 1-D.
TEST(SeparablePoisson, AutoChoosesByWorkPerCell) {
  auto uses = [](const AuxMesh<2>& mesh) {
    PoissonSolver<2> solver(mesh);
    return solver.uses_separable();
  };
  EXPECT_TRUE(uses(AuxMesh<2>(box<2>(Vec<2>(1.0, 1.0)), 1.0 / 80, {false, false})));
  EXPECT_TRUE(uses(AuxMesh<2>(box<2>(Vec<2>(1.0, 1.0)), 1.0 / 240, {false, false})));
  // 500 cells along x (transformed, 250 per cell), 8 along y.
  EXPECT_FALSE(uses(AuxMesh<2>(box<2>(Vec<2>(50.0, 0.8)), 0.1, {false, false})));
  EXPECT_TRUE(uses(AuxMesh<2>(box<2>(Vec<2>(0.8, 50.0)), 0.1, {false, false})));
  // Periodic both ways: dense, both axes transformed.
  EXPECT_TRUE(uses(AuxMesh<2>(box<2>(Vec<2>(1.0, 1.0)), 1.0 / 160, {true, true})));
  EXPECT_FALSE(uses(AuxMesh<2>(box<2>(Vec<2>(1.0, 1.0)), 1.0 / 240, {true, true})));
  AuxMesh<2> mesh(box<2>(Vec<2>(1.0, 1.0)), 1.0 / 20, {false, false});
  PoissonSolver<2> solver(mesh);
  solver.set_geometry(MeshGeometry<2>{});
  EXPECT_FALSE(solver.uses_separable());
  PoissonSolver<1> line(AuxMesh<1>(box<1>(Vec<1>(1.0)), 0.05, {false}));
  EXPECT_FALSE(line.uses_separable());
}

// ------------------------------------------------------------------------------------------------
// Threads

template <int D>
void expect_same_bits_for_any_threads(const AuxMesh<D>& mesh,
                                      typename SeparablePoisson<D>::Method method) {
  SeparablePoisson<D> s(separable_axes(mesh), method);
  auto b = random_values(mesh.size(), 41);
  double mean = 0.0;
  for (double v : b) mean += v;
  for (double& v : b) v -= mean / static_cast<double>(b.size());
  std::vector<std::vector<double>> x(3, std::vector<double>(mesh.size()));
  const int saved = omp_get_max_threads();
  for (int t = 1; t <= 3; ++t) {
    omp_set_num_threads(t);
    s.solve(b, x[static_cast<std::size_t>(t - 1)]);
  }
  omp_set_num_threads(saved);
  for (int t = 2; t <= 3; ++t)
    for (std::size_t i = 0; i < b.size(); ++i)
      ASSERT_EQ(x[static_cast<std::size_t>(t - 1)][i], x[0][i]) << t << " threads, cell " << i;
}

TEST(SeparablePoisson, SameBitsForOneTwoAndThreeThreads) {
  using M2 = SeparablePoisson<2>::Method;
  // Below and above the size from which the solve runs in parallel.
  for (double spacing : {1.0 / 40, 1.0 / 130}) {
    const AuxMesh<2> walls(box<2>(Vec<2>(1.0, 0.8)), spacing, {false, false});
    expect_same_bits_for_any_threads(walls, M2::Tridiagonal);
    expect_same_bits_for_any_threads(walls, M2::Dense);
    expect_same_bits_for_any_threads(AuxMesh<2>(box<2>(Vec<2>(1.0, 1.0)), spacing, {true, true}),
                                     M2::Dense);
  }
  expect_same_bits_for_any_threads(
      AuxMesh<3>(box<3>(Vec<3>(1.0, 1.0, 1.0)), 1.0 / 24, {false, true, false}),
      SeparablePoisson<3>::Method::Tridiagonal);
}

}  // namespace
}  // namespace sph
