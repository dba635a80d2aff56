#include "analytic.hpp"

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
