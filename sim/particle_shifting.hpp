// Particle shifting: a particle-scale regulariser that moves each particle a little down the
// gradient of the particle concentration, so that the particles stay evenly spread where the flow
// would pile them up (stagnation points) or open holes. The density correction (3.12) acts at the
// scale of the auxiliary mesh only.
//
// Fickian shifting (Lind et al. 2012, J. Comput. Phys. 231), with the diffusion
// coefficient of Skillen et al. (2013), A h |U| dt, taken with the largest particle speed:
//   delta r_a = -D grad C_a,
//   grad C_a = sum_b (m_b / rho_b) grad_a W_ab (1 + R (W_ab / W(dx))^n),
//   D = A h |U|max dt  (capped at h^2 / 2, and |delta r_a| at 0.2 h),
// with R = 0.2, n = 4 (the tensile-instability term that keeps pairs apart). The sums include the
// ghosts (mirrors at walls, periodic copies), so a particle next to a wall has full support.
// The boundaries: at a wall the shift keeps its wall-normal component (the mirrors give full
// support, so it is what holds the first row at half a spacing from the wall), shortened so that
// no particle crosses the wall or comes nearer to it than half a spacing (one already nearer does
// not come nearer); a particle with a neighbour of another fluid shifts only along
// the interface (the component along the normal of the colour function's gradient is removed);
// the particles of the inlet and outlet zones do not shift. Periodic sides wrap the shifted
// positions.
//
// Delta-plus shifting (Sun et al. 2017, CMAME 315, the shift of delta-plus-SPH): the same
// delta r_a = -D grad C_a with D = A h U_ref dt, U_ref the scene's velocity scale instead of the
// flow's largest speed (Sun et al.'s CFL Ma (2h)^2 is A = 4 with U_ref = U_max, dt = CFL h / c),
// so that it keeps the particles evenly spread at rest too. At a free surface (Lind et al. 2012,
// Khayyer et al. 2017) the surface layer shifts along the surface only, (I - n n) delta r_a, with
// the outward normal n from the kernel-averaged concentration gradient; spray (kernel sum of
// volumes below 0.4) does not shift.
//
// The velocity is corrected to the new position to first order, U_a += (delta r_a . grad) U_a
// with the SPH gradient grad U_a = sum_b (m_b / rho_b) (U_b - U_a) (x) grad_a W_ab (mirror
// velocities at walls). Masses and phases are untouched, so mass and each fluid's mass are
// conserved exactly; the momentum sum_a m_a U_a changes by sum_a m_a (delta r_a . grad) U_a only,
// a first-order term. A summed density is recomputed at the new positions by the step; a
// continuity density is corrected like the velocity, rho_a += (delta r_a . grad) rho_a (the
// hydrostatic density of a shifted particle follows its depth); pressures are not moved.
#pragma once

#include "kernel.hpp"
#include "neighbourhood.hpp"
#include "params.hpp"
#include "particles.hpp"

#include <vector>

namespace sph {

template <int D>
struct ShiftingResult {
  std::vector<Vec<D>> shift;     // delta r_a per real particle
  std::vector<Vec<D>> velocity;  // the first-order velocity correction per real particle
  std::vector<double> density;   // ... of the density (continuity density only, else empty)
};

// The shifts and velocity corrections of the particles (not applied), from the neighbourhood `nb`
// built at the particles' current positions. `frozen[a]` != 0: particle a does not shift (zone
// particles); empty: none frozen.
template <int D>
ShiftingResult<D> particle_shifts(const Particles<D>& ps, const Neighbourhood<D>& nb,
                                  const CubicSpline<D>& kernel, const SolverParams<D>& params,
                                  double dt, const std::vector<char>& frozen);

// Builds the neighbourhood at the particles' positions, computes the shifts and applies them:
// positions shifted (and wrapped at periodic sides), velocities corrected. Does nothing for
// Shifting::None. The neighbourhood no longer describes the particles afterwards.
template <int D>
void shift_particles(Particles<D>& ps, Neighbourhood<D>& nb, const CubicSpline<D>& kernel,
                     const SolverParams<D>& params, double dt, const std::vector<char>& frozen);

}  // namespace sph
