#include "solver.hpp"

#include "incompressible.hpp"
#include "sph_sums.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sph {

double TimeStepLimits::min() const { return std::min({cfl, viscous, body_force, sound}); }

const char* TimeStepLimits::binding() const {
  const double m = min();
  if (m == sound) return "sound-speed";
  if (m == viscous) return "viscous";
  if (m == body_force) return "body-force";
  return "cfl";
}

template <int D>
Solver<D>::Solver(const SolverParams<D>& params, Particles<D> initial, double time, long step)
    : params_(params), kernel_(params.h), ps_(std::move(initial)), time_(time), step_(step) {
  if (!(params_.h > 0)) throw std::invalid_argument("smoothing length must be > 0");
  if (params_.scheme == Scheme::Wcsph && !(params_.sound_speed > 0))
    throw std::invalid_argument("the weakly compressible scheme needs a sound speed > 0");
  for (int k = 0; k < D; ++k) {
    const bool lo_p = params_.sides[k][0].kind == SideKind::Periodic;
    const bool hi_p = params_.sides[k][1].kind == SideKind::Periodic;
    if (lo_p != hi_p)
      throw std::invalid_argument("a periodic side needs a periodic opposite side (axis " +
                                  std::to_string(k) + ")");
  }
  multiphase_ = !params_.phases.empty();
  for (std::size_t a = 0; a < ps_.size(); ++a)
    if (ps_.phase[a] < 0 ||
        (multiphase_ ? static_cast<std::size_t>(ps_.phase[a]) >= params_.phases.size()
                     : ps_.phase[a] != 0))
      throw std::invalid_argument("particle " + std::to_string(ps_.id[a]) + " has phase " +
                                  std::to_string(ps_.phase[a]) + ", which the scene does not have");
  for (const auto& ph : params_.phases)
    if (!(ph.rho0 > 0) || !(ph.nu >= 0))
      throw std::invalid_argument("every fluid needs a density > 0 and a viscosity >= 0");
  setup_open_boundaries(step == 0);
  // The cell mesh covers the domain and the ghost layer of width 2h around it (beyond an open side,
  // its zone too).
  cell_bounds_ = params_.domain;
  for (int k = 0; k < D; ++k) {
    cell_bounds_.lo[k] -= kernel_.support();
    cell_bounds_.hi[k] += kernel_.support();
  }
  for (const auto& o : open_sides_) {
    if (o.side == 0)
      cell_bounds_.lo[o.axis] -= o.width;
    else
      cell_bounds_.hi[o.axis] += o.width;
  }
  if (params_.scheme != Scheme::Wcsph)
    corrector_ = std::make_unique<IncompressibleCorrector<D>>(*this);
  if (params_.dt <= 0 && !std::isfinite(limits().min()))
    throw std::invalid_argument(
        "no stability limit applies to choose the time step (inviscid, no body force, no velocity "
        "scale): give a time step");
  build_neighbourhood();
  compute_density();
  compute_pressure();
  compute_diagnostics();
  initial_limits_ = step_limits_ = limits();
}

template <int D>
Solver<D>::~Solver() = default;

template <int D>
void Solver<D>::build_neighbourhood(bool positions_only) {
  PartTimer timer(timings_, StepPart::Neighbourhood);
  build_ghosts<D>(ps_.r, params_.domain, params_.sides, kernel_.support(), ghosts_);
  const std::size_t n = ps_.size(), ng = ghosts_.size(), nt = n + ng;
  ext_r_.resize(nt);
  ext_u_.resize(nt);
  ext_m_.resize(nt);
  ext_rho_.resize(nt);
  ext_p_.resize(nt);
  ext_mu_.resize(nt);
  std::copy(ps_.r.begin(), ps_.r.end(), ext_r_.begin());
  std::copy(ghosts_.r.begin(), ghosts_.r.end(), ext_r_.begin() + static_cast<std::ptrdiff_t>(n));
  std::copy(ps_.m.begin(), ps_.m.end(), ext_m_.begin());
  for (std::size_t g = 0; g < ng; ++g) ext_m_[n + g] = ps_.m[ghosts_.source[g]];
  // Scalars carried over from the last density / pressure evaluation until they are recomputed.
  for (std::size_t i = 0; i < nt && !positions_only; ++i) {
    const std::size_t src = i < n ? i : static_cast<std::size_t>(ghosts_.source[i - n]);
    ext_rho_[i] = ps_.rho[src];
    ext_p_[i] = ps_.p[src];
    ext_mu_[i] = ps_.rho[src] * (multiphase_ ? phase_nu(ps_.phase[src]) : params_.nu);
  }
  if (multiphase_) {
    ext_v0_.resize(nt);
    for (std::size_t i = 0; i < nt; ++i) {
      const std::size_t src = i < n ? i : static_cast<std::size_t>(ghosts_.source[i - n]);
      ext_v0_[i] = ps_.m[src] / phase_rho0(ps_.phase[src]);
    }
  }
  if (!positions_only) refresh_ghost_velocities();
  neighbourhood_current_ = true;
  ++neighbourhood_version_;
}

// The cell list of the current neighbourhood, sorted on first use: the neighbourhood at the
// intermediate positions r~ of a step serves only the mesh sums, which bin the points themselves.
template <int D>
const CellList<D>& Solver<D>::cell_list() {
  if (cells_version_ != neighbourhood_version_) {
    PartTimer timer(timings_, StepPart::Neighbourhood);
    cells_.build(ext_r_, cell_bounds_, kernel_.support());
    cells_version_ = neighbourhood_version_;
  }
  return cells_;
}

template <int D>
void Solver<D>::list_pairs() {
  if (pairs_version_ == neighbourhood_version_) return;
  cell_list();
  PartTimer timer(timings_, StepPart::Neighbourhood);
  cells_.list_pairs(ext_r_, ps_.size(), kernel_.support());
  pairs_version_ = neighbourhood_version_;
}

template <int D>
template <class F>
void Solver<D>::for_each_pair(F&& f) {
  list_pairs();
  cells_.for_each_listed_pair(ext_r_, std::forward<F>(f));
}

template <int D>
void Solver<D>::refresh_ghost_velocities() {
  const std::size_t n = ps_.size();
  std::copy(ps_.u.begin(), ps_.u.end(), ext_u_.begin());
  for (std::size_t g = 0; g < ghosts_.size(); ++g)
    ext_u_[n + g] = ghosts_.velocity(g, ps_.u[ghosts_.source[g]]);
}

template <int D>
void Solver<D>::impermeable_velocities(std::vector<Vec<D>>& out) const {
  const std::size_t n = ps_.size();
  out.resize(n + ghosts_.size());
  std::copy(ps_.u.begin(), ps_.u.end(), out.begin());
  for (std::size_t g = 0; g < ghosts_.size(); ++g)
    out[n + g] = ghosts_.impermeable_velocity(g, ps_.u[ghosts_.source[g]]);
}

template <int D>
void Solver<D>::compute_density() {
  list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Density);
  const std::size_t n = ps_.size();
  const bool nd = params_.number_density;
  sum_.assign(n, 0.0);
  for_each_pair(DensitySum<D>{kernel_, ext_m_, sum_, n, nd});
  const double w0 = kernel_.value(0.0);
  for (std::size_t a = 0; a < n; ++a)
    ps_.rho[a] = nd ? ps_.m[a] * (sum_[a] + w0) : sum_[a] + ps_.m[a] * w0;
  for (std::size_t a = 0; a < n; ++a) ext_rho_[a] = ps_.rho[a];
  for (std::size_t g = 0; g < ghosts_.size(); ++g) ext_rho_[n + g] = ps_.rho[ghosts_.source[g]];
  if (multiphase_) {
    for (std::size_t i = 0; i < n + ghosts_.size(); ++i) {
      const std::size_t src = i < n ? i : static_cast<std::size_t>(ghosts_.source[i - n]);
      ext_mu_[i] = ext_rho_[i] * phase_nu(ps_.phase[src]);
    }
  } else {
    for (std::size_t i = 0; i < n + ghosts_.size(); ++i) ext_mu_[i] = ext_rho_[i] * params_.nu;
  }
}

template <int D>
void Solver<D>::compute_pressure() {
  const std::size_t n = ps_.size();
  if (params_.scheme == Scheme::Wcsph) {
    const double c2 = params_.sound_speed * params_.sound_speed;
    for (std::size_t a = 0; a < n; ++a) {
      if (params_.eos == Eos::Isothermal) {
        ps_.p[a] = c2 * ps_.rho[a];
      } else {
        const double g = params_.tait_gamma;
        const double r0 = multiphase_ ? phase_rho0(ps_.phase[a]) : params_.rho0;
        ps_.p[a] = r0 * c2 / g * (std::pow(ps_.rho[a] / r0, g) - 1.0);
      }
    }
  }
  // Incompressible schemes: p holds the pressure of the last projection (eq. 3.4).
  for (std::size_t a = 0; a < n; ++a) ext_p_[a] = ps_.p[a];
  for (std::size_t g = 0; g < ghosts_.size(); ++g) ext_p_[n + g] = ps_.p[ghosts_.source[g]];
}

template <int D>
void Solver<D>::compute_accelerations() {
  list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Forces);
  const std::size_t n = ps_.size();
  acc_.assign(n, Vec<D>::Zero());
  const double eta2 = params_.eta2_factor * params_.h * params_.h;
  const MomentumSum<D> momentum{kernel_, ext_u_, ext_m_, ext_rho_, ext_p_,
                                ext_mu_, acc_,   n,      eta2,     params_.scheme == Scheme::Wcsph};
  if (momentum.with_pressure)
    for_each_pair(momentum);
  else
    for_each_pair(ViscousSum<D>{momentum});
  if (params_.body_force_field) {
    for (std::size_t a = 0; a < n; ++a) acc_[a] += params_.body_force_field(ps_.r[a], time_);
  } else if (corrector_ && !multiphase_) {
    // Incompressible single-fluid schemes: along a bounded axis a constant g is balanced by the
    // hydrostatic pressure rho0 g.x, a gauge of the pressure (p = p' + rho0 g.x), so the particles
    // need not feel it and the projection solves for p'. Without this the projection has to hold
    // the whole weight of the fluid at every step, and at a wall it stops the first rows only in
    // part: they press into the wall at about g dt. Along a periodic axis g is a real drive
    // (Poiseuille) and stays. The output adds rho0 g.x back (IncompressibleCorrector::project).
    // Not with several fluids: there the remaining buoyancy g (1 - rho_ref / rho_a) jumps at the
    // interface and so would the projection's correction, which is interpolated to the particles;
    // with the whole g the correction (1/rho) grad p = g is continuous in equilibrium. (Measured on
    // the Rayleigh-Taylor test at 40 x 40: the growth rate came closer to theory, 1.253 against
    // 1.213 for 1.263, but the mixing fraction rose from 0.001 to 0.036.)
    const Vec<D> g_rest = params_.gravity - bounded_gravity();
    for (std::size_t a = 0; a < n; ++a) acc_[a] += g_rest;
  } else {
    for (std::size_t a = 0; a < n; ++a) acc_[a] += params_.gravity;
  }
}

template <int D>
Vec<D> Solver<D>::bounded_gravity() const {
  if (!corrector_ || multiphase_ || params_.body_force_field) return Vec<D>::Zero();
  Vec<D> g = params_.gravity;
  for (int k = 0; k < D; ++k)
    if (params_.sides[k][0].kind == SideKind::Periodic) g[k] = 0.0;
  return g;
}

template <int D>
TimeStepLimits Solver<D>::limits() const {
  TimeStepLimits lim;
  const double h = params_.h;
  double umax = params_.velocity_scale;
  for (const auto& u : ps_.u) umax = std::max(umax, u.norm());
  if (umax > 0) lim.cfl = params_.cfl_coefficient * h / umax;
  double nu = params_.nu;
  for (const auto& ph : params_.phases) nu = std::max(nu, ph.nu);
  if (nu > 0) lim.viscous = params_.viscous_coefficient * h * h / nu;
  const double g = params_.gravity.norm();
  if (g > 0) lim.body_force = params_.force_coefficient * std::sqrt(h / g);
  if (params_.scheme == Scheme::Wcsph)
    lim.sound = params_.sound_coefficient * h / params_.sound_speed;
  return lim;
}

template <int D>
double Solver<D>::next_dt() const {
  return params_.dt > 0 ? params_.dt : limits().min();
}

template <int D>
void Solver<D>::wrap_periodic() {
  for (int k = 0; k < D; ++k) {
    if (params_.sides[k][0].kind != SideKind::Periodic) continue;
    const double lo = params_.domain.lo[k], hi = params_.domain.hi[k], len = hi - lo;
    for (auto& x : ps_.r) {
      if (x[k] < lo)
        x[k] += len;
      else if (x[k] >= hi)
        x[k] -= len;
    }
  }
}

template <int D>
void Solver<D>::reflect_at_walls() {
  // A particle that ended a step slightly behind a wall (less than h, a first-order step grazing
  // the wall; the corrections' zero normal gradient does not push the first row off it) is
  // reflected back with its normal velocity reversed about the wall's. A particle further behind
  // is left there for the blow-up check.
  const double reach = params_.h;
  for (std::size_t a = 0; a < ps_.size(); ++a)
    for (int k = 0; k < D; ++k)
      for (int s = 0; s < 2; ++s) {
        const auto& side = params_.sides[k][s];
        if (!is_wall(side.kind)) continue;
        const double w = s ? params_.domain.hi[k] : params_.domain.lo[k];
        const double behind = s ? ps_.r[a][k] - w : w - ps_.r[a][k];
        if (behind > 0 && behind < reach) {
          ps_.r[a][k] = 2.0 * w - ps_.r[a][k];
          ps_.u[a][k] = 2.0 * side.velocity[k] - ps_.u[a][k];
          ++wall_reflections_;
        }
      }
}

template <int D>
void Solver<D>::step(double dt) {
  if (params_.reorder_every > 0 && step_ % params_.reorder_every == 0) reorder_by_cell();
  const std::size_t n = ps_.size();
  step_limits_ = limits();  // the limits this step was taken under, for the blow-up report
  if (!open_sides_.empty()) {
    classify_zones();
    set_zone_velocities(true, false);  // prescribed at inlets
  }
  // Right-hand sides at r^n: forces F_ab and body force, eq. (2.9).
  compute_accelerations();
  // First-order Euler, eqs. (4.1)-(4.2): U* = U^n + dt (g - sum_b F_ab); for the incompressible
  // schemes the projection (3.4) then gives U^{n+1}; positions move with U^{n+1}; the density
  // correction (3.12) then moves them to r^{n+1}. Zone particles keep their zone velocity.
  if (open_sides_.empty()) {
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
    for (std::size_t a = 0; a < n; ++a) ps_.u[a] += dt * acc_[a];
  } else {
    for (std::size_t a = 0; a < n; ++a)
      if (zone_[a] < 0) ps_.u[a] += dt * acc_[a];
    // Outlets: extrapolated from U*, so that the outlet zone does not hold the fluid back (with
    // U^n there, the projection would see the step's change of the outflow as a divergence at the
    // outlet face and undo it).
    refresh_ghost_velocities();
    set_zone_velocities(false, true);
  }
  if (corrector_) corrector_->project(dt);
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
  for (std::size_t a = 0; a < n; ++a) ps_.r[a] += dt * ps_.u[a];
  wrap_periodic();
  neighbourhood_current_ = false;
  if (corrector_) corrector_->correct_density();
  reflect_at_walls();
  time_ += dt;
  ++step_;
  last_dt_ = dt;
  if (!open_sides_.empty()) update_open_boundaries(dt);
  check_blow_up(dt);
  if (neighbourhood_current_)
    refresh_ghost_velocities();
  else
    build_neighbourhood();
  compute_density();
  compute_pressure();
  compute_diagnostics();
}

template <int D>
void Solver<D>::check_density_rms(double rms) {
  if (params_.max_density_rms <= 0 || rms <= params_.max_density_rms) return;  // NaN fails
  std::vector<std::size_t> bad;
  for (std::size_t a = 0; a < ps_.size(); ++a)
    if (std::abs(ps_.rho[a] / phase_rho0(ps_.phase[a]) - 1.0) > params_.max_density_rms)
      bad.push_back(a);
  std::ostringstream msg;
  msg << "density collapse at step " << step_ << ", t = " << time_
      << ": the density rms at the auxiliary-mesh cell centres is " << rms
      << " of rho0 (limit stability.max_density_rms = " << params_.max_density_rms << "; "
      << bad.size() << " particle(s) more than that off rho0)";
  throw BlowUp(msg.str(), step_, time_, "density-collapse", bad);
}

template <int D>
double Solver<D>::step_start_mesh_density_rms() const {
  return corrector_ ? corrector_->start_rms() : 0.0;
}

template <int D>
void Solver<D>::check_density() {
  if (corrector_) check_density_rms(mesh_density_rms());
}

template <int D>
double Solver<D>::mesh_density_rms() const {
  // Once per state (a step computes it anyway for the state it starts from, with the projection's
  // divergence: step_start_mesh_density_rms). Needs the neighbourhood of the state.
  if (mesh_rms_pending_ && corrector_ && neighbourhood_current_) {
    mesh_rms_ = corrector_->mesh_density_rms();
    mesh_rms_pending_ = false;
  }
  return mesh_rms_;
}

template <int D>
void Solver<D>::reorder_by_cell() {
  CellList<D> cl;
  cl.build(ps_.r, cell_bounds_, kernel_.support());
  const auto& order = cl.order();  // stable within a cell
  bool sorted = true;
  for (std::size_t i = 0; i < order.size() && sorted; ++i)
    sorted = order[i] == static_cast<std::int32_t>(i);
  if (sorted) return;
  ps_.permute(order);
  neighbourhood_current_ = false;
  build_neighbourhood();
}

template <int D>
void Solver<D>::check_blow_up(double dt) {
  PartTimer timer(timings_, StepPart::Checks);
  const std::size_t n = ps_.size();
  std::vector<std::size_t> bad;
  auto fail = [&](const std::string& check, const std::string& detail) {
    std::ostringstream msg;
    msg << "blow-up at step " << step_ << ", t = " << time_ << ": " << detail << " (dt = " << dt
        << "; binding stability limit at the start of the run " << initial_limits_.binding()
        << " = " << initial_limits_.min() << ", at the start of this step "
        << step_limits_.binding() << " = " << step_limits_.min() << ")";
    throw BlowUp(msg.str(), step_, time_, check, bad);
  };
  for (std::size_t a = 0; a < n; ++a)
    if (!ps_.r[a].allFinite() || !ps_.u[a].allFinite()) bad.push_back(a);
  if (!bad.empty())
    fail("non-finite", std::to_string(bad.size()) +
                           " particle(s) with non-finite position or "
                           "velocity (first id " +
                           std::to_string(ps_.id[bad[0]]) + ")");
  for (std::size_t a = 0; a < n; ++a)
    for (int k = 0; k < D; ++k) {
      const auto& s = params_.sides[k];
      if ((is_wall(s[0].kind) && ps_.r[a][k] < params_.domain.lo[k]) ||
          (is_wall(s[1].kind) && ps_.r[a][k] > params_.domain.hi[k])) {
        bad.push_back(a);
        break;
      }
    }
  if (!bad.empty())
    fail("escaped", std::to_string(bad.size()) + " particle(s) crossed a wall (first id " +
                        std::to_string(ps_.id[bad[0]]) + ")");
  double limit = params_.max_speed;
  if (limit <= 0) {
    // Ten times the expected speed; for wcsph the expected speed is at least the sound speed (a
    // gas expanding into a void legitimately exceeds c, an unstable step grows without bound).
    double scale = params_.velocity_scale;
    if (params_.scheme == Scheme::Wcsph) scale = std::max(scale, params_.sound_speed);
    limit = scale > 0 ? 10.0 * scale : std::numeric_limits<double>::infinity();
  }
  double vmax = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const double v = ps_.u[a].norm();
    vmax = std::max(vmax, v);
    if (v > limit) bad.push_back(a);
  }
  if (!bad.empty()) {
    std::ostringstream d;
    d << "runaway speed: " << bad.size() << " particle(s) faster than " << limit << " (max " << vmax
      << ", first id " << ps_.id[bad[0]] << ")";
    fail("runaway-speed", d.str());
  }
}

template <int D>
void Solver<D>::compute_diagnostics() {
  const std::size_t n = ps_.size();
  Diagnostics d;
  if (!multiphase_ && open_sides_.empty()) {
    double mean = 0;
    for (std::size_t a = 0; a < n; ++a) {
      d.kinetic_energy += 0.5 * ps_.m[a] * ps_.u[a].squaredNorm();
      d.max_speed = std::max(d.max_speed, ps_.u[a].norm());
      mean += ps_.rho[a];
    }
    mean /= static_cast<double>(std::max<std::size_t>(n, 1));
    double var = 0;
    for (std::size_t a = 0; a < n; ++a) var += (ps_.rho[a] - mean) * (ps_.rho[a] - mean);
    d.density_rms =
        std::sqrt(var / static_cast<double>(std::max<std::size_t>(n, 1))) / params_.rho0;
  } else {
    // Several fluids or open boundaries: rho / rho0 of each particle's own fluid, over the
    // particles in the fluid domain (the zones' random layout is not the fluid's state).
    double mean = 0, count = 0;
    for (std::size_t a = 0; a < n; ++a) {
      d.kinetic_energy += 0.5 * ps_.m[a] * ps_.u[a].squaredNorm();
      d.max_speed = std::max(d.max_speed, ps_.u[a].norm());
      if (zone_of(ps_.r[a]) != Zone::Fluid) continue;
      mean += ps_.rho[a] / phase_rho0(ps_.phase[a]);
      count += 1;
    }
    mean /= std::max(count, 1.0);
    double var = 0;
    for (std::size_t a = 0; a < n; ++a) {
      if (zone_of(ps_.r[a]) != Zone::Fluid) continue;
      const double x = ps_.rho[a] / phase_rho0(ps_.phase[a]) - mean;
      var += x * x;
    }
    d.density_rms = std::sqrt(var / std::max(count, 1.0));
  }
  diag_ = d;
  mesh_rms_pending_ = corrector_ != nullptr;
  divergence_current_ = false;
}

template <int D>
double Solver<D>::divergence_rms() {
  // Computed only when asked for (a pair loop: diagnostics rows need it, the step does not), once
  // per state (compute_diagnostics marks a new state); after a failed step the last value stands.
  if (divergence_current_ || !neighbourhood_current_) return divergence_rms_;
  list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Checks);
  // Velocity divergence of the current state: (1/rho_a) sum_b m_b U_ba . grad_a W_ab, with the
  // impermeable-wall velocities of the mirrors (see IncompressibleCorrector::mesh_divergence).
  const std::size_t n = ps_.size();
  div_.assign(n, 0.0);
  impermeable_velocities(u_work_);
  for_each_pair([&](int a, int b, const Vec<D>& rab, double r) {
    const double s = -(u_work_[a] - u_work_[b]).dot(kernel_.gradient(rab, r));
    div_[a] += ext_m_[b] * s;
    if (static_cast<std::size_t>(b) < n) div_[b] += ext_m_[a] * s;
  });
  double dsum = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const double da = div_[a] / ps_.rho[a];
    dsum += da * da;
  }
  divergence_rms_ = std::sqrt(dsum / static_cast<double>(std::max<std::size_t>(n, 1)));
  divergence_current_ = true;
  return divergence_rms_;
}

template <int D>
void Solver<D>::apply_projection(double dt) {
  if (!corrector_) throw std::logic_error("apply_projection: not an incompressible scheme");
  if (!neighbourhood_current_) build_neighbourhood();
  if (!open_sides_.empty()) classify_zones();
  corrector_->project(dt);
  refresh_ghost_velocities();
  compute_diagnostics();
}

template <int D>
void Solver<D>::apply_density_correction() {
  if (!corrector_) throw std::logic_error("apply_density_correction: not an incompressible scheme");
  if (!open_sides_.empty()) classify_zones();
  corrector_->correct_density();
  reflect_at_walls();
  build_neighbourhood();
  compute_density();
  compute_pressure();
  compute_diagnostics();
}

template <int D>
int Solver<D>::poisson_factorisations() const {
  return corrector_ ? corrector_->numeric_factorisations() : 0;
}

template <int D>
long Solver<D>::poisson_cg_iterations() const {
  return corrector_ ? corrector_->cg_iterations() : 0;
}

template <int D>
double Solver<D>::mesh_divergence_rms() {
  if (!corrector_) throw std::logic_error("mesh_divergence_rms: not an incompressible scheme");
  if (!neighbourhood_current_) build_neighbourhood();
  return corrector_->mesh_divergence_rms();
}

template <int D>
std::vector<int> Solver<D>::neighbour_counts() {
  if (!neighbourhood_current_) build_neighbourhood();
  const std::size_t n = ps_.size();
  std::vector<int> count(n, 0);
  for_each_pair([&](int a, int b, const Vec<D>&, double) {
    ++count[a];
    if (static_cast<std::size_t>(b) < n) ++count[b];
  });
  return count;
}

template <int D>
std::vector<Vec<D>> Solver<D>::interpolate_velocity(const std::vector<Vec<D>>& points) {
  if (!neighbourhood_current_) build_neighbourhood();
  const CellList<D>& cells = cell_list();
  std::vector<Vec<D>> out(points.size());
#pragma omp parallel for schedule(static) if (points.size() >= 256)
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec<D>& x = points[i];
    Vec<D> num = Vec<D>::Zero();
    double den = 0;
    cells.for_each_near(ext_r_, x, kernel_.support(), [&](int b, const Vec<D>&, double r) {
      const double vw = ext_m_[b] / ext_rho_[b] * kernel_.value(r);
      num += vw * ext_u_[b];
      den += vw;
    });
    out[i] =
        den > 0 ? Vec<D>(num / den) : Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

// ------------------------------------------------------------------------------------------------
// Open boundaries (section 4.4). An inlet side has a zone of thickness w outside its face, filled
// with particles that move with the prescribed velocity; they take part in the SPH sums (so the
// fluid next to the face sees full kernel support) and become fluid particles when they cross the
// face. New particles enter the zone at its upstream end: the face is divided into slots of about
// dx, each slot accumulates the volume u_n dt A_slot swept through it, and whenever that reaches a
// particle's volume dx^D a particle is created at a random position across the slot, as far
// downstream as the excess volume says. An outlet side has a zone too: fluid particles that cross
// the face move on with the velocity extrapolated from the fluid just inside (zero normal
// gradient) and are removed at the end of the zone. The auxiliary mesh takes an inlet face as a
// wall (the velocity is given: zero normal derivative of the pressure) and an outlet face as the
// reference pressure (zero Dirichlet).

template <int D>
void Solver<D>::setup_open_boundaries(bool fresh_run) {
  const double dx = params_.spacing > 0 ? params_.spacing : params_.h / 1.3;
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      const auto& side = params_.sides[k][s];
      if (side.kind != SideKind::Inlet && side.kind != SideKind::Outlet) continue;
      OpenSide o;
      o.axis = k;
      o.side = s;
      o.inlet = side.kind == SideKind::Inlet;
      o.width = side.zone_width > 0 ? side.zone_width : kernel_.support();
      o.phase = o.inlet ? side.phase : 0;
      if (o.phase < 0 ||
          (multiphase_ ? static_cast<std::size_t>(o.phase) >= params_.phases.size() : o.phase != 0))
        throw std::invalid_argument("an inlet names a phase the scene does not have");
      o.slot_count = 1;
      for (int b = 0; b < D; ++b) {
        if (b == k) {
          o.slots[b] = 1;
          o.slot_size[b] = 0;
          continue;
        }
        const double ext = params_.domain.hi[b] - params_.domain.lo[b];
        o.slots[b] = std::max(1, static_cast<int>(std::lround(ext / dx)));
        o.slot_size[b] = ext / o.slots[b];
        o.slot_count *= static_cast<std::size_t>(o.slots[b]);
      }
      o.first_slot = slot_volume_.size();
      slot_volume_.resize(slot_volume_.size() + (o.inlet ? o.slot_count : 0), 0.0);
      open_sides_.push_back(o);
    }
  if (open_sides_.empty()) return;
  for (int k = 0; k < D; ++k)
    if (params_.sides[k][0].kind == SideKind::Periodic &&
        std::any_of(open_sides_.begin(), open_sides_.end(),
                    [&](const OpenSide& o) { return o.axis == k; }))
      throw std::invalid_argument("an open side cannot be periodic");
  rng_.seed(params_.seed);
  next_id_ = ps_.size() ? *std::max_element(ps_.id.begin(), ps_.id.end()) + 1 : 0;
  if (!fresh_run) return;
  // A fresh run fills the zones: lattice columns at the slots, the inlet's across the slot at
  // random, the outlet's at the slot centres (the continuation of the initial lattice).
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (const auto& o : open_sides_) {
    const double rho0 = phase_rho0(o.phase);
    const double area = o.slot_area();
    const double vp = std::pow(dx, D), along = vp / area;
    const double face = o.side ? params_.domain.hi[o.axis] : params_.domain.lo[o.axis];
    const double outward = o.side ? 1.0 : -1.0;
    for (std::size_t j = 0; j < o.slot_count; ++j) {
      const Vec<D> base = o.slot_corner(j, params_.domain);
      double d_last = 0;
      for (int i = 0;; ++i) {
        const double d = (i + 0.5) * along;
        if (d > o.width) break;
        d_last = d;
        Vec<D> x = base;
        for (int b = 0; b < D; ++b)
          if (b != o.axis) x[b] += (o.inlet ? uni(rng_) : 0.5) * o.slot_size[b];
        x[o.axis] = face + outward * d;
        Vec<D> u = Vec<D>::Zero();
        if (o.inlet) {
          const auto& side = params_.sides[o.axis][o.side];
          u = side.profile ? side.profile(x, time_) : side.velocity;
        }
        ps_.push_back(x, u, rho0 * vp, rho0, o.phase, next_id_++);
      }
      if (o.inlet) slot_volume_[o.first_slot + j] = (o.width - d_last) * area;
    }
  }
}

template <int D>
int Solver<D>::open_side_of(const Vec<D>& x) const {
  for (std::size_t i = 0; i < open_sides_.size(); ++i) {
    const auto& o = open_sides_[i];
    if (o.side == 0 ? x[o.axis] < params_.domain.lo[o.axis] : x[o.axis] > params_.domain.hi[o.axis])
      return static_cast<int>(i);
  }
  return -1;
}

template <int D>
Zone Solver<D>::zone_of(const Vec<D>& x) const {
  const int i = open_side_of(x);
  if (i < 0) return Zone::Fluid;
  return open_sides_[static_cast<std::size_t>(i)].inlet ? Zone::Inlet : Zone::Outlet;
}

template <int D>
void Solver<D>::classify_zones() {
  zone_.resize(ps_.size());
  for (std::size_t a = 0; a < ps_.size(); ++a)
    zone_[a] = static_cast<std::int8_t>(open_side_of(ps_.r[a]));
}

template <int D>
void Solver<D>::set_zone_velocities(bool inlets, bool outlets) {
  if (!neighbourhood_current_) build_neighbourhood();
  const std::size_t n = ps_.size();
  bool changed = false;
  for (std::size_t a = 0; a < n; ++a) {
    if (zone_[a] < 0) continue;
    const auto& o = open_sides_[static_cast<std::size_t>(zone_[a])];
    const auto& side = params_.sides[o.axis][o.side];
    if (o.inlet) {
      if (!inlets) continue;
      ps_.u[a] = side.profile ? side.profile(ps_.r[a], time_) : side.velocity;
      changed = true;
      continue;
    }
    if (!outlets) continue;
    // Outlet: the Shepard interpolant of the fluid's velocity at the point h inside the face.
    Vec<D> x = ps_.r[a];
    x[o.axis] =
        o.side ? params_.domain.hi[o.axis] - params_.h : params_.domain.lo[o.axis] + params_.h;
    Vec<D> num = Vec<D>::Zero();
    double den = 0;
    cell_list().for_each_near(ext_r_, x, kernel_.support(), [&](int b, const Vec<D>&, double r) {
      const std::size_t src =
          static_cast<std::size_t>(b) < n ? static_cast<std::size_t>(b) : ghosts_.source[b - n];
      if (zone_[src] >= 0) return;
      const double vw = ext_m_[b] / ext_rho_[b] * kernel_.value(r);
      num += vw * ext_u_[b];
      den += vw;
    });
    if (den > 0) {
      ps_.u[a] = num / den;
      changed = true;
    }
  }
  if (changed) refresh_ghost_velocities();
}

template <int D>
void Solver<D>::update_open_boundaries(double dt) {
  const std::size_t n = ps_.size();
  // Mass crossing the faces during the step.
  auto& keep = keep_;
  keep.assign(n, 1);
  for (std::size_t a = 0; a < n; ++a) {
    const int now = open_side_of(ps_.r[a]), before = zone_[a];
    if (now != before) {
      if (before >= 0 && open_sides_[static_cast<std::size_t>(before)].inlet) mass_in_ += ps_.m[a];
      if (now >= 0 && open_sides_[static_cast<std::size_t>(now)].inlet) mass_in_ -= ps_.m[a];
      if (now >= 0 && !open_sides_[static_cast<std::size_t>(now)].inlet) mass_out_ += ps_.m[a];
      if (before >= 0 && !open_sides_[static_cast<std::size_t>(before)].inlet)
        mass_out_ -= ps_.m[a];
    }
    if (now >= 0) {  // beyond the end of its zone: removed
      const auto& o = open_sides_[static_cast<std::size_t>(now)];
      const double beyond = o.side ? ps_.r[a][o.axis] - params_.domain.hi[o.axis]
                                   : params_.domain.lo[o.axis] - ps_.r[a][o.axis];
      if (beyond > o.width) keep[a] = 0;
    }
  }
  if (std::find(keep.begin(), keep.end(), 0) != keep.end()) ps_.compact(keep);
  for (std::size_t i = 0; i < open_sides_.size(); ++i)
    if (open_sides_[i].inlet) create_inlet_particles(i, dt);
  neighbourhood_current_ = false;
}

template <int D>
void Solver<D>::create_inlet_particles(std::size_t side_index, double dt) {
  const auto& o = open_sides_[side_index];
  const auto& side = params_.sides[o.axis][o.side];
  const double dx = params_.spacing > 0 ? params_.spacing : params_.h / 1.3;
  const double vp = std::pow(dx, D), rho0 = phase_rho0(o.phase);
  const double area = o.slot_area();
  const double face = o.side ? params_.domain.hi[o.axis] : params_.domain.lo[o.axis];
  const double inward = o.side ? -1.0 : 1.0;
  const double upstream = face - inward * o.width;  // the zone's outer end
  const double t_n = time_ - dt;                    // the zone moved with the velocity at t^n
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t j = 0; j < o.slot_count; ++j) {
    Vec<D> x = o.slot_corner(j, params_.domain);
    for (int b = 0; b < D; ++b)
      if (b != o.axis) x[b] += 0.5 * o.slot_size[b];  // the slot's centre
    x[o.axis] = upstream;
    const Vec<D> u_end = side.profile ? side.profile(x, t_n) : side.velocity;
    double& vol = slot_volume_[o.first_slot + j];
    vol += std::max(0.0, inward * u_end[o.axis]) * area * dt;
    while (vol >= vp) {
      vol -= vp;
      Vec<D> xn = x;
      for (int b = 0; b < D; ++b)
        if (b != o.axis) xn[b] += (uni(rng_) - 0.5) * o.slot_size[b];
      xn[o.axis] = upstream + inward * vol / area;
      const Vec<D> un = side.profile ? side.profile(xn, time_) : side.velocity;
      ps_.push_back(xn, un, rho0 * vp, rho0, o.phase, next_id_++);
    }
  }
}

template <int D>
OpenBoundaryState Solver<D>::open_boundary_state() const {
  OpenBoundaryState s;
  s.slot_volume = slot_volume_;
  s.mass_in = mass_in_;
  s.mass_out = mass_out_;
  s.next_id = next_id_;
  std::ostringstream os;
  os << rng_;
  s.rng = os.str();
  return s;
}

template <int D>
void Solver<D>::restore_open_boundary_state(const OpenBoundaryState& s) {
  if (s.slot_volume.size() != slot_volume_.size())
    throw std::invalid_argument("the saved inlet state has " +
                                std::to_string(s.slot_volume.size()) + " slots, the scene " +
                                std::to_string(slot_volume_.size()));
  slot_volume_ = s.slot_volume;
  mass_in_ = s.mass_in;
  mass_out_ = s.mass_out;
  next_id_ = std::max(next_id_, s.next_id);
  if (!s.rng.empty()) {
    std::istringstream is(s.rng);
    is >> rng_;
    if (!is) throw std::invalid_argument("the saved random-number state cannot be read");
  }
}

template class Solver<1>;
template class Solver<2>;
template class Solver<3>;

}  // namespace sph
