// The weakly compressible scheme (paper section 2): the pressure from the density by an equation of
// state, in the momentum equation (2.9); no correction on a mesh.
#pragma once

#include "particles.hpp"
#include "pressure_scheme.hpp"

namespace sph {

template <int D>
class EquationOfState : public PressureScheme<D> {
 public:
  explicit EquationOfState(const SchemeContext<D>& context) : c_(context) {}
  bool uses_mesh() const override { return false; }
  bool pressure_in_momentum() const override { return true; }
  double sound_speed() const override { return c_.params.sound_speed; }
  // Isothermal p = c^2 rho, or Tait p = (rho0 c^2 / gamma) ((rho / rho0)^gamma - 1) with each
  // particle's own rho0.
  void pressure_from_density() override;

 private:
  SchemeContext<D> c_;
};

// The densities of fluid at rest under a constant gravity along one axis, for a start of the
// continuity equation in equilibrium: Tait's inverse of the hydrostatic pressure,
//   rho_a = rho0 (1 + gamma p_a / (rho0 c^2))^(1/gamma),  p_a = rho0 |g| d_a,
// d_a the depth of particle a below the top of its column (the particles within dx / 2 across
// gravity; the top is the highest one's position plus dx / 2, where a lattice's surface sits).
// Throws std::invalid_argument unless gravity is along one axis and the equation is Tait's.
template <int D>
void set_hydrostatic_densities(Particles<D>& ps, const SolverParams<D>& params, double dx);

}  // namespace sph
