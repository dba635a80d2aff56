// The domain's sides acting on the particles after a move: periodic wrap-around and the
// reflection of particles that grazed a wall.
#pragma once

#include "mirror_particles.hpp"
#include "params.hpp"
#include "particles.hpp"

#include <vector>

namespace sph {

// Positions that left a periodic axis re-enter at the opposite side.
template <int D>
void wrap_periodic(std::vector<Vec<D>>& r, const SolverParams<D>& params) {
  for (int k = 0; k < D; ++k) {
    if (params.sides[k][0].kind != SideKind::Periodic) continue;
    const double lo = params.domain.lo[k], hi = params.domain.hi[k], len = hi - lo;
    for (auto& x : r) {
      if (x[k] < lo)
        x[k] += len;
      else if (x[k] >= hi)
        x[k] -= len;
    }
  }
}

// A particle that ended a step slightly behind a wall (less than h, a first-order step grazing
// the wall; the corrections' zero normal gradient does not push the first row off it) is
// reflected back with its normal velocity reversed about the wall's. A particle further behind
// is left there for the blow-up check. Returns the number of reflections.
template <int D>
long reflect_at_walls(Particles<D>& ps, const SolverParams<D>& params) {
  const double reach = params.h;
  long reflections = 0;
  for (std::size_t a = 0; a < ps.size(); ++a)
    for (int k = 0; k < D; ++k)
      for (int s = 0; s < 2; ++s) {
        const auto& side = params.sides[k][s];
        if (!is_wall(side.kind)) continue;
        const double w = s ? params.domain.hi[k] : params.domain.lo[k];
        const double behind = s ? ps.r[a][k] - w : w - ps.r[a][k];
        if (behind > 0 && behind < reach) {
          ps.r[a][k] = 2.0 * w - ps.r[a][k];
          ps.u[a][k] = 2.0 * side.velocity[k] - ps.u[a][k];
          ++reflections;
        }
      }
  return reflections;
}

}  // namespace sph
