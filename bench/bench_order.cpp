// Whole projection-density steps of the cavity (Re = 100, h = 1.6 dx) with the particles' memory
// order scrambled first, as a long run leaves them: what renumbering by cell (reorder_every) and
// the branch-free kernel win over the lattice-ordered start. Prints wall and CPU seconds.
//   build/bench/bench/sph_bench_order [N=160] [steps=40] [reorder_every=20] [scramble=1]
// Run it with OMP_NUM_THREADS=1 on a loaded machine (CPU time is then the robust figure).
#include "sim/solver.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numeric>
#include <random>

int main(int argc, char** argv) {
  using namespace sph;
  const int n = argc > 1 ? std::atoi(argv[1]) : 160;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 40;
  const int reorder = argc > 3 ? std::atoi(argv[3]) : 20;
  const bool scramble = argc > 4 ? std::atoi(argv[4]) != 0 : true;
  const double dx = 1.0 / n;
  SolverParams<2> p;
  p.sides[1][1].velocity = Vec<2>(1, 0);
  p.h = 1.6 * dx;
  p.spacing = dx;
  p.nu = 0.01;
  p.scheme = Scheme::ProjectionDensity;
  p.velocity_scale = 1;
  p.reorder_every = reorder;
  std::vector<std::size_t> perm(static_cast<std::size_t>(n) * n);
  std::iota(perm.begin(), perm.end(), 0);
  if (scramble) std::shuffle(perm.begin(), perm.end(), std::mt19937_64(3));
  Particles<2> ps;
  for (std::size_t k : perm) {
    const double x = (static_cast<double>(k % n) + 0.5) * dx;
    const double y = (static_cast<double>(k / n) + 0.5) * dx;
    ps.push_back(Vec<2>(x, y), Vec<2>::Zero(), dx * dx, 1.0, 0, static_cast<std::int64_t>(k));
  }
  Solver<2> s(p, ps);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  for (int k = 0; k < steps; ++k) s.step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf(
      "N=%d steps=%d reorder_every=%d scrambled=%d wall %.3f s cpu %.3f s (%.3f us per "
      "particle-step CPU) KE %.9g\n",
      n, steps, reorder, scramble ? 1 : 0, wall, cpu, 1e6 * cpu / (double(n) * n * steps),
      s.diagnostics().kinetic_energy);
}
