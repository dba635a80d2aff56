#include "particle_shifting.hpp"

#include "mirror_particles.hpp"
#include "walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace sph {

namespace {

// Lind et al. (2012)'s tensile-instability term: R and n of (1 + R (W_ab / W(dx))^n).
constexpr double kTensileR = 0.2;
constexpr int kTensileN = 4;
// Bounds of the diffusion coefficient (h^2 / 2, the explicit diffusion's stability bound) and of
// one shift (a fifth of h), so that no step moves a particle by more than a fraction of its
// spacing.
constexpr double kMaxDiffusion = 0.5;
constexpr double kMaxShift = 0.2;

// Lind et al. (2012)'s 1 + R (W_ab / W(dx))^n at q = W_ab / W(dx).
inline double tensile_factor(double q) {
  static_assert(kTensileN == 4);
  const double q2 = q * q;
  return 1.0 + kTensileR * (q2 * q2);
}

// The volumes m_b / rho_b of the extended particles, divided once per particle rather than once
// per pair.
template <int D>
std::vector<double> volumes(const Neighbourhood<D>& nb) {
  const auto& m = nb.m();
  const auto& rho = nb.rho();
  std::vector<double> vol(nb.size());
  for (std::size_t i = 0; i < vol.size(); ++i) vol[i] = m[i] / rho[i];
  return vol;
}

// The phase of every extended particle (a ghost's is its source's), -1 for a boundary particle
// (never of "another fluid"), looked up once per particle rather than once per pair.
template <int D>
std::vector<std::int32_t> extended_phases(const Particles<D>& ps, const Neighbourhood<D>& nb) {
  std::vector<std::int32_t> phase(nb.size(), -1);
  for (std::size_t i = 0; i < nb.boundary_begin(); ++i) phase[i] = ps.phase[nb.source(i)];
  return phase;
}

// The concentration gradient (with the tensile term) and, with several fluids, the gradient of the
// colour function "another fluid than a's" at every real particle.
template <int D>
void concentration_gradients(const Particles<D>& ps, const Neighbourhood<D>& nb,
                             const CubicSpline<D>& kernel, double w_dx,
                             const std::vector<double>& vol, std::vector<Vec<D>>& grad_c,
                             std::vector<Vec<D>>& grad_colour) {
  const std::size_t n = ps.size();
  if (grad_colour.empty()) {
    nb.for_each_pair([&](int a, int b, const Vec<D>& rab, double r) {
      const Vec<D> gt = tensile_factor(kernel.value(r) / w_dx) * kernel.gradient(rab, r);
      grad_c[a] += vol[b] * gt;
      if (static_cast<std::size_t>(b) < n) grad_c[b] -= vol[a] * gt;
    });
    return;
  }
  const std::vector<std::int32_t> phase = extended_phases(ps, nb);
  nb.for_each_pair([&](int a, int b, const Vec<D>& rab, double r) {
    const Vec<D> g = kernel.gradient(rab, r);
    const Vec<D> gt = tensile_factor(kernel.value(r) / w_dx) * g;
    const bool b_real = static_cast<std::size_t>(b) < n;
    grad_c[a] += vol[b] * gt;
    if (b_real) grad_c[b] -= vol[a] * gt;
    if (phase[b] >= 0 && phase[a] != phase[b]) {
      grad_colour[a] += vol[b] * g;
      if (b_real) grad_colour[b] -= vol[a] * g;
    }
  });
}

// The shift projected onto the intersection of the planes normal to `normals` (made orthonormal
// first: removing one component after the other would bring back part of the first, e.g. an
// interface normal inclined to a wall would carry a particle on the wall through it).
template <int D>
Vec<D> project_out(Vec<D> dr, const std::array<Vec<D>, D + 1>& normals, int count) {
  std::array<Vec<D>, D + 1> basis;
  int n = 0;
  for (int i = 0; i < count; ++i) {
    Vec<D> nrm = normals[i];
    for (int j = 0; j < n; ++j) nrm -= nrm.dot(basis[j]) * basis[j];
    const double len = nrm.norm();
    if (len > 1e-12 && n < D) basis[n++] = nrm / len;
  }
  for (int i = 0; i < n; ++i) dr -= dr.dot(basis[i]) * basis[i];
  return dr;
}

// Removes what the boundaries forbid from a shift: the component across the interface of two
// fluids, and at a wall the approach that would bring the particle through it or nearer to it
// than half a spacing (`min_gap`; a particle already nearer may not come nearer still). The
// wall-normal part itself stays: the mirrors give a particle next to a wall full support, so it is
// what keeps the first row at its lattice distance from the wall (removed within the support, it
// let the first row at a no-slip floor settle onto the wall with a gap above it).
// The shift is dr_w + t (dr_f - dr_w): dr_f crosses only no interface, dr_w also has no component
// along the normals of the walls within the support, and t in [0, 1] is the largest for which
// every wall's approach, linear in t, stays within its bound.
template <int D>
void constrain_shift(const Vec<D>& x, const Vec<D>& grad_colour, const SolverParams<D>& params,
                     double support, double min_gap, Vec<D>& dr) {
  std::array<Vec<D>, D + 1> normals;  // the walls' first, so that dr_w has none of theirs exactly
  std::array<Vec<D>, D> towards;      // unit vectors towards the walls within the support
  std::array<double, D> allowed;      // the approach each of them allows
  int walls = 0;
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      if (!is_wall(params.sides[k][s].kind)) continue;
      const double dist = s ? params.domain.hi[k] - x[k] : x[k] - params.domain.lo[k];
      if (dist >= support || walls == D) continue;
      normals[walls] = Vec<D>::Unit(k);
      towards[walls] = (s ? 1.0 : -1.0) * Vec<D>::Unit(k);
      allowed[walls++] = std::max(0.0, dist - min_gap);
    }
  const double gn = grad_colour.norm();
  const std::array<Vec<D>, D + 1> across{gn > 0 ? Vec<D>(grad_colour / gn) : Vec<D>::Zero()};
  const Vec<D> dr_free = project_out<D>(dr, across, gn > 0 ? 1 : 0);
  if (gn > 0) normals[walls] = across[0];
  const Vec<D> dr_wall = project_out<D>(dr, normals, walls + (gn > 0 ? 1 : 0));
  double t = 1.0;
  for (int i = 0; i < walls; ++i) {
    const double free = dr_free.dot(towards[i]), fixed = dr_wall.dot(towards[i]);
    if (free > allowed[i]) t = std::min(t, std::max(0.0, (allowed[i] - fixed) / (free - fixed)));
  }
  dr = dr_wall + t * (dr_free - dr_wall);
}

// With a free surface, the surface layer: the free-surface particles and those with one within the
// kernel support. Their truncated concentration would push them out of the fluid (the jittered
// tank blows up at t = 2). Lind et al. (2012) keep only the shift along the surface; with the
// normal from the concentration gradient itself that part is zero, so they are not shifted.
template <int D>
std::vector<char> surface_layer(const Particles<D>& ps, const Neighbourhood<D>& nb) {
  const std::size_t n = ps.size();
  std::vector<char> layer(n, 0);
  if (ps.free_surface.size() != n) return layer;
  for (std::size_t a = 0; a < n; ++a) layer[a] = ps.free_surface[a] ? 1 : 0;
  nb.for_each_pair([&](int a, int b, double) {
    if (nb.is_boundary(static_cast<std::size_t>(b))) return;
    if (ps.free_surface[nb.source(static_cast<std::size_t>(b))]) layer[a] = 1;
    if (static_cast<std::size_t>(b) < n && ps.free_surface[a]) layer[b] = 1;
  });
  return layer;
}

// Delta-plus's surface treatment (Sun et al. 2017, after Lind et al. 2012 and Khayyer et al. 2017):
// the unit outward normal of the surface at every particle of the layer, and the spray. The normal
// is the kernel average over the neighbours of the raw concentration gradient
// g_a = sum_b V_b grad_a W_ab (no tensile term): averaged, the particle-scale disorder cancels and
// the surface's truncation stays, so the tangential part of a shift is not zero. Spray: a particle
// whose kernel sum of volumes C_a = sum_b V_b W_ab + V_a W(0) is below kSprayFraction.
constexpr double kSprayFraction = 0.4;

template <int D>
void surface_normals(const Particles<D>& ps, const Neighbourhood<D>& nb,
                     const CubicSpline<D>& kernel, const std::vector<double>& vol,
                     std::vector<Vec<D>>& normal, std::vector<char>& spray) {
  const std::size_t n = ps.size();
  std::vector<Vec<D>> g(n, Vec<D>::Zero());
  std::vector<double> c(n, 0.0);
  const double w0 = kernel.value(0.0);
  for (std::size_t a = 0; a < n; ++a) c[a] = vol[a] * w0;
  nb.for_each_pair([&](int a, int b, const Vec<D>& rab, double r) {
    const Vec<D> gw = kernel.gradient(rab, r);
    const double w = kernel.value(r);
    const bool b_real = static_cast<std::size_t>(b) < n;
    g[a] += vol[b] * gw;
    c[a] += vol[b] * w;
    if (b_real) {
      g[b] -= vol[a] * gw;
      c[b] += vol[a] * w;
    }
  });
  std::vector<Vec<D>> avg(n, Vec<D>::Zero());
  for (std::size_t a = 0; a < n; ++a) avg[a] = (vol[a] * w0) * g[a];
  nb.for_each_pair([&](int a, int b, double r) {
    if (static_cast<std::size_t>(b) >= n) return;  // ghosts: their g is not computed
    const double w = kernel.value(r);
    avg[a] += (vol[b] * w) * g[b];
    avg[b] += (vol[a] * w) * g[a];
  });
  normal.assign(n, Vec<D>::Zero());
  spray.assign(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    const double len = avg[a].norm();
    if (len > 0) normal[a] = -avg[a] / len;  // C falls outwards
    spray[a] = c[a] < kSprayFraction ? 1 : 0;
  }
}

// The diffusion coefficient D of one step: Fickian A h |U|max dt with the largest particle speed
// (at a stagnation point, where the flow piles the particles up, the particle's own speed is
// zero); delta-plus A h U_ref dt with the scene's velocity scale, so that it acts at rest too.
template <int D>
double diffusion_coefficient(const Particles<D>& ps, const SolverParams<D>& params, double dt) {
  double u = params.velocity_scale;
  if (params.shifting == Shifting::Fickian) {
    u = 0.0;
    for (const auto& v : ps.u) u = std::max(u, v.norm());
  }
  const double h = params.h;
  return std::min(params.shifting_coefficient * h * u * dt, kMaxDiffusion * h * h);
}

// The first-order corrections of the fields carried by a shifted particle: the velocity,
// (delta r_a . grad) U_a, and with the continuity density the density, (delta r_a . grad) rho_a
// (a summed density is recomputed at the new position by the step), with the SPH gradients
// sum_b V_b (f_b - f_a) grad_a W_ab.
template <int D>
void carried_field_corrections(const Particles<D>& ps, const Neighbourhood<D>& nb,
                               const CubicSpline<D>& kernel, const std::vector<double>& vol,
                               bool density, ShiftingResult<D>& res) {
  const std::size_t n = ps.size();
  const auto& rho = nb.rho();
  const auto& u = nb.u();
  if (density) res.density.assign(n, 0.0);
  nb.for_each_pair([&](int a, int b, const Vec<D>& rab, double r) {
    const Vec<D> g = kernel.gradient(rab, r);
    const Vec<D> uba = u[b] - u[a];
    const bool b_real = static_cast<std::size_t>(b) < n;
    res.velocity[a] += vol[b] * g.dot(res.shift[a]) * uba;
    if (b_real) res.velocity[b] += vol[a] * g.dot(res.shift[b]) * uba;  // grad_b W
    if (!density) return;
    const double dba = rho[b] - rho[a];
    res.density[a] += vol[b] * g.dot(res.shift[a]) * dba;
    if (b_real) res.density[b] += vol[a] * g.dot(res.shift[b]) * dba;
  });
}

}  // namespace

template <int D>
ShiftingResult<D> particle_shifts(const Particles<D>& ps, const Neighbourhood<D>& nb,
                                  const CubicSpline<D>& kernel, const SolverParams<D>& params,
                                  double dt, const std::vector<char>& frozen) {
  const std::size_t n = ps.size();
  ShiftingResult<D> res;
  res.shift.assign(n, Vec<D>::Zero());
  res.velocity.assign(n, Vec<D>::Zero());
  if (params.shifting == Shifting::None || n == 0) return res;
  const double h = params.h;
  const double dx = params.spacing > 0 ? params.spacing : h / 1.3;
  std::vector<Vec<D>> grad_c(n, Vec<D>::Zero());
  std::vector<Vec<D>> grad_colour(params.phases.size() > 1 ? n : 0, Vec<D>::Zero());
  const std::vector<double> vol = volumes(nb);
  concentration_gradients(ps, nb, kernel, kernel.value(dx), vol, grad_c, grad_colour);
  const double diff = diffusion_coefficient(ps, params, dt);
  const std::vector<char> layer =
      params.free_surface ? surface_layer(ps, nb) : std::vector<char>(n, 0);
  const bool along_surface = params.free_surface && params.shifting == Shifting::DeltaPlus;
  std::vector<Vec<D>> normal;
  std::vector<char> spray;
  if (along_surface) surface_normals(ps, nb, kernel, vol, normal, spray);
  for (std::size_t a = 0; a < n; ++a) {
    if (!frozen.empty() && frozen[a]) continue;
    if (!params.domain.contains(ps.r[a])) continue;
    // Fickian: the surface layer is not shifted; delta-plus: only along the surface, spray not.
    if (layer[a] && (!along_surface || spray[a])) continue;
    Vec<D> dr = -diff * grad_c[a];
    if (layer[a]) dr -= dr.dot(normal[a]) * normal[a];
    const double len = dr.norm();
    if (len > kMaxShift * h) dr *= kMaxShift * h / len;
    constrain_shift<D>(ps.r[a], grad_colour.empty() ? Vec<D>::Zero() : grad_colour[a], params,
                       kernel.support(), 0.5 * dx, dr);
    res.shift[a] = dr;
  }
  carried_field_corrections(ps, nb, kernel, vol, params.continuity_density, res);
  return res;
}

template <int D>
void shift_particles(Particles<D>& ps, Neighbourhood<D>& nb, const CubicSpline<D>& kernel,
                     const SolverParams<D>& params, double dt, const std::vector<char>& frozen) {
  if (params.shifting == Shifting::None) return;
  nb.build(ps);
  const ShiftingResult<D> res = particle_shifts(ps, nb, kernel, params, dt, frozen);
  for (std::size_t a = 0; a < ps.size(); ++a) {
    ps.r[a] += res.shift[a];
    ps.u[a] += res.velocity[a];
    if (!res.density.empty()) ps.rho[a] += res.density[a];
  }
  wrap_periodic(ps.r, params);
  nb.invalidate();
}

#define SPH_SHIFTING_INSTANTIATE(D)                                                            \
  template ShiftingResult<D> particle_shifts<D>(const Particles<D>&, const Neighbourhood<D>&,  \
                                                const CubicSpline<D>&, const SolverParams<D>&, \
                                                double, const std::vector<char>&);             \
  template void shift_particles<D>(Particles<D>&, Neighbourhood<D>&, const CubicSpline<D>&,    \
                                   const SolverParams<D>&, double, const std::vector<char>&);
SPH_SHIFTING_INSTANTIATE(1)
SPH_SHIFTING_INSTANTIATE(2)
SPH_SHIFTING_INSTANTIATE(3)
#undef SPH_SHIFTING_INSTANTIATE

}  // namespace sph
