// The weakly compressible scheme (paper section 2): the pressure from the density by an equation of
// state, in the momentum equation (2.9); no correction on a mesh.
#pragma once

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

}  // namespace sph
