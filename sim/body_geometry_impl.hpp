// The template part of body_geometry.hpp.
#pragma once

#include "aux_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace sph {

namespace body_geometry_detail {

// The smallest open volume fraction of a Fluid cell (the fluid of smaller cut cells, at most 1 %
// of a cell at the surface, is left to the Solid side).
inline constexpr double kSliver = 1e-2;

// The open fraction of a segment whose end points have signed distances d0 and d1.

inline double open_fraction(double d0, double d1) {
  if (d0 >= 0 && d1 >= 0) return 1.0;
  if (d0 <= 0 && d1 <= 0) return 0.0;
  const double pos = std::max(d0, d1);
  return pos / (pos - std::min(d0, d1));
}

// The fluid area fraction of a unit square with corner distances d (counter-clockwise from the low
// corner): the polygon of the outside corners and the edges' crossings, by the shoelace formula.
inline double square_fraction(const std::array<double, 4>& d) {
  static constexpr double cx[4] = {0, 1, 1, 0}, cy[4] = {0, 0, 1, 1};
  double px[8], py[8];
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    if (d[i] >= 0) {
      px[n] = cx[i];
      py[n++] = cy[i];
    }
    if ((d[i] >= 0) != (d[j] >= 0)) {
      const double t = d[i] / (d[i] - d[j]);
      px[n] = cx[i] + t * (cx[j] - cx[i]);
      py[n++] = cy[i] + t * (cy[j] - cy[i]);
    }
  }
  double a = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    a += px[i] * py[j] - px[j] * py[i];
  }
  return std::clamp(0.5 * a, 0.0, 1.0);
}

}  // namespace body_geometry_detail

template <int D, class Distance>
MeshGeometry<D> solid_geometry(const AuxMesh<D>& mesh, const Distance& distance) {
  using namespace body_geometry_detail;
  MeshGeometry<D> g;
  const std::size_t n = mesh.size();
  g.kind.assign(n, CellKind::Fluid);
  g.volume.assign(n, 1.0);
  for (int k = 0; k < D; ++k) g.aperture[k].assign(n, 1.0);
  Vec<D> dx;
  for (int k = 0; k < D; ++k) dx[k] = mesh.spacing(k);
  for (std::size_t c = 0; c < n; ++c) {
    const Vec<D> lo = mesh.centre(c) - 0.5 * dx;
    if constexpr (D == 2) {
      const Vec<D> x0 = lo, x1 = lo + Vec<D>(dx[0], 0), x2 = lo + dx, x3 = lo + Vec<D>(0, dx[1]);
      const std::array<double, 4> d{distance(x0), distance(x1), distance(x2), distance(x3)};
      g.volume[c] = square_fraction(d);
      g.aperture[0][c] = open_fraction(d[1], d[2]);  // the high x face
      g.aperture[1][c] = open_fraction(d[3], d[2]);  // the high y face
    } else {
      // Sampled: 8^D points in the cell, 8^(D-1) on each high face.
      constexpr int s = 8;
      long inside = 0, total = 1;
      for (int k = 0; k < D; ++k) total *= s;
      std::array<long, D> face_open{};
      for (long i = 0; i < total; ++i) {
        long rem = i;
        Vec<D> f;
        for (int k = 0; k < D; ++k) {
          f[k] = (static_cast<double>(rem % s) + 0.5) / s;
          rem /= s;
        }
        if (distance(Vec<D>(lo + f.cwiseProduct(dx))) >= 0) ++inside;
        for (int k = 0; k < D; ++k) {
          if (f[k] > 1.0 / s) continue;  // one sample layer per face
          Vec<D> y = f;
          y[k] = 1.0;
          if (distance(Vec<D>(lo + y.cwiseProduct(dx))) >= 0) ++face_open[k];
        }
      }
      g.volume[c] = static_cast<double>(inside) / static_cast<double>(total);
      for (int k = 0; k < D; ++k)
        g.aperture[k][c] = static_cast<double>(face_open[k]) / static_cast<double>(total / s);
    }
    // A sliver (open fraction below kSliver) is Solid: its equation carries almost no weight and
    // its barely constrained value would still enter the interpolation to the particles with a
    // full corner's weight (the pressure on a circle then jumps with its radius by 1e-5 dx).
    if (!(g.volume[c] > kSliver)) {
      g.kind[c] = CellKind::Solid;
      g.volume[c] = 1.0;  // unused for a Solid cell; the range (0, 1] is kept
    }
  }
  return g;
}

}  // namespace sph
