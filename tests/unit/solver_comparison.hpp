// Helpers of the linear solvers' tests: a reproducible random right-hand side and the largest
// difference of two solutions relative to the reference's largest entry.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace sph::testing {

inline std::vector<double> random_values(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

inline double relative_difference(const std::vector<double>& a,
                                  const std::vector<double>& reference) {
  double d = 0.0, s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d = std::max(d, std::abs(a[i] - reference[i]));
    s = std::max(s, std::abs(reference[i]));
  }
  return d / s;
}

}  // namespace sph::testing
