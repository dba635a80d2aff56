// Basic types shared by the whole numerical core: vectors, boxes, boundary kinds.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>

namespace sph {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

// An axis-aligned box [lo, hi] in D dimensions.
template <int D>
struct Box {
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Ones();
  Vec<D> extent() const { return hi - lo; }
  bool contains(const Vec<D>& x) const {
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  }
};

// What a side of the domain is (paper section 4.4).
enum class SideKind : std::uint8_t {
  NoSlip,    // mirror particles with U' = 2 U_w - U
  FreeSlip,  // mirror particles with the normal component reversed
  Periodic,  // ghost copies from the opposite side
  Inlet,     // open: particles created here (later issue)
  Outlet,    // open: particles removed here (later issue)
};

const char* to_string(SideKind k);

// One side of the domain: its kind and, for walls, the wall velocity U_w.
template <int D>
struct Side {
  SideKind kind = SideKind::NoSlip;
  Vec<D> velocity = Vec<D>::Zero();
};

// The 2D sides of a D-dimensional box: sides[axis][0] is the low side, [1] the high one.
template <int D>
using Sides = std::array<std::array<Side<D>, 2>, D>;

}  // namespace sph
