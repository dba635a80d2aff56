// A solid body given by a region, an indicator function of the points it holds (a case's
// region expression): its signed distance, sampled once at t = 0 in the body's frame, for the
// boundary particles, the cut cells of the auxiliary mesh, the penetration check and the frames.
//
// The method: the indicator is evaluated on a lattice of spacing s (dx / 4 in 1-D and 2-D, dx / 2
// in 3-D) over the sampled box; on every lattice edge whose ends differ the surface point is found
// by bisection of the indicator (to 1e-12 s, the point kept on the inside end). In 2-D the points
// on the edges of each lattice cell are joined into segments (marching squares) and the signed
// distance at the lattice nodes is the distance to that polyline, which is second order in s for
// a smooth surface (error ~ s^2 times the curvature); in 3-D it is the distance to the nearest
// surface point (first order, error up to about s); in 1-D exact. The sign is the indicator's.
// Between the nodes the distance is interpolated multilinearly (second order), and beyond `band`
// of the surface it is held at +-band (only the depth 2h below the surface is ever used).
#pragma once

#include "types.hpp"

#include <array>
#include <functional>
#include <vector>

namespace sph {

template <int D>
class RegionDistance {
 public:
  // Samples `inside` on a lattice of spacing `spacing` over `box`. band >= 2 spacing.
  RegionDistance(const std::function<bool(const Vec<D>&)>& inside, const Box<D>& box,
                 double spacing, double band);

  // The signed distance at x (negative inside), in the frame of the samples.
  double operator()(const Vec<D>& x) const;
  // Did any sample lie inside?
  bool empty() const { return empty_; }
  // The box of the inside samples and the surface points.
  const Box<D>& bounds() const { return bounds_; }
  // The mean of the inside samples (the centroid, to the sampling's accuracy).
  const Vec<D>& centroid() const { return centroid_; }
  // The largest depth below the surface of a sample, at most `band`.
  double depth() const { return depth_; }
  // 2-D: the closed outlines of the region (the polyline's loops), for the frames.
  const std::vector<std::vector<Vec<D>>>& outlines() const { return outlines_; }
  double spacing() const { return s_; }

 private:
  Vec<D> lo_;  // the lattice: lo_ + i s, i_k in [0, n_k)
  double s_ = 0, band_ = 0;
  std::array<long, D> n_{};
  std::vector<double> value_;  // the signed distance at the nodes
  bool empty_ = true;
  Box<D> bounds_;
  Vec<D> centroid_ = Vec<D>::Zero();
  double depth_ = 0;
  std::vector<std::vector<Vec<D>>> outlines_;
};

}  // namespace sph
