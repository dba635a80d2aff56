// Basic types shared by the whole numerical core: vectors, boxes, boundary kinds.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace sph {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

// Below this many particles (or cells, or unknowns) a loop runs on one thread: the work would not
// pay for waking the others (on a busy machine it costs far more than it gains).
inline constexpr std::size_t kParallelThreshold = 4096;
// The same for loops of a few operations per element (copies, vector updates, dot products): they
// run on one thread up to this size, where waking a sleeping thread (OMP_WAIT_POLICY=PASSIVE,
// app/wait_policy.cpp) costs more than the loop.
inline constexpr std::size_t kStreamingThreshold = 65536;

// Whether the processor has AVX2, for the loops compiled for it and chosen at run time (x86-64
// with GCC or Clang; elsewhere false).
inline bool cpu_has_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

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
  Inlet,     // open: particles enter through an inlet zone with a prescribed velocity (4.4)
  Outlet,    // open: particles leave through an outlet zone and are removed (4.4)
};

const char* to_string(SideKind k);

// A vector field given at a point and a time (initial velocity, body force, inlet profile). The
// solver calls it from one thread at a time.
template <int D>
using VectorField = std::function<Vec<D>(const Vec<D>& x, double t)>;

// One side of the domain: its kind and, for walls, the wall velocity U_w.
template <int D>
struct Side {
  SideKind kind = SideKind::NoSlip;
  Vec<D> velocity = Vec<D>::Zero();
  // Inlet only: the velocity of the particles in the inlet zone at (x, t); empty: `velocity`.
  VectorField<D> profile{};
  double zone_width = 0.0;  // inlet and outlet zone thickness outside the domain (0: 2h)
  int phase = 0;            // inlet: phase of the particles created
};

// The 2D sides of a D-dimensional box: sides[axis][0] is the low side, [1] the high one.
template <int D>
using Sides = std::array<std::array<Side<D>, 2>, D>;

}  // namespace sph
