// The particle solver: one first-order Euler step of the paper's algorithm (section 4.1) for the
// weakly compressible scheme and the two incompressible ones.
#pragma once

#include "cell_list.hpp"
#include "kernel.hpp"
#include "mirror_particles.hpp"
#include "particles.hpp"
#include "scheme.hpp"
#include "step_timings.hpp"

#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph {

// One fluid of a multi-fluid scene (phase index = position in SolverParams::phases).
struct PhaseParams {
  double rho0 = 1.0;  // reference density
  double nu = 0.0;    // kinematic viscosity
};

template <int D>
struct SolverParams {
  Box<D> domain;
  Sides<D> sides;
  double h = 0.0;                   // smoothing length; kernel support 2h
  double rho0 = 1.0;                // reference density
  double nu = 0.0;                  // kinematic viscosity (0: inviscid)
  Vec<D> gravity = Vec<D>::Zero();  // body force per unit mass
  // Body force per unit mass at (x, t); when set it replaces `gravity` (which then only feeds the
  // time-step limit as an estimate of the force's magnitude).
  VectorField<D> body_force_field{};
  // The fluids by phase index; empty: one fluid with rho0 and nu. When given, rho0 and nu above
  // are those of phase 0.
  std::vector<PhaseParams> phases{};
  Scheme scheme = Scheme::Wcsph;
  Eos eos = Eos::Tait;
  double sound_speed = 0.0;  // wcsph only
  double tait_gamma = 7.0;
  double eta2_factor = 0.01;    // eta^2 = eta2_factor h^2 in Morris' viscosity (2.10)
  bool number_density = false;  // rho_a = m_a sum_b W_ab instead of eq. (2.7)

  double dt = 0.0;                // fixed time step; 0 picks it from the stability limits each step
  double velocity_scale = 0.0;    // expected |U|max (lid speed, ...), used by the CFL limit
  double cfl_coefficient = 0.25;  // dt <= 0.25 h / |U|max
  double viscous_coefficient = 0.125;  // dt <= 0.125 h^2 / nu
  double force_coefficient = 0.25;     // dt <= 0.25 (h / |g|)^(1/2)
  double sound_coefficient = 0.25;     // dt <= 0.25 h / c (wcsph)
  double max_speed = 0.0;              // a speed above this is a blow-up (0: automatic)
  // Incompressible schemes: a mesh density rms / rho0 above this is a collapse of the particle
  // distribution, stopped like a blow-up (0: no check).
  double max_density_rms = 0.0;

  double aux_spacing = 0.0;   // auxiliary mesh spacing (incompressible schemes)
  int projection_passes = 1;  // passes of the projection (3.4) per step (fixed-point iteration)
  bool refactor_density_matrix =
      false;                        // (3.12): refactor per step instead of PCG with fixed factor
  double poisson_tolerance = 1e-4;  // relative residual at which the PCG solves stop

  // Open boundaries (inlet and outlet sides, section 4.4).
  double spacing = 0.0;    // initial particle spacing dx: size of the particles created at an inlet
                           // (0: h / 1.3)
  std::uint64_t seed = 1;  // random positions of the particles created at an inlet

  // Every this many steps the particles are renumbered in cell order (a counting sort by cell), so
  // that neighbours sit together in memory; 0: never. The order of the arrays is not part of the
  // solution (ids identify particles), but results depend on it at round-off level.
  int reorder_every = 0;
};

// What a particle is, by where it is: in the fluid domain, or in the zone outside an inlet or an
// outlet side (section 4.4). Zone particles take part in the SPH sums but move with a prescribed
// (inlet) or extrapolated (outlet) velocity and are not corrected.
enum class Zone : std::uint8_t { Fluid, Inlet, Outlet };

// The state of the open boundaries that a restart needs besides the particles.
struct OpenBoundaryState {
  std::vector<double> slot_volume;  // per inlet slot: volume swept in since its last particle
  double mass_in = 0.0;             // mass that entered the fluid domain through inlets
  double mass_out = 0.0;            // mass that left it through outlets
  std::int64_t next_id = 0;         // id of the next particle created
  std::string rng;                  // std::mt19937_64 state (operator<<)
};

// The stability limits of the explicit step (DESIGN.md section 2); +inf where not applicable.
struct TimeStepLimits {
  double cfl = std::numeric_limits<double>::infinity();
  double viscous = std::numeric_limits<double>::infinity();
  double body_force = std::numeric_limits<double>::infinity();
  double sound = std::numeric_limits<double>::infinity();
  double min() const;
  const char* binding() const;  // "cfl", "viscous", "body-force" or "sound-speed"
};

struct Diagnostics {
  double kinetic_energy = 0.0;  // sum 1/2 m |U|^2
  double density_rms = 0.0;     // std. deviation of the particle densities / rho0
  double max_speed = 0.0;
  // (The mesh density rms of Fig. 4 is a mesh sum, not computed per step:
  // Solver::mesh_density_rms.)
};

// Thrown by Solver::step when the solution blows up. The particle state is that of the failed step.
class BlowUp : public std::runtime_error {
 public:
  BlowUp(const std::string& what, long step, double time, std::string check,
         std::vector<std::size_t> particles)
      : std::runtime_error(what),
        step(step),
        time(time),
        check(std::move(check)),
        particles(std::move(particles)) {}
  long step;
  double time;
  std::string check;  // "non-finite", "escaped", "runaway-speed", "density-collapse"
  std::vector<std::size_t> particles;  // offending particle indices
};

template <int D>
class IncompressibleCorrector;  // the auxiliary-mesh corrections (incompressible.hpp)

template <int D>
class Solver {
 public:
  Solver(const SolverParams<D>& params, Particles<D> initial, double time = 0.0, long step = 0);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Advances one time step of next_dt(), or of the given dt (the run loop shortens the last step
  // before an output instant). Throws BlowUp if a check fails.
  void step() { step(next_dt()); }
  void step(double dt);

  const SolverParams<D>& params() const { return params_; }
  const Particles<D>& particles() const { return ps_; }
  ParticleView<D> view() const { return make_view(ps_, time_, step_, params_.domain); }
  double time() const { return time_; }
  long step_count() const { return step_; }
  double last_dt() const { return last_dt_; }
  const Diagnostics& diagnostics() const { return diag_; }
  // The accelerations of the last force evaluation (eq. 2.9 with the body force), per particle.
  const std::vector<Vec<D>>& accelerations() const { return acc_; }
  // Standard deviation of the density at the auxiliary-mesh cell centres / rho0 (the paper's
  // Fig. 4) for the current state: a mesh sum, computed when asked for and kept for the state; 0
  // for wcsph. After a failed step the last value stands.
  double mesh_density_rms() const;
  // The mesh density rms (as in Diagnostics) of the state the last step started from, which its
  // projection summed anyway; 0 before the first step and for wcsph.
  double step_start_mesh_density_rms() const;
  // Throws the BlowUp of a density collapse if the current state's mesh density rms exceeds
  // stability.max_density_rms (each step checks the state it starts from; this checks the last).
  void check_density();
  // Wall-clock seconds spent so far in each part of the steps (and of the diagnostics).
  const StepTimings& timings() const { return timings_; }
  // RMS of the SPH velocity divergence at the particles, for the current state (computed on
  // demand).
  double divergence_rms();
  // The limits for the current state (|U|max from the particles or the velocity scale).
  TimeStepLimits limits() const;
  // The time step the next step() will take.
  double next_dt() const;
  const CubicSpline<D>& kernel() const { return kernel_; }
  // Particles reflected back into the domain after grazing a wall, since the start.
  long wall_reflections() const { return wall_reflections_; }
  // Restores the counters of a checkpointed run (the state itself comes with the particles).
  void restore_counters(double last_dt, long wall_reflections) {
    last_dt_ = last_dt;
    wall_reflections_ = wall_reflections;
  }
  // Open boundaries: does the scene have any, their state (for checkpoints) and its restoration.
  bool has_open_boundaries() const { return !open_sides_.empty(); }
  OpenBoundaryState open_boundary_state() const;
  void restore_open_boundary_state(const OpenBoundaryState& s);
  double mass_in() const { return mass_in_; }    // mass that entered through inlets so far
  double mass_out() const { return mass_out_; }  // mass that left through outlets so far
  Zone zone_of(const Vec<D>& x) const;
  // Reference density and kinematic viscosity of a phase.
  double phase_rho0(int phase) const {
    return params_.phases.empty() ? params_.rho0 : params_.phases[phase].rho0;
  }
  double phase_nu(int phase) const {
    return params_.phases.empty() ? params_.nu : params_.phases[phase].nu;
  }

  // The corrections applied once to the current state, outside a step (for tests and tools):
  // the divergence projection (3.4) of the velocities with time step dt, and the density
  // correction (3.12) of the positions. Incompressible schemes only.
  void apply_projection(double dt);
  void apply_density_correction();
  // RMS of the SPH velocity divergence at the auxiliary-mesh cell centres (incompressible schemes).
  double mesh_divergence_rms();
  // Numeric factorisations done so far by the Poisson solvers of the corrections (one per solver
  // and run when the factors are reused).
  int poisson_factorisations() const;
  // Conjugate-gradient iterations of the variable-coefficient Poisson solves so far.
  long poisson_cg_iterations() const;

  // Number of real-particle neighbours within the support, per particle (for `sph check`).
  std::vector<int> neighbour_counts();

  // SPH interpolant at arbitrary points with Shepard normalisation (eq. 2.2), mirrors included:
  // velocity at `points` from the current state (for centre-line profiles). Points without any
  // particle within the support get NaN.
  std::vector<Vec<D>> interpolate_velocity(const std::vector<Vec<D>>& points);

 private:
  // Ghosts and extended arrays at the current ps_.r (the cell list on first use). With
  // `positions_only`, only positions, masses and reference volumes: enough for the mesh sums.
  void build_neighbourhood(bool positions_only = false);
  // Runs f over the pairs of the current neighbourhood (CellList::for_each_pair's contract), from
  // the pair list, which is built on the first call per neighbourhood.
  template <class F>
  void for_each_pair(F&& f);
  void list_pairs();                // the pair list of the current neighbourhood, if not made yet
  const CellList<D>& cell_list();   // cells_, sorted for the current neighbourhood if not yet
  void refresh_ghost_velocities();  // ghost u from the real u
  // Reals' velocities followed by the ghosts' impermeable-wall velocities (for divergences).
  void impermeable_velocities(std::vector<Vec<D>>& out) const;
  void compute_density();
  void compute_pressure();
  void compute_accelerations();
  void wrap_periodic();
  void reflect_at_walls();
  void check_blow_up(double dt);
  void compute_diagnostics();
  // A density collapse: throws its BlowUp when the mesh density rms `rms` (of the current state)
  // is above stability.max_density_rms or not finite (no check when the limit is 0).
  void check_density_rms(double rms);
  // Open boundaries: classify the particles, set the zone velocities, and after the move count
  // the mass crossing the inlet and outlet faces, remove the particles beyond the zones and create
  // new ones in the inlet zones.
  void setup_open_boundaries(bool fresh_run);
  void classify_zones();
  // Incompressible single-fluid schemes: the part of a constant g along bounded axes, balanced by
  // the hydrostatic pressure rho0 g.(x - lo), which the output pressure includes (zero otherwise).
  Vec<D> bounded_gravity() const;
  void reorder_by_cell();
  int open_side_of(const Vec<D>& x) const;  // index in open_sides_ of the zone holding x, or -1
  void set_zone_velocities(bool inlets, bool outlets);
  void update_open_boundaries(double dt);
  void create_inlet_particles(std::size_t side_index, double dt);

  SolverParams<D> params_;
  CubicSpline<D> kernel_;
  Particles<D> ps_;
  double time_ = 0.0;
  long step_ = 0;
  double last_dt_ = 0.0;
  Diagnostics diag_;
  mutable double mesh_rms_ = 0.0;          // mesh_density_rms() ...
  mutable bool mesh_rms_pending_ = false;  // ... not yet computed for the current state
  StepTimings timings_;

  // Real particles followed by ghosts, for the SPH sums.
  GhostSet<D> ghosts_;
  std::vector<Vec<D>> ext_r_, ext_u_;
  std::vector<double> ext_m_, ext_rho_, ext_p_, ext_mu_;
  Box<D> cell_bounds_;
  CellList<D> cells_;
  std::uint64_t cells_version_ = 0;  // the neighbourhood_version_ cells_ was sorted at
  std::uint64_t pairs_version_ = 0;  // ... and its pair list made at
  bool neighbourhood_current_ = false;
  std::uint64_t neighbourhood_version_ = 0;  // counts build_neighbourhood() calls
  long wall_reflections_ = 0;
  TimeStepLimits step_limits_, initial_limits_;
  double divergence_rms_ = 0.0;
  bool divergence_current_ = false;  // divergence_rms_ belongs to the current state

  std::vector<Vec<D>> acc_;
  std::vector<double> div_, sum_;
  std::vector<Vec<D>> u_work_;

  // Multi-fluid scenes: reference volume m_b / rho0_phase(b) per extended particle.
  bool multiphase_ = false;
  std::vector<double> ext_v0_;

  struct OpenSide {
    int axis = 0, side = 0;
    bool inlet = false;
    double width = 0.0;  // zone thickness outside the face
    int phase = 0;
    // Inlet slots: a grid over the face (axes other than `axis`), one particle column each.
    std::array<int, D> slots{};
    Vec<D> slot_size = Vec<D>::Zero();
    std::size_t first_slot = 0, slot_count = 0;  // range in slot_volume_
    // The lower corner of slot j on the face (its coordinate along `axis` left zero).
    Vec<D> slot_corner(std::size_t j, const Box<D>& domain) const {
      Vec<D> x = Vec<D>::Zero();
      for (int b = 0; b < D; ++b) {
        if (b == axis) continue;
        const std::size_t ib = j % static_cast<std::size_t>(slots[b]);
        j /= static_cast<std::size_t>(slots[b]);
        x[b] = domain.lo[b] + static_cast<double>(ib) * slot_size[b];
      }
      return x;
    }
    double slot_area() const {
      double area = 1.0;
      for (int b = 0; b < D; ++b)
        if (b != axis) area *= slot_size[b];
      return area;
    }
  };
  std::vector<OpenSide> open_sides_;
  // Per particle at the start of the step: the open side whose zone holds it, -1 in the fluid.
  std::vector<std::int8_t> zone_;
  std::vector<char> keep_;  // update_open_boundaries: which particles stay
  std::vector<double> slot_volume_;
  double mass_in_ = 0.0, mass_out_ = 0.0;
  std::int64_t next_id_ = 0;
  std::mt19937_64 rng_;

  std::unique_ptr<IncompressibleCorrector<D>> corrector_;
  friend class IncompressibleCorrector<D>;
};

}  // namespace sph
