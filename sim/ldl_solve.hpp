// Back-substitution with a sparse L D L^T factor on both cores (the Poisson solves of the auxiliary
// mesh, eqs. 3.4 and 3.12, run one or more of these every step), from 128 x 128 unknowns on.
//
// CHOLMOD's cholmod_solve2 runs on one core, and at the production size (195 x 195 cells, 0.9 M
// factor entries, read twice per solve) it is bound by memory bandwidth, which a second core
// doubles. The factor's elimination tree says which columns are independent: the subtrees below a
// node do not touch each other's rows, only the rows of their common ancestors. With the
// postordering CHOLMOD applies (Common->postorder), every subtree is a contiguous range of
// columns. So the tree is cut into disjoint subtrees (tasks) and the ancestors they hang from
// (the top):
//   forward  L y = P b: the tasks in parallel, each adding its updates of top rows into a buffer
//            of its own; the buffers added to the top rows in task order; then the top columns;
//   diagonal y /= D;
//   backward L^T z = y: the top columns first (descending), then the tasks in parallel;
//   x = P^T z.
// The partition depends on the factor's pattern only and the buffers are added in a fixed order,
// so the result is the same bit for bit whatever the number of threads (it differs from
// cholmod_solve2's at round-off level: the additions are grouped differently).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace sph {

class LdlSolve {
 public:
  // A simplicial L D L^T factor in CHOLMOD's layout: column j's entries at p[j] .. p[j] + nz[j],
  // the first of which is the diagonal (holding D_jj; L has a unit diagonal), rows i[.] > j after
  // it in any order, values x[.]; perm[k] is the original index of the k-th pivot (P A P^T = L D
  // L^T). Copies what it needs.
  void assign(std::int32_t n, const std::int32_t* p, const std::int32_t* i, const double* x,
              const std::int32_t* nz, const std::int32_t* perm);
  // New values for the same pattern (a numeric refactorisation).
  void update_values(const std::int32_t* p, const double* x, const std::int32_t* nz);

  // x = A^{-1} b, A = P^T L D L^T P. b and x may not alias.
  void solve(std::span<const double> b, std::span<double> x);

  std::size_t tasks() const { return tasks_.size(); }
  std::int32_t top_size() const { return static_cast<std::int32_t>(top_.size()); }
  bool empty() const { return n_ == 0; }

 private:
  struct Task {
    std::int32_t first, last;  // columns first..last: one subtree, last its root
  };
  void partition(const std::vector<std::int32_t>& parent);
  // The sweeps, for the rows in 16 or 32 bits.
  template <class I>
  void solve_with(const I* row, std::span<const double> b, std::span<double> x);
  template <class I>
  void forward_task(std::size_t t, const double* b, const I* row);
  template <class I>
  void backward_task(std::size_t t, double* x, const I* row);
  template <class I>
  void backward_column(std::int32_t j, const I* row);

  std::int32_t n_ = 0;
  std::vector<std::int32_t> perm_;
  // Off-diagonal entries of column j: [start_[j], split_[j]) in rows of the same task (or, for a
  // top column, all of them), [split_[j], start_[j + 1]) in top rows. Sorted by row.
  // The rows in 16 bits (row16_) when there are at most 65 536 columns, else in row_.
  std::vector<std::int32_t> start_, split_, row_;
  std::vector<std::uint16_t> row16_;
  std::vector<double> val_, diag_;

  // Where each source entry goes in val_ (for update_values): val_[k] = x[p[col] + src_[k]].
  std::vector<std::int32_t> src_;
  std::vector<Task> tasks_;                  // largest first
  std::vector<std::int32_t> top_;            // the top columns, ascending
  std::vector<std::int32_t> top_pos_;        // row -> its index in top_ (-1 for task rows)
  std::vector<std::vector<double>> buffer_;  // per task: its updates of the top rows
  std::vector<double> y_;
};

}  // namespace sph
