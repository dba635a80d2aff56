// The right-hand side of the projection (3.4) next to the bodies, in the divergence theorem's form.
// The SPH divergence at a cell centre smooths the jump from the fluid's U* to the body's rigid
// velocity over the kernel support, and the part of that image inside the body (Solid cells, the
// solid part of cut cells) is lost: the inhomogeneous Neumann datum d psi/dn = (U* - u_b).n of the
// projection is then only partly applied, an O(h) error of the pressure at the surface. In the
// cells within the kernel's reach of a body the divergence is instead the net flux of U* - u_b
// through the open parts of the cell's faces over the cell's fluid volume (the cut-cell finite
// volume's own balance), U* at each open part's centre by a linear moving least-squares fit of the
// fluid particles (exact for a linear field, second order), u_b the body's rigid velocity.
#pragma once

#include "aux_mesh.hpp"
#include "bodies.hpp"
#include "kernel.hpp"
#include "mls.hpp"
#include "particles.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sph {

template <int D>
class BodyDivergence {
 public:
  // Replaces q at the Fluid cells within `reach` of a body (and off the box's sides) by the
  // open-face balance of U* = ps.u at the particles ps.r (fluid particles only).
  void apply(const AuxMesh<D>& mesh, const Particles<D>& ps, const Bodies<D>& bodies,
             const SolverParams<D>& params, const CubicSpline<D>& kernel, double t,
             std::vector<double>& q) {
    if constexpr (D != 2) {
      return;
    } else {
      const MeshGeometry<D>* g = mesh.geometry();
      if (!g || bodies.empty()) return;
      const double h2 = kernel.support(), dx = mesh.spacing(0), dy = mesh.spacing(1);
      if (g != geometry_) find_band(mesh, bodies, h2 + dx, h2);
      // The fluid particles in the cells near the band (the signed distance of a region body is
      // too dear to take at every particle), binned by cell in index order.
      bin_particles(mesh, ps);
      for (std::size_t k = 0; k < band_.size(); ++k) {
        double flux = 0.0;
        for (std::size_t f = face_start_[k]; f < face_start_[k + 1]; ++f) {
          const OpenFace& o = faces_[f];
          flux += o.weight *
                  (fit(mesh, ps, kernel, o.x, o.axis) - rigid(bodies, params, t, o.x)[o.axis]);
        }
        q[band_[k]] = flux / (g->volume_of(band_[k]) * dx * dy);
      }
    }
  }

 private:
  // The mesh cell holding x (clamped to the mesh).
  static std::size_t cell_of(const AuxMesh<D>& mesh, const Vec<D>& x) {
    std::array<int, D> ijk;
    for (int k = 0; k < D; ++k)
      ijk[k] =
          std::clamp(static_cast<int>(std::floor((x[k] - mesh.domain().lo[k]) / mesh.spacing(k))),
                     0, mesh.cells(k) - 1);
    return mesh.index(ijk);
  }
  // The particles of the near cells, by cell (counting sort: in index order within a cell).
  void bin_particles(const AuxMesh<D>& mesh, const Particles<D>& ps) {
    cell_.resize(ps.size());
    bin_start_.assign(mesh.size() + 1, 0);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      cell_[i] = cell_of(mesh, ps.r[i]);
      if (near_cell_[cell_[i]]) ++bin_start_[cell_[i] + 1];
    }
    for (std::size_t c = 0; c < mesh.size(); ++c) bin_start_[c + 1] += bin_start_[c];
    binned_.resize(bin_start_[mesh.size()]);
    std::vector<std::size_t> next(bin_start_.begin(), bin_start_.end() - 1);
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (near_cell_[cell_[i]]) binned_[next[cell_[i]]++] = i;
  }
  // The binned particles of the cells that the support about x reaches, in index order (the order
  // of a scan over all particles: the fit's sums round alike).
  void candidates(const AuxMesh<D>& mesh, const Vec<D>& x, double support) {
    std::array<int, D> lo, hi;
    for (int k = 0; k < D; ++k) {
      const double s = (x[k] - mesh.domain().lo[k]) / mesh.spacing(k);
      const double reach = support / mesh.spacing(k);
      lo[k] = std::clamp(static_cast<int>(std::floor(s - reach)), 0, mesh.cells(k) - 1);
      hi[k] = std::clamp(static_cast<int>(std::floor(s + reach)), 0, mesh.cells(k) - 1);
    }
    candidates_.clear();
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const std::size_t c = mesh.index({i, j});
        candidates_.insert(candidates_.end(), binned_.begin() + bin_start_[c],
                           binned_.begin() + bin_start_[c + 1]);
      }
    std::sort(candidates_.begin(), candidates_.end());
  }
  // Component a of U* at x: linear MLS over the nearby fluid particles within 2h (weights W V).
  double fit(const AuxMesh<D>& mesh, const Particles<D>& ps, const CubicSpline<D>& kernel,
             const Vec<D>& x, int a) {
    candidates(mesh, x, kernel.support());
    MlsMoments<D> m;
    const double s2 = kernel.support() * kernel.support();
    for (std::size_t i : candidates_) {
      const Vec<D> d = ps.r[i] - x;
      const double d2 = d.squaredNorm();
      if (d2 >= s2) continue;
      m.add(d, kernel.value(std::sqrt(d2)) * ps.m[i] / ps.rho[i], ps.u[i][a]);
    }
    return m.value_or_mean(1e-10);
  }
  // The rigid velocity of the body nearest to x.
  static Vec<D> rigid(const Bodies<D>& bodies, const SolverParams<D>& params, double t,
                      const Vec<D>& x) {
    std::size_t best = 0;
    double dmin = INFINITY;
    // (body_distance of a region body samples its expression: only where there is a choice)
    for (std::size_t b = 0; params.bodies.size() > 1 && b < params.bodies.size(); ++b) {
      const double d = body_distance(params.bodies[b], bodies.pose(b), x);
      if (d < dmin) {
        dmin = d;
        best = b;
      }
    }
    return rigid_velocity(params.bodies[best], bodies.pose(best), t, x);
  }

  // The band (Fluid cells within `reach` of a body, off the box's sides) and the cells within
  // `support` + 2 cells of it, for the geometry g (recomputed when the mesh's geometry changes).
  void find_band(const AuxMesh<D>& mesh, const Bodies<D>& bodies, double reach, double support) {
    const MeshGeometry<D>* g = mesh.geometry();
    geometry_ = g;
    band_.clear();
    faces_.clear();
    face_start_.assign(1, 0);
    near_cell_.assign(mesh.size(), 0);
    const int grow = static_cast<int>(std::ceil(support / mesh.spacing(0))) + 2;
    // Candidates: the cells within reach + 1 cell of a Solid or cut cell (a region body's sampled
    // distance is only meaningful near its surface).
    const int span = static_cast<int>(std::ceil(reach / mesh.spacing(0))) + 1;
    std::vector<std::uint8_t> candidate(mesh.size(), 0);
    for (std::size_t c = 0; c < mesh.size(); ++c) {
      if (g->kind_of(c) != CellKind::Solid && !(g->volume_of(c) < 1.0)) continue;
      const auto ijk = mesh.ijk(c);
      for (int i = std::max(0, ijk[0] - span); i <= std::min(mesh.cells(0) - 1, ijk[0] + span); ++i)
        for (int j = std::max(0, ijk[1] - span); j <= std::min(mesh.cells(1) - 1, ijk[1] + span);
             ++j)
          candidate[mesh.index({i, j})] = 1;
    }
    for (std::size_t c = 0; c < mesh.size(); ++c) {
      if (!candidate[c] || g->kind_of(c) != CellKind::Fluid ||
          !(bodies.distance(mesh.centre(c)) < reach))
        continue;
      const auto ijk = mesh.ijk(c);
      if (ijk[0] == 0 || ijk[1] == 0 || ijk[0] == mesh.cells(0) - 1 || ijk[1] == mesh.cells(1) - 1)
        continue;
      band_.push_back(c);
      add_faces(mesh, bodies, c);
      for (int i = std::max(0, ijk[0] - grow); i <= std::min(mesh.cells(0) - 1, ijk[0] + grow); ++i)
        for (int j = std::max(0, ijk[1] - grow); j <= std::min(mesh.cells(1) - 1, ijk[1] + grow);
             ++j)
          near_cell_[mesh.index({i, j})] = 1;
    }
  }

  // The open faces of band cell c: the signed open length (outward + 1), axis and the centre of
  // the open part (the signed distance linear along the face, as the apertures).
  void add_faces(const AuxMesh<D>& mesh, const Bodies<D>& bodies, std::size_t c) {
    const MeshGeometry<D>* g = mesh.geometry();
    const Vec<D> xc = mesh.centre(c);
    for (int a = 0; a < 2; ++a) {
      for (int side = 0; side < 2; ++side) {
        const std::size_t lo = side == 0 ? c - mesh.stride(a) : c;
        const std::size_t hi = lo + mesh.stride(a);
        if (g->kind_of(lo) == CellKind::Solid || g->kind_of(hi) == CellKind::Solid) continue;
        const double open = g->aperture_of(a, lo);
        if (open == 0.0) continue;
        const int b = 1 - a;
        const double len = mesh.spacing(b);
        Vec<D> f0 = xc, f1 = xc;
        f0[a] = f1[a] = xc[a] + (side == 0 ? -0.5 : 0.5) * mesh.spacing(a);
        f0[b] -= 0.5 * len;
        f1[b] += 0.5 * len;
        const double d0 = bodies.distance(f0), d1 = bodies.distance(f1);
        Vec<D> x = 0.5 * (f0 + f1);
        if (d0 >= 0 && d1 < 0) x = f0 + (0.5 * d0 / (d0 - d1)) * (f1 - f0);
        if (d0 < 0 && d1 >= 0) x = f1 + (0.5 * d1 / (d1 - d0)) * (f0 - f1);
        faces_.push_back({(side == 0 ? -1.0 : 1.0) * open * len, a, x});
      }
    }
    face_start_.push_back(faces_.size());
  }

  struct OpenFace {
    double weight;
    int axis;
    Vec<D> x;
  };
  std::vector<OpenFace> faces_;
  std::vector<std::size_t> face_start_;
  const MeshGeometry<D>* geometry_ = nullptr;
  std::vector<std::size_t> band_;
  // Per step: each particle's cell, the near cells' particles by cell (binned_ from
  // bin_start_[c]), and one fit's candidates.
  std::vector<std::size_t> cell_, bin_start_, binned_, candidates_;
  std::vector<std::uint8_t> near_cell_;
};

}  // namespace sph
