#include "analytic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sph::cases {

double couette_velocity(double y, double t, double L, double nu, double v0) {
  if (t <= 0) return y >= L ? v0 : 0.0;
  const double pi = std::numbers::pi;
  const double tau = nu * t / (L * L);
  if (tau < 0.05) {
    // Image series (paper eq. 5.1, written for the plate at y = L), fast at small times:
    // u/v0 = sum_k erfc((2kL + s) / (2 sqrt(nu t))) - erfc((2(k+1)L - s) / (2 sqrt(nu t))), s = L -
    // y.
    const double s = L - y, d = 2.0 * std::sqrt(nu * t);
    double u = 0;
    for (int k = 0; k < 50; ++k) {
      const double term = std::erfc((2 * k * L + s) / d) - std::erfc((2 * (k + 1) * L - s) / d);
      u += term;
      if (std::abs(term) < 1e-17 && k > 2) break;
    }
    return v0 * u;
  }
  // Fourier series: u = v0 y/L + sum_n (2 v0/(n pi)) (-1)^n sin(n pi y/L) exp(-nu n^2 pi^2 t/L^2).
  double u = v0 * y / L;
  for (int n = 1; n < 4000; ++n) {
    const double e = std::exp(-static_cast<double>(n) * n * pi * pi * tau);
    if (e < 1e-18) break;
    u += 2.0 * v0 / (n * pi) * ((n % 2) ? -1.0 : 1.0) * std::sin(n * pi * y / L) * e;
  }
  return u;
}

double poiseuille_velocity(double y, double t, double L, double nu, double f) {
  const double pi = std::numbers::pi;
  double u = f / (2.0 * nu) * y * (L - y);
  for (int n = 0; n < 4000; ++n) {
    const double k = 2.0 * n + 1.0;
    const double e = std::exp(-k * k * pi * pi * nu * t / (L * L));
    const double term =
        4.0 * f * L * L / (nu * pi * pi * pi * k * k * k) * std::sin(k * pi * y / L) * e;
    u -= term;
    if (e < 1e-18 || std::abs(term) < 1e-18 * std::abs(u)) break;
  }
  return u;
}

}  // namespace sph::cases

namespace sph::cases {

std::complex<double> erfcx(std::complex<double> z) {
  using C = std::complex<double>;
  const double sqrt_pi = std::sqrt(std::numbers::pi);
  if (z.real() < 0) return 2.0 * std::exp(z * z) - erfcx(-z);
  if (std::abs(z) < 2.5) {
    // erf z = 2/sqrt(pi) sum_n (-1)^n z^(2n+1) / (n! (2n+1)); the terms peak near n = |z|^2.
    C term = z, sum = z;
    const C z2 = z * z;
    for (int n = 1; n < 200; ++n) {
      term *= -z2 / static_cast<double>(n);
      const C add = term / static_cast<double>(2 * n + 1);
      sum += add;
      if (std::abs(add) < 1e-17 * std::abs(sum)) break;
    }
    return std::exp(z2) * (1.0 - 2.0 / sqrt_pi * sum);
  }
  // erfcx z = (1/sqrt(pi)) / (z + (1/2) / (z + 1 / (z + (3/2) / (z + ...)))), by the modified
  // Lentz method.
  const double tiny = 1e-300;
  C f = z, c = z, d = 0.0;
  for (int n = 1; n < 20000; ++n) {
    const double a = 0.5 * n;
    d = z + a * d;
    if (std::abs(d) < tiny) d = tiny;
    c = z + a / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const C delta = c * d;
    f *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return 1.0 / (sqrt_pi * f);
}

// Prosperetti's solution with beta = rho_l rho_u / (rho_l + rho_u)^2 and
// omega0^2 = g k (rho_l - rho_u) / (rho_l + rho_u) (negative for Rayleigh-Taylor):
//   a(t)/a0 = 4 (1 - 4 beta) nu^2 k^4 / (8 (1 - 4 beta) nu^2 k^4 + omega0^2) erfc((nu k^2 t)^1/2)
//           + sum_i z_i / Z_i omega0^2 / (z_i^2 - nu k^2) exp((z_i^2 - nu k^2) t) erfc(z_i t^1/2),
// Z_i = prod_{j != i} (z_j - z_i), z_i the roots of
//   z^4 - 4 beta (k^2 nu)^1/2 z^3 + 2 (1 - 6 beta) k^2 nu z^2 + 4 (1 - 3 beta) (k^2 nu)^3/2 z
//     + (1 - 4 beta) nu^2 k^4 + omega0^2 = 0.
ViscousInterfaceWave::ViscousInterfaceWave(double k, double nu, double rho_lower, double rho_upper,
                                           double g)
    : nk2_(nu * k * k),
      beta_(rho_lower * rho_upper / ((rho_lower + rho_upper) * (rho_lower + rho_upper))),
      omega0_sq_(g * k * (rho_lower - rho_upper) / (rho_lower + rho_upper)) {
  const double s = std::sqrt(nk2_);
  // The monic quartic's coefficients c0 + c1 z + c2 z^2 + c3 z^3 + z^4; roots by Durand-Kerner
  // iteration from the customary spread of starting points.
  const std::array<double, 4> c = {(1 - 4 * beta_) * nk2_ * nk2_ + omega0_sq_,
                                   4 * (1 - 3 * beta_) * nk2_ * s, 2 * (1 - 6 * beta_) * nk2_,
                                   -4 * beta_ * s};
  auto p = [&](std::complex<double> z) { return (((z + c[3]) * z + c[2]) * z + c[1]) * z + c[0]; };
  const double radius =
      1.0 + std::max({std::abs(c[0]), std::abs(c[1]), std::abs(c[2]), std::abs(c[3])});
  for (int i = 0; i < 4; ++i) z_[i] = radius * std::pow(std::complex<double>(0.4, 0.9), i);
  for (int it = 0; it < 2000; ++it) {
    double change = 0;
    for (int i = 0; i < 4; ++i) {
      std::complex<double> den = 1.0;
      for (int j = 0; j < 4; ++j)
        if (j != i) den *= z_[i] - z_[j];
      const auto dz = p(z_[i]) / den;
      z_[i] -= dz;
      change = std::max(change, std::abs(dz));
    }
    if (change < 1e-15 * radius) break;
  }
}

double ViscousInterfaceWave::amplitude_ratio(double t) const {
  const double tail_den = 8 * (1 - 4 * beta_) * nk2_ * nk2_ + omega0_sq_;
  double a = 4 * (1 - 4 * beta_) * nk2_ * nk2_ / tail_den * std::erfc(std::sqrt(nk2_ * t));
  std::complex<double> sum = 0.0;
  const double st = std::sqrt(t);
  for (int i = 0; i < 4; ++i) {
    std::complex<double> Z = 1.0;
    for (int j = 0; j < 4; ++j)
      if (j != i) Z *= z_[j] - z_[i];
    // exp((z^2 - nu k^2) t) erfc(z t^1/2) = exp(-nu k^2 t) erfcx(z t^1/2).
    sum +=
        z_[i] / Z * omega0_sq_ / (z_[i] * z_[i] - nk2_) * std::exp(-nk2_ * t) * erfcx(z_[i] * st);
  }
  return a + sum.real();
}

double ViscousInterfaceWave::normal_mode_rate() const {
  // Only a root with Re z < 0 is a mode: there erfc(z t^1/2) tends to 2; elsewhere it cancels the
  // exponential and the term decays like the viscous tail.
  double best = NAN;
  for (const auto& z : z_)
    if (z.real() < 0 && !((z * z - nk2_).real() <= best)) best = (z * z - nk2_).real();
  return best;
}

}  // namespace sph::cases
