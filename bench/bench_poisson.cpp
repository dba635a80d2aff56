// Poisson solvers of the auxiliary mesh (paper eqs. 3.4 and 3.12) on 2-D unit-square meshes with
// walls (the cavity), n x n cells for n = 40, 80, 100, 160, 240, 320, 480:
//   BM_BackSubstitution   one solve with the constant-coefficient factor (eq. 3.4, every step);
//   BM_SeparableSolve     the same solve by SeparablePoisson (sim/separable_poisson.hpp),
//                         range(1) 0 dense, 1 tridiagonal; BM_*3D the same on n^3 cells;
//   BM_PcgSolve with range(1) 1: the preconditioner by SeparablePoisson;
//   BM_RefactorSolve      numeric refactorisation for a new variable coefficient + one solve;
//   BM_PcgSolve           one preconditioned-CG solve (constant factor as preconditioner);
//   BM_Factorisation      the CHOLMOD variants: analyse + factor, and the back-substitution time.
// The variable coefficient varies by +-5 %, as rho^n / rho0 of eq. 3.12 does.
#include "sim/aux_mesh.hpp"
#include "sim/separable_poisson.hpp"

#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <random>
#include <vector>

namespace {

using sph::AuxMesh;
using sph::Box;
using sph::PoissonSolver;
using sph::Vec;
using Strategy = PoissonSolver<2>::VariableStrategy;
using Factorisation = PoissonSolver<2>::Factorisation;
using Ordering = PoissonSolver<2>::Ordering;
using BoxSolver = PoissonSolver<2>::BoxSolver;

AuxMesh<2> square(int n) {
  return AuxMesh<2>(Box<2>{Vec<2>::Zero(), Vec<2>::Ones()}, 1.0 / n, {false, false});
}

std::vector<double> random_field(std::size_t size, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(size);
  for (double& x : v) x = u(rng);
  return v;
}

// One solve with the CHOLMOD factor on n^D cells with walls.
template <int D>
void back_substitution(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const AuxMesh<D> mesh(sph::Box<D>{Vec<D>::Zero(), Vec<D>::Ones()}, 1.0 / n,
                        std::array<bool, D>{});
  PoissonSolver<D> solver(mesh);
  solver.set_box_solver(PoissonSolver<D>::BoxSolver::Cholmod);
  solver.set_constant_coefficient(1.0);
  const auto q = random_field(mesh.size(), -1.0, 1.0, 1);
  std::vector<double> phi(mesh.size());
  for (auto _ : state) {
    solver.solve(q, phi);
    benchmark::DoNotOptimize(phi.data());
  }
  state.counters["cells"] = static_cast<double>(mesh.size());
  state.counters["nnzL"] = solver.factor_nonzeros();
  state.counters["supernodal"] = solver.factor_is_supernodal() ? 1 : 0;
}
void BM_BackSubstitution(benchmark::State& state) { back_substitution<2>(state); }
void BM_BackSubstitution3D(benchmark::State& state) { back_substitution<3>(state); }

template <int D>
typename sph::SeparablePoisson<D>::Axes cube_axes(int n) {
  typename sph::SeparablePoisson<D>::Axes axes;
  for (auto& a : axes) a = sph::SeparableAxis{n, 1.0 / n, false, {false, false}};
  return axes;
}

template <int D>
void separable_solve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  using Method = typename sph::SeparablePoisson<D>::Method;
  sph::SeparablePoisson<D> solver(cube_axes<D>(n), static_cast<Method>(state.range(1)));
  std::size_t cells = 1;
  for (int a = 0; a < D; ++a) cells *= static_cast<std::size_t>(n);
  auto q = random_field(cells, -1.0, 1.0, 1);
  double mean = 0.0;
  for (double v : q) mean += v;
  for (double& v : q) v -= mean / static_cast<double>(cells);
  std::vector<double> phi(cells);
  for (auto _ : state) {
    solver.solve(q, phi);
    benchmark::DoNotOptimize(phi.data());
  }
  state.counters["cells"] = static_cast<double>(cells);
}
void BM_SeparableSolve(benchmark::State& state) { separable_solve<2>(state); }
void BM_SeparableSolve3D(benchmark::State& state) { separable_solve<3>(state); }

void BM_RefactorSolve(benchmark::State& state) {
  const auto mesh = square(static_cast<int>(state.range(0)));
  PoissonSolver<2> solver(mesh);
  const std::vector<std::vector<double>> betas = {random_field(mesh.size(), 0.95, 1.05, 2),
                                                  random_field(mesh.size(), 0.95, 1.05, 3)};
  const auto q = random_field(mesh.size(), -1.0, 1.0, 1);
  std::vector<double> phi(mesh.size());
  solver.set_coefficient(betas[0], Strategy::Refactor);  // the symbolic analysis, outside the loop
  std::size_t k = 0;
  for (auto _ : state) {
    solver.set_coefficient(betas[++k % 2], Strategy::Refactor);
    solver.solve(q, phi);
    benchmark::DoNotOptimize(phi.data());
  }
  state.counters["cells"] = static_cast<double>(mesh.size());
}

void BM_PcgSolve(benchmark::State& state) {
  const auto mesh = square(static_cast<int>(state.range(0)));
  PoissonSolver<2> solver(mesh);
  solver.set_box_solver(state.range(1) ? BoxSolver::Separable : BoxSolver::Cholmod);
  solver.set_constant_coefficient(1.0);  // the constant factor, outside the loop
  const std::vector<std::vector<double>> betas = {random_field(mesh.size(), 0.95, 1.05, 2),
                                                  random_field(mesh.size(), 0.95, 1.05, 3)};
  const auto q = random_field(mesh.size(), -1.0, 1.0, 1);
  std::vector<double> phi(mesh.size());
  std::size_t k = 0;
  double iterations = 0;
  for (auto _ : state) {
    solver.set_coefficient(betas[++k % 2], Strategy::PreconditionedCG);
    solver.solve(q, phi);
    benchmark::DoNotOptimize(phi.data());
    iterations += solver.last_iterations();
  }
  state.counters["cells"] = static_cast<double>(mesh.size());
  state.counters["cg_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["residual"] = solver.last_residual();
}

// range(1): 0 auto, 1 simplicial, 2 supernodal; range(2): 0 auto, 1 AMD, 2 METIS, 3 NESDIS.
// Times analyse + factor; reports the back-substitution time of that factor as a counter.
void BM_Factorisation(benchmark::State& state) {
  const auto mesh = square(static_cast<int>(state.range(0)));
  const auto fact = static_cast<Factorisation>(state.range(1));
  const auto ord = static_cast<Ordering>(state.range(2));
  const auto q = random_field(mesh.size(), -1.0, 1.0, 1);
  std::vector<double> phi(mesh.size());
  double nnz = 0.0, super = 0.0;
  for (auto _ : state) {
    PoissonSolver<2> solver(mesh, fact, ord);
    solver.set_box_solver(BoxSolver::Cholmod);
    solver.set_constant_coefficient(1.0);
    benchmark::DoNotOptimize(solver.numeric_factorisations());
    state.PauseTiming();
    nnz = solver.factor_nonzeros();
    super = solver.factor_is_supernodal() ? 1 : 0;
    state.ResumeTiming();
  }
  PoissonSolver<2> solver(mesh, fact, ord);
  solver.set_box_solver(BoxSolver::Cholmod);
  solver.set_constant_coefficient(1.0);
  solver.solve(q, phi);
  constexpr int kReps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < kReps; ++r) solver.solve(q, phi);
  const auto t1 = std::chrono::steady_clock::now();
  state.counters["solve_ms"] = std::chrono::duration<double, std::milli>(t1 - t0).count() / kReps;
  state.counters["nnzL"] = nnz;
  state.counters["supernodal"] = super;
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int n : {40, 80, 100, 160, 240, 320, 480}) b->Arg(n);
  b->Unit(benchmark::kMillisecond);
}

// range(1): the method (SeparableSolve) or the preconditioner (PcgSolve), 0 and 1.
void SizesAndVariant(benchmark::internal::Benchmark* b) {
  for (int n : {40, 80, 100, 160, 240, 320, 480})
    for (int v : {0, 1}) b->Args({n, v});
  b->Unit(benchmark::kMillisecond);
}

void Sizes3D(benchmark::internal::Benchmark* b) {
  for (int n : {12, 16, 24, 32, 40}) b->Arg(n);
  b->Unit(benchmark::kMillisecond);
}

void SizesAndMethod3D(benchmark::internal::Benchmark* b) {
  for (int n : {12, 16, 24, 32, 40})
    for (int v : {0, 1}) b->Args({n, v});
  b->Unit(benchmark::kMillisecond);
}

void Variants(benchmark::internal::Benchmark* b) {
  for (int n : {80, 240}) {
    for (int f : {0, 1, 2}) {
      for (int o : {0, 1, 2, 3}) b->Args({n, f, o});
    }
  }
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_BackSubstitution)->Apply(Sizes);
BENCHMARK(BM_SeparableSolve)->Apply(SizesAndVariant);
BENCHMARK(BM_BackSubstitution3D)->Apply(Sizes3D);
BENCHMARK(BM_SeparableSolve3D)->Apply(SizesAndMethod3D);
BENCHMARK(BM_RefactorSolve)->Apply(Sizes);
BENCHMARK(BM_PcgSolve)->Apply(SizesAndVariant);
BENCHMARK(BM_Factorisation)->Apply(Variants);

}  // namespace

BENCHMARK_MAIN();
