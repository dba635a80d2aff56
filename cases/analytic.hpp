// Analytic solutions of the paper's section 5.3 (Morris, Fox & Zhu 1997), plates at y = 0 and y =
// L. See cases/reference/README.md; the paper's eq. (5.2) has the sign of the steady part
// reversed.
#pragma once

#include <array>
#include <complex>

namespace sph::cases {

// Start-up Couette flow: the plate y = L moves at v0 from t = 0, the fluid starts at rest.
double couette_velocity(double y, double t, double L, double nu, double v0);
// Start-up Poiseuille flow: body force f along +x from t = 0, both plates at rest.
double poiseuille_velocity(double y, double t, double L, double nu, double f);

}  // namespace sph::cases

namespace sph::cases {

// exp(z^2) erfc(z) for complex z (the scaled complementary error function), to about 1e-13:
// the power series of erf for |z| < 2.5, Laplace's continued fraction beyond (Re z >= 0), and
// erfcx(z) = 2 exp(z^2) - erfcx(-z) for Re z < 0.
std::complex<double> erfcx(std::complex<double> z);

// The linear initial-value problem of a sinusoidal disturbance a0 cos(k x) of the interface between
// two viscous fluids of equal kinematic viscosity nu, released from rest in gravity g (no surface
// tension), rho_lower below, rho_upper above: Prosperetti (1981, Phys. Fluids 24, 1217).
// Heavy above light is the Rayleigh-Taylor instability. The solution is a sum over the four roots
// z_i of a quartic of terms exp((z_i^2 - nu k^2) t) erfc(z_i t^1/2) plus a viscous tail; at early
// times the flow is still irrotational and grows as the inviscid cosh, the vorticity diffusing from
// the interface slows it to the normal mode's rate.
class ViscousInterfaceWave {
 public:
  ViscousInterfaceWave(double k, double nu, double rho_lower, double rho_upper, double g);
  // a(t) / a0.
  double amplitude_ratio(double t) const;
  // The exponential rate of the normal mode (growth if positive): the largest Re (z_i^2 - nu k^2)
  // over the roots with Re z_i < 0 (NaN if there is none).
  double normal_mode_rate() const;

 private:
  double nk2_ = 0, beta_ = 0, omega0_sq_ = 0;
  std::array<std::complex<double>, 4> z_{};
};

}  // namespace sph::cases
