// Open boundaries (paper section 4.4). An inlet side has a zone of thickness w outside its face,
// filled with particles that move with the prescribed velocity; they take part in the SPH sums (so
// the fluid next to the face sees full kernel support) and become fluid particles when they cross
// the face. New particles enter the zone at its upstream end: the face is divided into slots of
// about dx, each slot accumulates the volume u_n dt A_slot swept through it, and whenever that
// reaches a particle's volume dx^D a particle is created at a random position across the slot, as
// far downstream as the excess volume says. An outlet side has a zone too: fluid particles that
// cross the face move on with the velocity extrapolated from the fluid just inside (zero normal
// gradient) and are removed at the end of the zone. The auxiliary mesh takes an inlet face as a
// wall (the velocity is given: zero normal derivative of the pressure) and an outlet face as the
// reference pressure (zero Dirichlet).
#pragma once

#include "kernel.hpp"
#include "neighbourhood.hpp"
#include "params.hpp"
#include "particles.hpp"

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace sph {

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

// One inlet or outlet side and its zone.
template <int D>
struct OpenSide {
  int axis = 0, side = 0;
  bool inlet = false;
  double width = 0.0;  // zone thickness outside the face
  int phase = 0;
  // Inlet slots: a grid over the face (axes other than `axis`), one particle column each.
  std::array<int, D> slots{};
  Vec<D> slot_size = Vec<D>::Zero();
  std::size_t first_slot = 0, slot_count = 0;  // range in the slot volumes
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

template <int D>
class OpenBoundaries {
 public:
  OpenBoundaries(const SolverParams<D>& params, const CubicSpline<D>& kernel)
      : params_(params), kernel_(kernel) {}

  // The inlet and outlet sides of the scene; a fresh run (not a restart) also fills their zones
  // with particles.
  void setup(Particles<D>& ps, double time, bool fresh_run);
  bool empty() const { return sides_.empty(); }
  const std::vector<OpenSide<D>>& sides() const { return sides_; }
  // `bounds` extended by the zones beyond the open faces.
  Box<D> extend(Box<D> bounds) const;

  int side_of(const Vec<D>& x) const;  // index in sides() of the zone holding x, or -1
  Zone zone_of(const Vec<D>& x) const;
  // The zones of the particles at the start of the step (classify), and whether particle a was in
  // one.
  void classify(const Particles<D>& ps);
  bool in_zone(std::size_t a) const { return zone_[a] >= 0; }

  // The velocities of the zone particles: prescribed at inlets, and at outlets the Shepard
  // interpolant of the fluid's velocity at the point h inside the face (zone particles excluded).
  // Refreshes the ghosts' velocities when any changed.
  void set_zone_velocities(Particles<D>& ps, Neighbourhood<D>& nb, double time, bool inlets,
                           bool outlets);
  // After the move to t^{n+1} = time: counts the mass crossing the faces, removes the particles
  // beyond the zones and creates new ones at the inlets.
  void update(Particles<D>& ps, double dt, double time);

  double mass_in() const { return mass_in_; }
  double mass_out() const { return mass_out_; }
  OpenBoundaryState state() const;
  void restore(const OpenBoundaryState& s);

 private:
  void create_inlet_particles(Particles<D>& ps, std::size_t side_index, double dt, double time);
  void fill_zones(Particles<D>& ps, double time);
  double spacing() const { return params_.spacing > 0 ? params_.spacing : params_.h / 1.3; }

  const SolverParams<D>& params_;
  const CubicSpline<D>& kernel_;
  std::vector<OpenSide<D>> sides_;
  // Per particle at the start of the step: the open side whose zone holds it, -1 in the fluid.
  std::vector<std::int8_t> zone_;
  std::vector<char> keep_;  // update: which particles stay
  std::vector<double> slot_volume_;
  double mass_in_ = 0.0, mass_out_ = 0.0;
  std::int64_t next_id_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace sph
