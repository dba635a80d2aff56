// LdlSolve (sim/ldl_solve.hpp), the two-core back-substitution of the Poisson solves: against
// CHOLMOD's own cholmod_solve2 with the same factor, and bit for bit for one and two threads.
#include "sim/ldl_solve.hpp"
#include "solver_comparison.hpp"

#include <cholmod.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <vector>

namespace {

using sph::LdlSolve;

// The 5-point Laplacian of an nx x ny grid plus a shift (definite), upper triangle, stype = 1.
cholmod_sparse* grid_matrix(int nx, int ny, cholmod_common* c) {
  const int n = nx * ny;
  cholmod_triplet* t = cholmod_allocate_triplet(n, n, 3 * n, 1, CHOLMOD_REAL, c);
  auto* ti = static_cast<int*>(t->i);
  auto* tj = static_cast<int*>(t->j);
  auto* tx = static_cast<double*>(t->x);
  std::size_t k = 0;
  auto add = [&](int i, int j, double v) {
    ti[k] = i;
    tj[k] = j;
    tx[k] = v;
    ++k;
  };
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int i = x + nx * y;
      add(i, i, 4.01);
      if (x + 1 < nx) add(i, i + 1, -1.0);
      if (y + 1 < ny) add(i, i + nx, -1.0);
    }
  t->nnz = k;
  cholmod_sparse* a = cholmod_triplet_to_sparse(t, 0, c);
  cholmod_free_triplet(&t, c);
  return a;
}

struct Factored {
  cholmod_common c{};
  cholmod_sparse* a = nullptr;
  cholmod_factor* l = nullptr;
  Factored(int nx, int ny, bool postorder, int ordering = CHOLMOD_METIS) {
    cholmod_start(&c);
    c.print = 0;
    c.supernodal = CHOLMOD_SIMPLICIAL;
    c.nmethods = 1;
    c.method[0].ordering = ordering;
    c.postorder = postorder ? 1 : 0;
    a = grid_matrix(nx, ny, &c);
    l = cholmod_analyze(a, &c);
    cholmod_factorize(a, l, &c);
  }
  ~Factored() {
    cholmod_free_factor(&l, &c);
    cholmod_free_sparse(&a, &c);
    cholmod_finish(&c);
  }
  void into(LdlSolve& s) const {
    s.assign(static_cast<std::int32_t>(l->n), static_cast<const std::int32_t*>(l->p),
             static_cast<const std::int32_t*>(l->i), static_cast<const double*>(l->x),
             static_cast<const std::int32_t*>(l->nz), static_cast<const std::int32_t*>(l->Perm));
  }
  std::vector<double> cholmod_solution(const std::vector<double>& b) {
    cholmod_dense* bd = cholmod_zeros(b.size(), 1, CHOLMOD_REAL, &c);
    std::copy(b.begin(), b.end(), static_cast<double*>(bd->x));
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, l, bd, &c);
    const auto* xx = static_cast<const double*>(x->x);
    std::vector<double> out(xx, xx + b.size());
    cholmod_free_dense(&x, &c);
    cholmod_free_dense(&bd, &c);
    return out;
  }
};

std::vector<double> random_rhs(std::size_t n) { return sph::testing::random_values(n, 5); }
using sph::testing::relative_difference;

void check_against_cholmod(int nx, int ny, int ordering, bool expect_tasks) {
  Factored f(nx, ny, true, ordering);
  ASSERT_EQ(f.c.status, CHOLMOD_OK);
  ASSERT_FALSE(f.l->is_super);
  LdlSolve s;
  f.into(s);
  if (expect_tasks) {
    EXPECT_GE(s.tasks(), 4u) << "a 2-D grid's tree splits into subtrees";
    EXPECT_LT(s.top_size(), nx * ny / 4);
  } else {
    EXPECT_EQ(s.tasks(), 0u);
  }
  const auto b = random_rhs(static_cast<std::size_t>(nx * ny));
  std::vector<double> x(b.size());
  s.solve(b, x);
  EXPECT_LT(relative_difference(x, f.cholmod_solution(b)), 1e-12);
}

TEST(LdlSolve, EqualsCholmodOnAGrid) { check_against_cholmod(120, 90, CHOLMOD_METIS, true); }
// More than 65 536 columns: the rows in 32 bits instead of 16.
TEST(LdlSolve, EqualsCholmodOnALargeGrid) { check_against_cholmod(300, 230, CHOLMOD_METIS, true); }
// A tridiagonal matrix in its natural order: the tree is a chain, solved in one serial sweep.
TEST(LdlSolve, EqualsCholmodOnAChain) { check_against_cholmod(500, 1, CHOLMOD_NATURAL, false); }
// Without the postorder the subtrees need not be contiguous: serial, still exact.
TEST(LdlSolve, EqualsCholmodWithoutPostorder) {
  Factored f(60, 60, false);
  LdlSolve s;
  f.into(s);
  const auto b = random_rhs(3600);
  std::vector<double> x(b.size());
  s.solve(b, x);
  EXPECT_LT(relative_difference(x, f.cholmod_solution(b)), 1e-12);
}

TEST(LdlSolve, BitIdenticalForOneAndTwoThreads) {
  Factored f(150, 150, true);
  LdlSolve s;
  f.into(s);
  ASSERT_GE(s.tasks(), 2u);
  const auto b = random_rhs(150 * 150);
  std::vector<double> x1(b.size()), x2(b.size());
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  s.solve(b, x1);
  omp_set_num_threads(2);
  s.solve(b, x2);
  omp_set_num_threads(saved);
  for (std::size_t i = 0; i < b.size(); ++i) ASSERT_EQ(x1[i], x2[i]) << i;
}

TEST(LdlSolve, NewValuesOfTheSamePattern) {
  Factored f(80, 70, true);
  LdlSolve s;
  f.into(s);
  // Scale the matrix by 2: the factor's D doubles, L stays; the solution halves.
  cholmod_sparse* a2 = cholmod_copy_sparse(f.a, &f.c);
  auto* ax = static_cast<double*>(a2->x);
  for (long k = 0; k < cholmod_nnz(a2, &f.c); ++k) ax[k] *= 2.0;
  cholmod_factorize(a2, f.l, &f.c);
  s.update_values(static_cast<const std::int32_t*>(f.l->p), static_cast<const double*>(f.l->x),
                  static_cast<const std::int32_t*>(f.l->nz));
  const auto b = random_rhs(80 * 70);
  std::vector<double> x(b.size());
  s.solve(b, x);
  EXPECT_LT(relative_difference(x, f.cholmod_solution(b)), 1e-12);
  cholmod_free_sparse(&a2, &f.c);
}

}  // namespace
