// Fixed, deterministic particle sets for the rendering tests and the frame benchmark.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "sim/particles.hpp"

namespace sph::render::testing {

// Deterministic jitter in [-0.5, 0.5) from an integer (splitmix64), identical on every platform.
inline double jitter(std::uint64_t k) {
  std::uint64_t z = k + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) / 9007199254740992.0 - 0.5;
}

// n x n particles on a slightly jittered lattice in the unit box, density 1, mass dx^2.
inline Particles<2> lattice(int n, double jitter_fraction = 0.15) {
  Particles<2> ps;
  const double dx = 1.0 / n;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const std::uint64_t k = static_cast<std::uint64_t>(j) * n + i;
      const Vec<2> r((i + 0.5 + jitter_fraction * jitter(2 * k)) * dx,
                     (j + 0.5 + jitter_fraction * jitter(2 * k + 1)) * dx);
      ps.push_back(r, Vec<2>::Zero(), dx * dx, 1.0, 0, static_cast<std::int64_t>(k));
    }
  }
  return ps;
}

// Couette-like shear: u = (y, 0) with a small wave, pressure and density varying with x.
inline Particles<2> shear_flow(int n = 40) {
  Particles<2> ps = lattice(n);
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const double x = ps.r[a].x(), y = ps.r[a].y();
    ps.u[a] = Vec<2>(y, 0.05 * std::sin(2.0 * std::numbers::pi * x));
    ps.p[a] = 0.5 - x;
    ps.rho[a] = 1.0 + 0.01 * std::cos(std::numbers::pi * x);
  }
  return ps;
}

// A Gaussian vortex at (0.5, 0.5), counter-clockwise, pressure low in the core.
inline Particles<2> vortex(int n = 50) {
  Particles<2> ps = lattice(n);
  const double r0 = 0.2;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const Vec<2> d = ps.r[a] - Vec<2>(0.5, 0.5);
    const double g = std::exp(-d.squaredNorm() / (r0 * r0));
    ps.u[a] = 4.0 * g * Vec<2>(-d.y(), d.x());
    ps.p[a] = -0.5 * g * g;
  }
  return ps;
}

// Two fluids (Rayleigh-Taylor-like): phase 1 (density 2) above a cosine interface, phase 0 below,
// with a cellular flow.
inline Particles<2> two_phases(int n = 48) {
  Particles<2> ps = lattice(n, 0.1);
  const double pi = std::numbers::pi;
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const double x = ps.r[a].x(), y = ps.r[a].y();
    const bool heavy = y > 0.5 + 0.08 * std::cos(2.0 * pi * x);
    ps.phase[a] = heavy ? 1 : 0;
    ps.rho[a] = heavy ? 2.0 : 1.0;
    ps.m[a] *= ps.rho[a];
    ps.u[a] = 0.2 * Vec<2>(std::sin(2.0 * pi * x) * std::cos(pi * y) * 0.5,
                           -std::cos(2.0 * pi * x) * std::sin(pi * y));
  }
  return ps;
}

// A cavity-like recirculation with zero velocity on the walls: psi = -A f(x) f(y) with
// f(s) = s^2 (1 - s)^2 (16^2 normalises the centre value to -A). u = dpsi/dy, v = -dpsi/dx.
inline double cavity_psi(double x, double y, double amplitude = 0.1) {
  const auto f = [](double s) { return s * s * (1 - s) * (1 - s); };
  return -amplitude * 256.0 * f(x) * f(y);
}
inline Particles<2> cavity_like(int n = 60, double amplitude = 0.1) {
  Particles<2> ps = lattice(n, 0.1);
  const auto f = [](double s) { return s * s * (1 - s) * (1 - s); };
  const auto df = [](double s) { return 2 * s * (1 - s) * (1 - 2 * s); };
  for (std::size_t a = 0; a < ps.size(); ++a) {
    const double x = ps.r[a].x(), y = ps.r[a].y();
    ps.u[a] = -amplitude * 256.0 * Vec<2>(f(x) * df(y), -df(x) * f(y));
  }
  return ps;
}

// A 4 x 1 channel (walls at y = 0 and 1) with an inlet zone left of x = 0 and an outlet zone right
// of x = 4, each `zone` wide: a plug u = 1 entering and developing into Poiseuille's parabola
// 6 y (1 - y) within about one height; the pressure falls along the channel.
inline Particles<2> channel(int across = 24, double zone = 0.08) {
  Particles<2> ps;
  const double dx = 1.0 / across;
  const int along = static_cast<int>(std::lround((4.0 + 2.0 * zone) / dx));
  for (int j = 0; j < across; ++j) {
    for (int i = 0; i < along; ++i) {
      const std::uint64_t k = static_cast<std::uint64_t>(j) * along + i;
      const double x = -zone + (i + 0.5 + 0.15 * jitter(2 * k)) * dx;
      const double y = (j + 0.5 + 0.15 * jitter(2 * k + 1)) * dx;
      const double w = x < 0.0 ? 0.0 : 1.0 - std::exp(-x / 0.4);
      const Vec<2> u((1.0 - w) + w * 6.0 * y * (1.0 - y), 0.0);
      ps.push_back(Vec<2>(x, y), u, dx * dx, 1.0, 0, static_cast<std::int64_t>(k));
      ps.p.back() = 1.2 * (4.0 - x);
    }
  }
  return ps;
}

}  // namespace sph::render::testing
