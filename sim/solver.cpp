#include "solver.hpp"

#include "disorder.hpp"
#include "free_surface.hpp"
#include "particle_shifting.hpp"
#include "pressure_schemes.hpp"

#include "sph_sums.hpp"
#include "walls.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sph {

namespace {

// The checks of the parameters and the initial particles that the parts do not make themselves.
template <int D>
void check_input(const SolverParams<D>& params, const Particles<D>& ps) {
  if (!(params.h > 0)) throw std::invalid_argument("smoothing length must be > 0");
  if (params.scheme == Scheme::Wcsph && !(params.sound_speed > 0))
    throw std::invalid_argument("the weakly compressible scheme needs a sound speed > 0");
  for (int k = 0; k < D; ++k) {
    const bool lo_p = params.sides[k][0].kind == SideKind::Periodic;
    const bool hi_p = params.sides[k][1].kind == SideKind::Periodic;
    if (lo_p != hi_p)
      throw std::invalid_argument("a periodic side needs a periodic opposite side (axis " +
                                  std::to_string(k) + ")");
  }
  const bool multiphase = !params.phases.empty();
  for (std::size_t a = 0; a < ps.size(); ++a)
    if (ps.phase[a] < 0 ||
        (multiphase ? static_cast<std::size_t>(ps.phase[a]) >= params.phases.size()
                    : ps.phase[a] != 0))
      throw std::invalid_argument("particle " + std::to_string(ps.id[a]) + " has phase " +
                                  std::to_string(ps.phase[a]) + ", which the scene does not have");
  for (const auto& ph : params.phases)
    if (!(ph.rho0 > 0) || !(ph.nu >= 0))
      throw std::invalid_argument("every fluid needs a density > 0 and a viscosity >= 0");
  bool open = false;
  for (const auto& axis : params.sides)
    for (const auto& side : axis)
      open = open || side.kind == SideKind::Inlet || side.kind == SideKind::Outlet;
  if (open && params.integrator == Integrator::Midpoint)
    throw std::invalid_argument("the midpoint integrator does not support inlet and outlet sides");
  if (params.shifting == Shifting::DeltaPlus && !(params.velocity_scale > 0))
    throw std::invalid_argument("delta-plus shifting needs a velocity scale > 0 (its strength)");
  // The continuity density is integrated once per step: the midpoint stage would see rho^n.
  if (params.continuity_density && params.integrator == Integrator::Midpoint)
    throw std::invalid_argument("the midpoint integrator does not support the continuity density");
}

}  // namespace

template <int D>
Solver<D>::Solver(const SolverParams<D>& params, Particles<D> initial, double time, long step)
    : params_(params),
      kernel_(params.h),
      ps_(std::move(initial)),
      time_(time),
      step_(step),
      open_(params_, kernel_),
      bodies_(params_, kernel_),
      nb_(params_, kernel_, timings_) {
  check_input(params_, ps_);
  open_.setup(ps_, time_, step == 0);
  // The cell mesh covers the domain and the ghost layer of width 2h around it (beyond an open side,
  // its zone too).
  Box<D> cell_bounds = params_.domain;
  for (int k = 0; k < D; ++k) {
    cell_bounds.lo[k] -= kernel_.support();
    cell_bounds.hi[k] += kernel_.support();
  }
  nb_.set_cell_bounds(open_.extend(cell_bounds));
  lattice_number_density_ =
      lattice_number_density(kernel_, params_.spacing > 0 ? params_.spacing : params_.h / 1.3);
  if (!bodies_.empty()) {
    bodies_.setup(params_.spacing > 0 ? params_.spacing : params_.h / 1.3, time_);
    nb_.set_boundary(&bodies_.particles());
  }
  scheme_ = make_pressure_scheme(scheme_context());
  if (params_.dt <= 0 && !std::isfinite(limits().min()))
    throw std::invalid_argument(
        "no stability limit applies to choose the time step (inviscid, no body force, no velocity "
        "scale): give a time step");
  nb_.build(ps_);
  compute_density(0.0);
  detect_free_surface();
  compute_pressure();
  update_bodies();
  compute_diagnostics();
  initial_limits_ = step_limits_ = limits();
}

template <int D>
Solver<D>::~Solver() = default;

template <int D>
SchemeContext<D> Solver<D>::scheme_context() {
  return SchemeContext<D>{params_, kernel_, ps_, nb_, open_, timings_, time_, step_, bodies_};
}

// One step of eq. (4.2), first-order Euler (eq. 4.1), or with the midpoint rule (midpoint_stages)
// or the leapfrog (leapfrog_kick) in place of the first three lines:
//   U* = U^n + dt (g - sum_b F_ab)                      forces at r^n, predictor
//   U^{n+1} = U* - grad psi                             projection (3.4), incompressible schemes
//   r~ = r^n + dt U^{n+1}                               move
//   r^{n+1} = r~ - grad phi                             density correction (3.12),
//   projection-density
// then the walls, the open boundaries, the checks, and the density (2.7) and pressure at r^{n+1}
// (for wcsph, the pressure of the equation of state enters the forces of the next step). Zone
// particles keep their zone velocity.
template <int D>
void Solver<D>::step(double dt) {
  if (params_.reorder_every > 0 && step_ % params_.reorder_every == 0) reorder_by_cell();
  step_limits_ = limits();  // the limits this step was taken under, for the blow-up report
  if (!open_.empty()) {
    open_.classify(ps_);
    open_.set_zone_velocities(ps_, nb_, time_, true, false);  // prescribed at inlets
  }
  // A free surface will be detected here, at r^n, before the forces and the corrections that
  // treat the surface particles apart. The solid bodies' boundary particles are in the
  // neighbourhood with the fields extrapolated from the fluid (update_bodies), so the forces below
  // include theirs on the fluid.
  if (params_.integrator == Integrator::Midpoint) {
    midpoint_stages(dt);
  } else if (params_.integrator == Integrator::Leapfrog && scheme_->uses_mesh()) {
    leapfrog_kick(dt);
    move_particles(dt, ps_.u);
  } else {
    compute_accelerations();
    predict_velocities(dt);
    scheme_->correct_velocity(dt);
    move_particles(dt, ps_.u);
  }
  scheme_->correct_positions();
  wall_reflections_ += reflect_at_walls(ps_, params_);
  if (!bodies_.empty()) check_bodies(step_ + 1, time_ + dt);
  // The particle regulariser (particle shifting), after the density correction and after the walls
  // reflected the particles that grazed them, so that the mirrors see every particle inside.
  if (params_.shifting != Shifting::None) regularise(dt);
  time_ += dt;
  ++step_;
  last_dt_ = dt;
  if (!open_.empty()) {
    open_.update(ps_, dt, time_);
    nb_.invalidate();
  }
  check_blow_up(ps_, params_, scheme_->sound_speed(), dt, step_, time_, initial_limits_,
                step_limits_, timings_);
  evaluate_state(dt);
}

template <int D>
void Solver<D>::compute_accelerations() {
  nb_.list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Forces);
  const std::size_t n = ps_.size();
  acc_.assign(n, Vec<D>::Zero());
  const double eta2 = params_.eta2_factor * params_.h * params_.h;
  const MomentumSum<D> momentum{
      kernel_,  nb_.u(), nb_.m(), nb_.rho(), nb_.p(),
      nb_.mu(), acc_,    n,       eta2,      scheme_->pressure_in_momentum()};
  if (momentum.with_pressure && params_.continuity_density &&
      bounded_gravity(params_).squaredNorm() > 0)
    add_hydrostatic_consistent_forces(momentum);
  else if (momentum.with_pressure)
    nb_.for_each_pair(momentum);
  else
    nb_.for_each_pair(ViscousSum<D>{momentum});
  if (params_.body_force_field) {
    for (std::size_t a = 0; a < n; ++a) acc_[a] += params_.body_force_field(ps_.r[a], time_);
  } else if (scheme_->gravity_gauge()) {
    // Along a bounded axis a constant g is balanced by the hydrostatic pressure rho0 g.x, a gauge
    // of the pressure (p = p' + rho0 g.x), so the particles need not feel it and the projection
    // solves for p'. Without this the projection has to hold the whole weight of the fluid at every
    // step, and at a wall it stops the first rows only in part: they press into the wall at about
    // g dt. Along a periodic axis g is a real drive (Poiseuille) and stays. The output adds
    // rho0 g.x back. Not with several fluids: there the remaining buoyancy g (1 - rho_ref / rho_a)
    // jumps at the interface and so would the projection's correction, which is interpolated to
    // the particles; with the whole g the correction (1/rho) grad p = g is continuous in
    // equilibrium, which keeps the fluids from mixing.
    const Vec<D> g_rest = params_.gravity - scheme_->hydrostatic_gravity();
    for (std::size_t a = 0; a < n; ++a) acc_[a] += g_rest;
  } else {
    for (std::size_t a = 0; a < n; ++a) acc_[a] += params_.gravity;
  }
}

// wcsph with the continuity density under a weight: the particles with a full kernel support take
// the pressure gradient
//   grad P_a = B_a^-T sum_b V_b (P_b - P_a) grad_a W_ab        (HydrostaticMomentumSum),
// exact for the hydrostatic (linear) pressure whatever the particles' arrangement; the others, in
// the free surface's layer, the symmetric form of eq. (2.9), whose P_a sum_b V_b grad_a W_ab there
// is the push of the empty side at zero pressure. Why: the symmetric form's P_a sum_b grad_a W_ab
// is also a stiffness of the positions proportional to the pressure, and on a square lattice under
// the cubic spline (h = 1.3 dx) it is negative near k = (pi, pi) / dx, where the SPH divergence
// vanishes (the density and the pressure do not respond): under the hydrostatic pressure those
// modes grow at about 0.2 (g H)^(1/2) / dx from the floor up (bench/results/history-surface.md,
// session 6). Not with the summed density: its truncated sums clip the layer's pressure to zero
// over 2h, not a linear field for the full rows below to take the gradient of.
template <int D>
void Solver<D>::add_hydrostatic_consistent_forces(const MomentumSum<D>& momentum) {
  const std::size_t n = ps_.size();
  symmetric_.assign(n, Vec<D>::Zero());
  grad_p_.assign(n, Vec<D>::Zero());
  moment_.assign(n, Eigen::Matrix<double, D, D>::Zero());
  nb_.for_each_pair(HydrostaticMomentumSum<D>{momentum, symmetric_, grad_p_, moment_});
  const auto& rho = nb_.rho();
  for (std::size_t a = 0; a < n; ++a) {
    // Full: the support not truncated by a surface (free_surface.hpp) and B_a far from singular
    // (near I there; a particle in a thin sheet is neither).
    const auto& b = moment_[a];
    if (b.trace() >= kTruncatedDivergence * D && b.determinant() > 0.5)
      acc_[a] -= b.transpose().inverse() * grad_p_[a] / rho[a];
    else
      acc_[a] += symmetric_[a];
  }
}

template <int D>
void Solver<D>::predict_velocities(double dt) {
  const std::size_t n = ps_.size();
  if (open_.empty()) {
#pragma omp parallel for schedule(static) if (n >= kStreamingThreshold)
    for (std::size_t a = 0; a < n; ++a) ps_.u[a] += dt * acc_[a];
    return;
  }
  for (std::size_t a = 0; a < n; ++a)
    if (!open_.in_zone(a)) ps_.u[a] += dt * acc_[a];
  // Outlets: extrapolated from U*, so that the outlet zone does not hold the fluid back (with
  // U^n there, the projection would see the step's change of the outflow as a divergence at the
  // outlet face and undo it).
  nb_.refresh_velocities(ps_);
  open_.set_zone_velocities(ps_, nb_, time_, false, true);
}

template <int D>
void Solver<D>::move_particles(double dt, const std::vector<Vec<D>>& u) {
  const std::size_t n = ps_.size();
#pragma omp parallel for schedule(static) if (n >= kStreamingThreshold)
  for (std::size_t a = 0; a < n; ++a) ps_.r[a] += dt * u[a];
  wrap_periodic(ps_.r, params_);
  // The bodies move with the fluid: the density correction sees them at the step's end.
  if (!bodies_.empty()) bodies_.place(time_ + dt);
  nb_.invalidate();
}

// The explicit midpoint rule (second order in dt), each stage a full projection step at the
// positions of its start:
//   U^{n+1/2} = P(r^n) [U^n + (dt/2) a(r^n, U^n)],          r^{n+1/2} = r^n + (dt/2) U^{n+1/2}
//   U^{n+1}   = P(r^{n+1/2}) [U^n + dt a(r^{n+1/2}, U^{n+1/2})], r~ = r^n + dt U^{n+1/2}
// with a the accelerations of eq. (2.9) (and the body force at the stage's time) and P the
// scheme's velocity correction (the projection 3.4; none for wcsph, whose pressure comes from the
// density at the stage's positions). step() then applies the density correction (3.12) once, to r~.
template <int D>
void Solver<D>::midpoint_stages(double dt) {
  const double t0 = time_;
  r_start_ = ps_.r;
  u_start_ = ps_.u;
  compute_accelerations();
  predict_velocities(0.5 * dt);
  scheme_->correct_velocity(0.5 * dt);
  midpoint_start_rms_ = scheme_->step_start_mesh_density_rms();
  u_half_ = ps_.u;
  move_particles(0.5 * dt, u_half_);
  // The state at r^{n+1/2}, t + dt/2: neighbourhood, density, pressure (wcsph), the bodies.
  time_ = t0 + 0.5 * dt;
  nb_.build(ps_);
  compute_density(0.0);  // the summed density (midpoint refuses the continuity form)
  detect_free_surface();
  compute_pressure();
  update_bodies();
  compute_accelerations();
  ps_.u = u_start_;
  predict_velocities(dt);
  scheme_->correct_velocity(dt);
  time_ = t0;
  ps_.r = r_start_;
  move_particles(dt, u_half_);
}

// The leapfrog (Stormer-Verlet) form of the projection step: the particles carry the velocity of
// the half step, the one that moves them, and the projection (3.4) constrains the velocity at r^n:
//   U^n       = P(r^n) [U^{n-1/2} + (dt/2) a(r^n)]     (divergence free at the particles'
//   positions) U^{n+1/2} = 2 U^n - U^{n-1/2} = U^{n-1/2} + dt a(r^n) - dt grad P^n / rho,
// then r~ = r^n + dt U^{n+1/2} (move) and the density correction (3.12). Why: with U^{n+1} =
// P(r^n) U* (eq. 4.2), each particle's velocity is turned along the curved path by an orthogonal
// projection, which shortens it (|P U|^2 = |U|^2 - |grad psi|^2, grad psi = dt grad P / rho): a
// loss of kinetic energy of dt |grad P|^2 / 2 per unit time, a numerical viscosity of order U^2 dt.
// The kick of the leapfrog, - dt grad P^n / rho about the mid velocity U^n, keeps |U| (the
// reflection of U^{n-1/2} + (dt/2) a in the constraint), and is second order in dt. The pressure
// is P^n, that of the half-step projection. Zone particles keep their zone velocity.
// With inlets or outlets the first step of a run is the half kick U^{1/2} = P(r^0)[U^0 + (dt/2) a]:
// there U^0 (a fluid at rest beside a prescribed inflow) is far from divergence free, and
// reflecting it would double the impulsive start's potential flow, a two-step mode of the size of
// the flow itself. In a closed domain the reflection starts from U^{-1/2} = U^0 (measured on the
// Rayleigh-Taylor case, the half kick raised the mixing fraction from 0.0075 to 0.0100).
template <int D>
void Solver<D>::leapfrog_kick(double dt) {
  u_start_ = ps_.u;  // U^{n-1/2}
  compute_accelerations();
  predict_velocities(0.5 * dt);
  scheme_->correct_velocity(0.5 * dt);  // ps_.u = U^n, ps_.p = P^n
  if (step_ == 0 && !open_.empty()) return;
  const std::size_t n = ps_.size();
  const bool open = !open_.empty();
#pragma omp parallel for schedule(static) if (n >= kStreamingThreshold)
  for (std::size_t a = 0; a < n; ++a)
    if (!open || !open_.in_zone(a)) ps_.u[a] = 2.0 * ps_.u[a] - u_start_[a];
}

template <int D>
void Solver<D>::regularise(double dt) {
  ExclusivePartTimer timer(timings_, StepPart::Shifting);
  std::vector<char> frozen;
  if (!open_.empty()) {
    frozen.resize(ps_.size());
    for (std::size_t a = 0; a < ps_.size(); ++a) frozen[a] = open_.in_zone(a) ? 1 : 0;
  }
  shift_particles(ps_, nb_, kernel_, params_, dt, frozen);
}

template <int D>
void Solver<D>::evaluate_state(double dt) {
  if (nb_.current())
    nb_.refresh_velocities(ps_);
  else
    nb_.build(ps_);
  const bool checks =
      checks_every_ > 0 && step_ % checks_every_ == 0 && !params_.continuity_density;
  compute_density(dt, checks);
  detect_free_surface();
  compute_pressure();
  update_bodies();
  compute_diagnostics();
  if (!checks) return;
  divergence_rms_ = divergence_rms_of(divergence_sum_);
  divergence_current_ = true;
  disorder_.swap(number_sum_);
  to_disorder(disorder_, lattice_number_density_);
  disorder_current_ = true;
}

// The free-surface particles of the state (derived, not checkpointed: a restart finds them again).
template <int D>
void Solver<D>::detect_free_surface() {
  if (!params_.free_surface) return;
  PartTimer timer(timings_, StepPart::Density);
  position_divergence_ = position_divergence(nb_, kernel_);
  ps_.free_surface = free_surface_flags<D>(position_divergence_);
}

template <int D>
void Solver<D>::update_bodies() {
  if (bodies_.empty()) return;
  nb_.list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Forces);
  bodies_.extrapolate(nb_, scheme_->sound_speed());
  bodies_.compute_forces(nb_);
}

template <int D>
void Solver<D>::check_bodies(long step, double time) {
  std::vector<std::size_t> deep;
  wall_reflections_ += bodies_.reflect(ps_, deep);
  if (deep.empty()) return;
  throw BlowUp("blow-up at step " + std::to_string(step) + ", t = " + std::to_string(time) + ": " +
                   std::to_string(deep.size()) +
                   " particle(s) entered a solid body deeper than h (first id " +
                   std::to_string(ps_.id[deep[0]]) + ")",
               step, time, "entered-body", deep);
}

template <int D>
void Solver<D>::compute_density(double dt, bool checks) {
  nb_.list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Density);
  const std::size_t n = ps_.size();
  if (params_.continuity_density) {
    // rho^{n+1} = rho^n + dt sum_b m_b U_ab . grad_a W_ab at r^{n+1}, U^{n+1} (symplectic Euler,
    // like the positions): a free surface truncates no sum here, so its particles keep rho0.
    if (dt > 0) integrate_density(dt);
    nb_.take_densities(ps_);
    return;
  }
  const bool nd = params_.number_density;
  sum_.assign(n, 0.0);
  const DensitySum<D> density{kernel_, nb_.m(), sum_, n, nd};
  if (checks) {  // as divergence_rms() and particle_disorder() sum them
    nb_.impermeable_velocities(ps_, checks_u_);
    number_sum_.assign(n, kernel_.value(0.0));
    divergence_sum_.assign(n, 0.0);
    nb_.for_each_pair(DensityAndChecksSum<D>{density,
                                             {kernel_, nb_.m(), number_sum_, n, true},
                                             {kernel_, checks_u_, nb_.m(), divergence_sum_, n}});
  } else {
    nb_.for_each_pair(density);
  }
  const double w0 = kernel_.value(0.0);
  for (std::size_t a = 0; a < n; ++a)
    ps_.rho[a] = nd ? ps_.m[a] * (sum_[a] + w0) : sum_[a] + ps_.m[a] * w0;
  nb_.take_densities(ps_);
}

// rho^{n+1} = rho^n + dt (sum_b m_b U_ab . grad_a W_ab + the density diffusion), at r^{n+1} and
// U^{n+1} (symplectic Euler, like the positions); the neighbourhood holds rho^n.
template <int D>
void Solver<D>::integrate_density(double dt) {
  const std::size_t n = ps_.size();
  std::vector<Vec<D>> u;
  nb_.impermeable_velocities(ps_, u);
  sum_.assign(n, 0.0);
  nb_.for_each_pair(ContinuitySum<D>{kernel_, u, nb_.m(), sum_, n});
  if (params_.density_diffusion > 0) {
    const double c = scheme_->sound_speed();
    std::vector<Vec<D>> anchor(nb_.r());
    for (std::size_t i = n; i < nb_.boundary_begin(); ++i) anchor[i] = nb_.r()[nb_.source(i)];
    const Vec<D> k = bounded_gravity(params_) * (params_.rho0 / (c * c));
    nb_.for_each_pair(DensityDiffusion<D>{kernel_, anchor, nb_.m(), nb_.rho(), k,
                                          2.0 * params_.density_diffusion * params_.h * c, sum_,
                                          n});
  }
  for (std::size_t a = 0; a < n; ++a) ps_.rho[a] += dt * sum_[a];
}

template <int D>
void Solver<D>::compute_pressure() {
  scheme_->pressure_from_density();
  // Incompressible schemes: p holds the pressure of the last projection (eq. 3.4).
  // wcsph under gravity: the mirrors' pressure must hold the wall row up (with the source's p it
  // lacks rho g dx, and the row sinks onto the wall); only with the continuity density so far.
  if (params_.continuity_density)
    nb_.take_pressures(ps_, bounded_gravity(params_), params_.free_surface);
  else
    nb_.take_pressures(ps_);
}

template <int D>
void Solver<D>::compute_diagnostics() {
  diag_ = sph::compute_diagnostics(ps_, params_, open_);
  mesh_rms_pending_ = scheme_->uses_mesh();
  divergence_current_ = false;
  disorder_current_ = false;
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
  if (const double c = scheme_->sound_speed(); c > 0) lim.sound = params_.sound_coefficient * h / c;
  return lim;
}

template <int D>
double Solver<D>::next_dt() const {
  return params_.dt > 0 ? params_.dt : limits().min();
}

template <int D>
void Solver<D>::reorder_by_cell() {
  CellList<D> cl;
  cl.build(ps_.r, nb_.cell_bounds(), kernel_.support());
  const auto& order = cl.order();  // stable within a cell
  bool sorted = true;
  for (std::size_t i = 0; i < order.size() && sorted; ++i)
    sorted = order[i] == static_cast<std::int32_t>(i);
  if (sorted) return;
  ps_.permute(order);
  nb_.build(ps_);
  update_bodies();
}

template <int D>
double Solver<D>::step_start_mesh_density_rms() const {
  // The midpoint rule's second projection starts from r^{n+1/2}: the first one's is the step's.
  if (params_.integrator == Integrator::Midpoint) return midpoint_start_rms_;
  return scheme_->step_start_mesh_density_rms();
}

template <int D>
void Solver<D>::check_density() {
  if (scheme_->uses_mesh()) check_density_rms(mesh_density_rms(), ps_, params_, step_, time_);
}

template <int D>
double Solver<D>::mesh_density_rms() const {
  // Once per state (a step computes it anyway for the state it starts from, with the projection's
  // divergence: step_start_mesh_density_rms). Needs the neighbourhood of the state.
  if (mesh_rms_pending_ && nb_.current()) {
    mesh_rms_ = scheme_->mesh_density_rms();
    mesh_rms_pending_ = false;
  }
  return mesh_rms_;
}

template <int D>
double Solver<D>::divergence_rms() const {
  // Computed only when asked for (a pair loop: diagnostics rows need it, the step does not), once
  // per state (compute_diagnostics marks a new state); after a failed step the last value stands.
  if (divergence_current_ || !nb_.current()) return divergence_rms_;
  nb_.list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Checks);
  // Velocity divergence of the current state: (1/rho_a) sum_b m_b U_ba . grad_a W_ab, with the
  // impermeable-wall velocities of the mirrors (see MeshCorrections::mesh_divergence).
  const std::size_t n = ps_.size();
  std::vector<double> div(n, 0.0);
  std::vector<Vec<D>> u;
  nb_.impermeable_velocities(ps_, u);
  nb_.for_each_pair(DivergenceSum<D>{kernel_, u, nb_.m(), div, n});
  divergence_rms_ = divergence_rms_of(div);
  divergence_current_ = true;
  return divergence_rms_;
}

template <int D>
double Solver<D>::divergence_rms_of(const std::vector<double>& div) const {
  const std::size_t n = ps_.size();
  double dsum = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const double da = div[a] / ps_.rho[a];
    dsum += da * da;
  }
  return std::sqrt(dsum / static_cast<double>(std::max<std::size_t>(n, 1)));
}

template <int D>
const std::vector<double>& Solver<D>::disorder() const {
  // As divergence_rms: once per state, and after a failed step the last values stand.
  if (disorder_current_ || !nb_.current()) return disorder_;
  nb_.list_pairs();  // timed as the neighbourhood
  PartTimer timer(timings_, StepPart::Checks);
  disorder_ = particle_disorder(nb_, kernel_, lattice_number_density_);
  disorder_current_ = true;
  return disorder_;
}

template <int D>
double Solver<D>::disorder_rms() const {
  const auto& d = disorder();
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t a = 0; a < d.size(); ++a) {
    if (!open_.empty() && open_.zone_of(ps_.r[a]) != Zone::Fluid) continue;
    // With a free surface, the particles whose kernel the surface truncates have a number density
    // below the lattice's that is no hole: left out.
    if (params_.free_surface && a < position_divergence_.size() &&
        position_divergence_[a] < kTruncatedDivergence * D)
      continue;
    sum += d[a] * d[a];
    ++count;
  }
  return count ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

template <int D>
ParticleView<D> Solver<D>::view() const {
  ParticleView<D> v = make_view(ps_, time_, step_, params_.domain);
  const auto& d = disorder();
  if (d.size() == ps_.size()) v.disorder = d;
  if (!params_.free_surface) v.free_surface = {};  // not written where there is no surface
  return v;
}

template <int D>
void Solver<D>::apply_projection(double dt) {
  if (!scheme_->uses_mesh())
    throw std::logic_error("apply_projection: not an incompressible scheme");
  if (!nb_.current()) nb_.build(ps_);
  if (!open_.empty()) open_.classify(ps_);
  scheme_->correct_velocity(dt);
  nb_.refresh_velocities(ps_);
  compute_diagnostics();
}

template <int D>
void Solver<D>::apply_density_correction() {
  if (!scheme_->uses_mesh())
    throw std::logic_error("apply_density_correction: not an incompressible scheme");
  if (!open_.empty()) open_.classify(ps_);
  scheme_->correct_positions();
  wall_reflections_ += reflect_at_walls(ps_, params_);
  nb_.build(ps_);
  compute_density(0.0);
  detect_free_surface();
  compute_pressure();
  compute_diagnostics();
}

template <int D>
int Solver<D>::poisson_factorisations() const {
  return scheme_->poisson_factorisations();
}

template <int D>
long Solver<D>::poisson_cg_iterations() const {
  return scheme_->poisson_cg_iterations();
}

template <int D>
double Solver<D>::mesh_divergence_rms() const {
  if (!scheme_->uses_mesh())
    throw std::logic_error("mesh_divergence_rms: not an incompressible scheme");
  if (!nb_.current()) nb_.build(ps_);
  return scheme_->mesh_divergence_rms();
}

template <int D>
std::vector<int> Solver<D>::neighbour_counts() const {
  if (!nb_.current()) nb_.build(ps_);
  const std::size_t n = ps_.size();
  std::vector<int> count(n, 0);
  nb_.for_each_pair([&](int a, int b, const Vec<D>&, double) {
    ++count[a];
    if (static_cast<std::size_t>(b) < n) ++count[b];
  });
  return count;
}

template <int D>
std::vector<Vec<D>> Solver<D>::interpolate_velocity(const std::vector<Vec<D>>& points) const {
  if (!nb_.current()) nb_.build(ps_);
  return nb_.interpolate_velocity(points);
}

template <int D>
Zone Solver<D>::zone_of(const Vec<D>& x) const {
  return open_.zone_of(x);
}

template <int D>
Solver<D>::Solver(const SolverParams<D>& params, SolverState<D> state)
    : Solver(params, std::move(state.particles), state.time, state.step) {
  restore_counters(state.last_dt, state.wall_reflections);
  try {
    scheme_->restore_carried_state(state.scheme_state);
  } catch (const std::invalid_argument& e) {
    throw StateMismatch(StateMismatch::Reason::SchemeState, e.what());
  }
  if (!has_open_boundaries()) return;
  if (!state.open_boundaries || state.open_boundaries->rng.empty())
    throw StateMismatch(StateMismatch::Reason::NoOpenBoundaryState,
                        "holds no inlet state (random-number state)");
  try {
    restore_open_boundary_state(*state.open_boundaries);
  } catch (const std::invalid_argument& e) {
    throw StateMismatch(StateMismatch::Reason::OpenBoundaryState, e.what());
  }
}

template <int D>
SolverState<D> Solver<D>::state() const {
  SolverState<D> s;
  s.particles = ps_;
  s.time = time_;
  s.step = step_;
  s.last_dt = last_dt_;
  s.wall_reflections = wall_reflections_;
  s.scheme_state = scheme_->carried_state();
  if (has_open_boundaries()) s.open_boundaries = open_boundary_state();
  return s;
}

template <int D>
OpenBoundaryState Solver<D>::open_boundary_state() const {
  return open_.state();
}

template <int D>
void Solver<D>::restore_open_boundary_state(const OpenBoundaryState& s) {
  open_.restore(s);
}

template class Solver<1>;
template class Solver<2>;
template class Solver<3>;

}  // namespace sph
