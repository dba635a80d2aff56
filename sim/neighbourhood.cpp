#include "neighbourhood.hpp"

#include "shepard.hpp"

#include <algorithm>
#include <limits>

namespace sph {

template <int D>
void Neighbourhood<D>::build(const Particles<D>& ps, bool positions_only) {
  PartTimer timer(timings_, StepPart::Neighbourhood);
  build_ghosts<D>(ps.r, params_.domain, params_.sides, kernel_.support(), ghosts_);
  const std::size_t nbnd = boundary_ ? boundary_->size() : 0;
  const std::size_t n = ps.size(), ng = ghosts_.size(), nt = n + ng + nbnd;
  const bool multiphase = !params_.phases.empty();
  n_real_ = n;
  r_.resize(nt);
  u_.resize(nt);
  m_.resize(nt);
  rho_.resize(nt);
  p_.resize(nt);
  mu_.resize(nt);
  std::copy(ps.r.begin(), ps.r.end(), r_.begin());
  std::copy(ghosts_.r.begin(), ghosts_.r.end(), r_.begin() + static_cast<std::ptrdiff_t>(n));
  std::copy(ps.m.begin(), ps.m.end(), m_.begin());
  for (std::size_t g = 0; g < ng; ++g) m_[n + g] = ps.m[ghosts_.source[g]];
  for (std::size_t j = 0; j < nbnd; ++j) {
    // The bodies' particles, at rest density until the bodies extrapolate their fields.
    r_[n + ng + j] = boundary_->r[j];
    m_[n + ng + j] = boundary_->m[j];
    set_boundary_values(j, boundary_->u_rigid[j], params_.rho0, 0.0);
  }
  // Scalars carried over from the last density / pressure evaluation until they are recomputed.
  for (std::size_t i = 0; i < n + ng && !positions_only; ++i) {
    const std::size_t src = source(i);
    rho_[i] = ps.rho[src];
    p_[i] = ps.p[src];
    mu_[i] = ps.rho[src] * (multiphase ? phase_nu(params_, ps.phase[src]) : params_.nu);
  }
  if (multiphase) {
    v0_.resize(nt);
    for (std::size_t i = 0; i < n + ng; ++i) {
      const std::size_t src = source(i);
      v0_[i] = ps.m[src] / phase_rho0(params_, ps.phase[src]);
    }
    for (std::size_t i = n + ng; i < nt; ++i) v0_[i] = m_[i] / params_.rho0;
  }
  if (!positions_only) refresh_velocities(ps);
  current_ = true;
  ++version_;
}

template <int D>
const CellList<D>& Neighbourhood<D>::cell_list() const {
  if (cells_version_ != version_) {
    PartTimer timer(timings_, StepPart::Neighbourhood);
    cells_.build(r_, cell_bounds_, kernel_.support());
    cells_version_ = version_;
  }
  return cells_;
}

template <int D>
void Neighbourhood<D>::list_pairs() const {
  if (pairs_version_ == version_) return;
  cell_list();
  PartTimer timer(timings_, StepPart::Neighbourhood);
  cells_.list_pairs(r_, n_real_, kernel_.support());
  pairs_version_ = version_;
}

template <int D>
void Neighbourhood<D>::refresh_velocities(const Particles<D>& ps) {
  const std::size_t n = ps.size();
  std::copy(ps.u.begin(), ps.u.end(), u_.begin());
  for (std::size_t g = 0; g < ghosts_.size(); ++g)
    u_[n + g] = ghosts_.velocity(g, ps.u[ghosts_.source[g]]);
}

template <int D>
void Neighbourhood<D>::set_boundary_values(std::size_t j, const Vec<D>& u, double rho, double p) {
  const std::size_t i = boundary_begin() + j;
  u_[i] = u;
  rho_[i] = rho;
  p_[i] = p;
  mu_[i] = rho * params_.nu;
}

template <int D>
void Neighbourhood<D>::take_densities(const Particles<D>& ps) {
  const std::size_t n = ps.size();
  for (std::size_t a = 0; a < n; ++a) rho_[a] = ps.rho[a];
  for (std::size_t g = 0; g < ghosts_.size(); ++g) rho_[n + g] = ps.rho[ghosts_.source[g]];
  if (!params_.phases.empty()) {
    for (std::size_t i = 0; i < n + ghosts_.size(); ++i)
      mu_[i] = rho_[i] * phase_nu(params_, ps.phase[source(i)]);
  } else {
    for (std::size_t i = 0; i < n + ghosts_.size(); ++i) mu_[i] = rho_[i] * params_.nu;
  }
}

template <int D>
void Neighbourhood<D>::take_pressures(const Particles<D>& ps) {
  const std::size_t n = ps.size();
  for (std::size_t a = 0; a < n; ++a) p_[a] = ps.p[a];
  for (std::size_t g = 0; g < ghosts_.size(); ++g) p_[n + g] = ps.p[ghosts_.source[g]];
}

template <int D>
void Neighbourhood<D>::take_pressures(const Particles<D>& ps, const Vec<D>& g, bool clip) {
  take_pressures(ps);
  const std::size_t n = ps.size();
  for (std::size_t k = 0; k < ghosts_.size(); ++k) {
    const auto s = static_cast<std::size_t>(ghosts_.source[k]);
    double& p = p_[n + k];
    p += ps.rho[s] * g.dot(r_[n + k] - ps.r[s]);
    if (clip) p = std::max(p, 0.0);
  }
}

template <int D>
void Neighbourhood<D>::impermeable_velocities(const Particles<D>& ps,
                                              std::vector<Vec<D>>& out) const {
  const std::size_t n = ps.size();
  out.resize(size());
  std::copy(ps.u.begin(), ps.u.end(), out.begin());
  for (std::size_t g = 0; g < ghosts_.size(); ++g)
    out[n + g] = ghosts_.impermeable_velocity(g, ps.u[ghosts_.source[g]]);
  // A body is impermeable: its particles carry its rigid velocity.
  for (std::size_t j = 0; boundary_ && j < boundary_->size(); ++j)
    out[boundary_begin() + j] = boundary_->u_rigid[j];
}

template <int D>
std::vector<Vec<D>> Neighbourhood<D>::interpolate_velocity(
    const std::vector<Vec<D>>& points) const {
  const CellList<D>& cells = cell_list();
  std::vector<Vec<D>> out(points.size());
#pragma omp parallel for schedule(static) if (points.size() >= 256)
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto s = shepard_sum(
        cells, r_, kernel_, points[i], [&](int b) { return m_[b] / rho_[b]; },
        [&](int b) -> const Vec<D>& { return u_[b]; });
    out[i] = s.den > 0 ? Vec<D>(s.num / s.den)
                       : Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

template class Neighbourhood<1>;
template class Neighbourhood<2>;
template class Neighbourhood<3>;

}  // namespace sph
