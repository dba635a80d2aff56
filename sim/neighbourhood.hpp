// The neighbourhood of the particles for the SPH sums (paper sections 4.2 and 4.4): the ghost
// particles (mirrors at walls, periodic copies), the extended arrays (real particles followed by
// their ghosts), the cell list over them, the list of interacting pairs and the point queries.
//
// It is a cache of the particle state: build() takes the positions (and the last densities,
// pressures and velocities) from the particles; the cell list and the pair list are made on first
// use. version() counts the builds, so that the users of derived data (the auxiliary mesh's bins,
// rho^n) know when to redo it.
#pragma once

#include "boundary_particles.hpp"
#include "cell_list.hpp"
#include "kernel.hpp"
#include "mirror_particles.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "step_timings.hpp"

#include <cstdint>
#include <vector>

namespace sph {

template <int D>
class Neighbourhood {
 public:
  Neighbourhood(const SolverParams<D>& params, const CubicSpline<D>& kernel, StepTimings& timings)
      : params_(params), kernel_(kernel), timings_(timings) {}

  // The box the cell mesh covers: the domain, the ghost layer and the open boundaries' zones.
  void set_cell_bounds(const Box<D>& bounds) { cell_bounds_ = bounds; }
  const Box<D>& cell_bounds() const { return cell_bounds_; }

  // Ghosts and extended arrays at the particles' positions. With `positions_only`, only positions,
  // masses and reference volumes: enough for the mesh sums.
  void build(const Particles<D>& ps, bool positions_only = false);
  // The particles have moved: the neighbourhood no longer describes them.
  void invalidate() { current_ = false; }
  bool current() const { return current_; }
  std::uint64_t version() const { return version_; }

  std::size_t real_count() const { return n_real_; }
  std::size_t size() const { return r_.size(); }
  const GhostSet<D>& ghosts() const { return ghosts_; }
  // The solid bodies' boundary particles, appended after the ghosts at every build (none when
  // not set). The pointer must outlive the neighbourhood's builds.
  void set_boundary(const BoundaryParticles<D>* boundary) { boundary_ = boundary; }
  // The first extended index of a boundary particle (after the reals and the ghosts), and whether
  // an extended index is one.
  std::size_t boundary_begin() const { return n_real_ + ghosts_.size(); }
  bool is_boundary(std::size_t i) const { return i >= boundary_begin(); }
  // Sets the fields of boundary particle j (extended index boundary_begin() + j): the values the
  // bodies extrapolate from the fluid (Adami et al. 2012), mu = rho nu of [fluid].
  void set_boundary_values(std::size_t j, const Vec<D>& u, double rho, double p);
  // The real particle an extended index stands for (itself, or a ghost's source; not for a
  // boundary particle).
  std::size_t source(std::size_t i) const {
    return i < n_real_ ? i : static_cast<std::size_t>(ghosts_.source[i - n_real_]);
  }

  // The extended arrays: positions, velocities, masses, densities, pressures, dynamic viscosities
  // and (several fluids) reference volumes m_b / rho0_phase(b).
  const std::vector<Vec<D>>& r() const { return r_; }
  const std::vector<Vec<D>>& u() const { return u_; }
  const std::vector<double>& m() const { return m_; }
  const std::vector<double>& rho() const { return rho_; }
  const std::vector<double>& p() const { return p_; }
  const std::vector<double>& mu() const { return mu_; }
  const std::vector<double>& v0() const { return v0_; }

  void refresh_velocities(const Particles<D>& ps);  // ghost u from the real u
  void take_densities(const Particles<D>& ps);      // rho and mu from the particles' rho
  void take_pressures(const Particles<D>& ps);      // p from the particles' p
  // ... and a wall's mirror carries its source's p plus the hydrostatic rho g.(x_mirror - x_source)
  // of the constant g (Adami et al. 2012's wall pressure), at least 0 with `clip`.
  void take_pressures(const Particles<D>& ps, const Vec<D>& g, bool clip);
  // Reals' velocities followed by the ghosts' impermeable-wall velocities (for divergences).
  void impermeable_velocities(const Particles<D>& ps, std::vector<Vec<D>>& out) const;

  // The cell list, sorted on first use: the neighbourhood at the intermediate positions r~ of a
  // step serves only the mesh sums, which bin the points themselves.
  const CellList<D>& cell_list() const;
  // The pair list, made on the first call per build.
  void list_pairs() const;
  // Runs f over the pairs (CellList::for_each_pair's contract), from the pair list.
  template <class F>
  void for_each_pair(F&& f) const {
    list_pairs();
    cells_.for_each_listed_pair(r_, std::forward<F>(f));
  }
  // The Shepard interpolant of the velocity at `points`, ghosts included; NaN where no particle is
  // within the support.
  std::vector<Vec<D>> interpolate_velocity(const std::vector<Vec<D>>& points) const;

 private:
  const SolverParams<D>& params_;
  const CubicSpline<D>& kernel_;
  const BoundaryParticles<D>* boundary_ = nullptr;
  StepTimings& timings_;
  Box<D> cell_bounds_;
  GhostSet<D> ghosts_;
  std::size_t n_real_ = 0;
  std::vector<Vec<D>> r_, u_;
  std::vector<double> m_, rho_, p_, mu_, v0_;
  bool current_ = false;
  std::uint64_t version_ = 0;  // counts build() calls
  // Made on first use per build (see cell_list, list_pairs): caches of const queries.
  mutable CellList<D> cells_;
  mutable std::uint64_t cells_version_ = 0;  // the version cells_ was sorted at
  mutable std::uint64_t pairs_version_ = 0;  // ... and its pair list made at
};

}  // namespace sph
