// The pair interactions of the SPH sums, each a small evaluator run by the one symmetric pair loop
// (CellList::for_each_pair). Index a is always a real particle; b may be a ghost (mirror or
// periodic copy), in which case only a accumulates. Arrays are indexed over reals followed by
// ghosts.
#pragma once

#include "kernel.hpp"

#include <vector>

namespace sph {

// Density by summation, eq. (2.7): rho_a = sum_b m_b W_ab (the self term m_a W(0) is added
// separately). With `number_density`, rho_a = m_a sum_b W_ab instead (keeps a density jump sharp
// between two fluids, Hu & Adams 2006).
template <int D>
struct DensitySum {
  const CubicSpline<D>& w;
  const std::vector<double>& m;
  std::vector<double>& sum;  // accumulates sum_b m_b W_ab, or sum_b W_ab for number density
  std::size_t n_real;
  bool number_density;

  void operator()(int a, int b, const Vec<D>&, double r) const { (*this)(a, b, r); }
  void operator()(int a, int b, double r) const {
    const double wab = w.value(r);
    sum[a] += number_density ? wab : m[b] * wab;
    if (static_cast<std::size_t>(b) < n_real) sum[b] += number_density ? wab : m[a] * wab;
  }
};

// The momentum equation's pair terms, eqs. (2.9)-(2.10):
//   dU_a/dt = g - sum_b [ m_b (P_a/rho_a^2 + P_b/rho_b^2) grad_a W_ab - Pi_ab ],
//   Pi_ab = m_b (mu_a + mu_b) (r_ab . grad_a W_ab) / (rho_a rho_b (r_ab^2 + eta^2)) U_ab  (Morris).
template <int D>
struct MomentumSum {
  const CubicSpline<D>& w;
  const std::vector<Vec<D>>& u;
  const std::vector<double>& m;
  const std::vector<double>& rho;
  const std::vector<double>& p;
  const std::vector<double>& mu;  // dynamic viscosity per particle
  std::vector<Vec<D>>& acc;
  std::size_t n_real;
  double eta2;
  bool with_pressure;

  void operator()(int a, int b, const Vec<D>& rab, double r) const {
    Vec<D> term = viscous(a, b, r);
    if (with_pressure)
      term -= (p[a] / (rho[a] * rho[a]) + p[b] / (rho[b] * rho[b])) * w.gradient(rab, r);
    add(a, b, term);
  }

  // Morris's term per unit mass of the partner, (mu_a + mu_b) (r_ab . grad_a W_ab) U_ab /
  // (rho_a rho_b (r_ab^2 + eta^2)), with r_ab . grad_a W_ab = r dW/dr: no gradient vector needed
  // (one division per pair instead of two).
  Vec<D> viscous(int a, int b, double r) const {
    const Vec<D> uab = u[a] - u[b];
    return ((mu[a] + mu[b]) * (r * w.derivative(r)) / (rho[a] * rho[b] * (r * r + eta2))) * uab;
  }
  // acc_a += m_b * term, acc_b -= m_a * term (F_ab = -F_ba).
  void add(int a, int b, const Vec<D>& term) const {
    acc[a] += m[b] * term;
    if (static_cast<std::size_t>(b) < n_real) acc[b] -= m[a] * term;
  }
};

// The momentum equation's pair terms without the pressure term (the incompressible schemes: the
// projection carries the pressure): called without the separation vector, which the pair list's
// replay then need not load (CellList::for_each_listed_pair).
template <int D>
struct ViscousSum {
  MomentumSum<D> sum;
  void operator()(int a, int b, double r) const { sum.add(a, b, sum.viscous(a, b, r)); }
};

}  // namespace sph
