// The Shepard-normalised SPH interpolant at an arbitrary point (eq. 2.2 divided by the interpolant
// of one):
//   f(x) = sum_b V_b W(|x - r_b|) f_b / sum_b V_b W(|x - r_b|),   V_b = m_b / rho_b,
// over the points of a cell list within the kernel support of x. The one copy that the solver's
// velocity profiles, the outlets' extrapolation and the rendering's grid fields all use.
#pragma once

#include "cell_list.hpp"
#include "kernel.hpp"

#include <type_traits>
#include <vector>

namespace sph {

// The numerator sum_b V_b W f_b and the denominator sum_b V_b W of the interpolant; den is 0 when
// no point is within the support (the caller decides what such a point gets).
template <class T>
struct ShepardSum {
  T num;
  double den = 0.0;
};

// Accepts every point: the interpolant over all of them.
struct AllPoints {
  bool operator()(int) const { return true; }
};

// The sums at x over the points xs (binned in `cells`) that `use(b)` accepts, with V_b =
// volume(b) and f_b = field(b). Points are visited in the cell list's order, so the sums round the
// same way in every use.
template <int D, class Volume, class Field, class Use = AllPoints>
auto shepard_sum(const CellList<D>& cells, const std::vector<Vec<D>>& xs,
                 const CubicSpline<D>& kernel, const Vec<D>& x, Volume&& volume, Field&& field,
                 Use&& use = {}) {
  using T = std::decay_t<decltype(field(0))>;
  ShepardSum<T> s{};
  if constexpr (std::is_arithmetic_v<T>)
    s.num = 0.0;
  else
    s.num = T::Zero();
  cells.for_each_near(xs, x, kernel.support(), [&](int b, const Vec<D>&, double r) {
    if (!use(b)) return;
    const double vw = volume(b) * kernel.value(r);
    s.num += vw * field(b);
    s.den += vw;
  });
  return s;
}

}  // namespace sph
