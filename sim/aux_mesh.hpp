// The auxiliary mesh of the paper (sections 3, 4.1, 5.2): a cell-centred Cartesian mesh covering
// the domain, on which the two pressure-correction Poisson problems are solved,
//   (3.4)   div( (1/rho) grad dP1 ) = (1/dt) div U*
//   (3.12)  (1/rho0) div( (rho^n/rho0) grad dP2 ) = (2/dt^2) (1 - rho~/rho0)
// Walls and inlets: zero normal derivative (homogeneous Neumann); periodic sides: periodic;
// outlets: zero value on the face (homogeneous Dirichlet, the outlet's reference pressure).
#pragma once

#include "separable_poisson.hpp"
#include "types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace sph {

// What a cell of the auxiliary mesh holds where the fluid does not fill the box: fluid (an
// unknown of the pressure problems), solid (inside a body: no flux through its faces) or empty
// (outside a free surface: the atmosphere, pressure correction zero).
enum class CellKind : std::uint8_t { Fluid, Solid, Empty };

// The fluid's geometry on the mesh, for bodies and free surfaces. Every vector may be left empty,
// meaning all cells Fluid, all apertures 1, all volume fractions 1.
template <int D>
struct MeshGeometry {
  std::vector<CellKind> kind;  // per cell
  // Per cell and axis: the open fraction, in [0, 1], of the face between cell c and
  // c + stride(axis) (the cell's high face; on a periodic axis the last cell's high face is the
  // face to the first cell). The face-area fractions of cut-cell finite volumes.
  std::array<std::vector<double>, D> aperture;
  std::vector<double> volume;  // per cell: the fluid fraction of its volume, in (0, 1]

  CellKind kind_of(std::size_t c) const { return kind.empty() ? CellKind::Fluid : kind[c]; }
  double aperture_of(int axis, std::size_t c) const {
    return aperture[axis].empty() ? 1.0 : aperture[axis][c];
  }
  double volume_of(std::size_t c) const { return volume.empty() ? 1.0 : volume[c]; }
};

template <int D>
class AuxMesh {
 public:
  // Cells per axis = max(1, round(extent / target_spacing)); the actual spacing fills the box
  // exactly.
  AuxMesh(const Box<D>& domain, double target_spacing, const std::array<bool, D>& periodic);
  // Same, with homogeneous Dirichlet faces: dirichlet[axis][0] the low side, [1] the high one (not
  // on a periodic axis).
  AuxMesh(const Box<D>& domain, double target_spacing, const std::array<bool, D>& periodic,
          const std::array<std::array<bool, 2>, D>& dirichlet);

  const Box<D>& domain() const { return domain_; }
  int cells(int axis) const { return n_[axis]; }
  double spacing(int axis) const { return dx_[axis]; }
  bool periodic(int axis) const { return periodic_[axis]; }
  bool dirichlet(int axis, int side) const { return dirichlet_[axis][side]; }
  bool has_dirichlet() const;
  std::size_t size() const { return size_; }
  double cell_volume() const;

  std::size_t index(const std::array<int, D>& ijk) const;  // x fastest
  std::array<int, D> ijk(std::size_t index) const;
  Vec<D> centre(std::size_t index) const;

  // Value of a cell field at a point: multilinear interpolation between cell centres; beyond the
  // outermost centres next to a wall the field is continued with zero normal derivative, across a
  // periodic side periodically, and towards a Dirichlet face linearly to zero on the face (zero
  // beyond it).
  double interpolate(std::span<const double> field, const Vec<D>& x) const;
  // Value of a cell field at a point by a linear least-squares fit (sim/mls.hpp) of the values at
  // the centres of the cells within reach + 1/2 cells of the point, except the Solid and the
  // cut ones (the full cells of a geometry), weighted by
  // the cubic spline of support (reach + 1/2) cells: exact for a linear field, so second order next
  // to a body, where interpolate() continues the field constantly into the Solid cells (first order
  // where its normal derivative is not zero: the pressure's at a no-slip surface). Periodic sides
  // are not wrapped. NaN without a fit (fewer than D + 1 cells).
  double fitted_value(std::span<const double> field, const Vec<D>& x, int reach = 2) const;
  // Gradient of a cell field at a point, second order in the interior, with the zero normal
  // derivative at walls and periodic continuation at periodic sides.
  // It interpolates the face-normal differences (phi_{i+1} - phi_i) / dx of each axis linearly
  // between the faces along that axis and multilinearly between cell centres across it; a wall face
  // carries exactly zero, a Dirichlet face the one-sided difference to the zero face value. It is
  // the gradient whose discrete divergence is the solver's Laplacian.
  Vec<D> gradient(std::span<const double> field, const Vec<D>& x) const;
  // The same for the flux beta grad phi: each face difference times the face coefficient (the
  // harmonic mean of its two cells' beta, as in PoissonSolver), then interpolated. Where beta
  // jumps (two fluids, beta = rho_ref / rho) the flux is continuous and the gradient is not, so
  // the flux is what interpolates without smearing the jump into the particles nearby.
  // With `value`, also interpolate(field, x) there (its brackets are the flux's across-axis ones).
  Vec<D> flux(std::span<const double> field, std::span<const double> beta, const Vec<D>& x,
              double* value = nullptr) const;
  // flux() of one field at many points without a geometry: the face differences (times the face
  // coefficients) once per field, then per point only their interpolation, with the same
  // operations in the same order as flux(), so the same bits. Faces of axis a along axis b are
  // face_stride(a, b) apart (x fastest; n_a + 1 faces along a).
  struct FaceDifferences {
    std::array<std::vector<double>, D> g;  // per axis: the face-normal difference of each face
  };
  void face_differences(std::span<const double> field, std::span<const double> beta,
                        FaceDifferences& out) const;
  Vec<D> flux(const FaceDifferences& faces, std::span<const double> field, const Vec<D>& x,
              double* value = nullptr) const;
  std::size_t face_stride(int axis, int along) const { return face_stride_[axis][along]; }

  // Index distance between neighbouring cells along an axis (1 for x).
  std::size_t stride(int axis) const { return stride_[axis]; }

  // Bodies and free surfaces (MeshGeometry): from then on interpolate() takes values from the
  // Fluid and Empty cells only (a Solid corner's weight is dropped and the others renormalised),
  // and flux()/gradient() take a closed face (aperture 0, or touching a Solid cell) as a wall
  // face, with zero normal difference; where both faces along the component's axis of a row of
  // the bracket are closed (the row lies in a body), that row is dropped and the others
  // renormalised. Checks the sizes and ranges (std::invalid_argument).
  void set_geometry(const MeshGeometry<D>& geometry);
  const MeshGeometry<D>* geometry() const { return geometry_.get(); }

 private:
  // Cell-centre bracket of coordinate xa on an axis: the two cell indices and their weights w0, w1
  // (mirror continuation at walls, wrap at periodic sides, linear decay to zero at a Dirichlet
  // face, where w0 + w1 < 1).
  void centre_bracket(int axis, double xa, int& i0, int& i1, double& w0, double& w1) const;
  // Face bracket: faces k0 and k0 + 1 (face k at lo + k dx, 0 <= k <= n) and the weight of k0 + 1.
  void face_bracket(int axis, double xa, int& k0, double& t) const;
  // The centre brackets of every axis: cell offsets (index times stride) and weights.
  void centre_brackets(const Vec<D>& x, std::array<std::array<std::size_t, 2>, D>& off,
                       std::array<std::array<double, 2>, D>& wt) const;
  // Calls f(w, id) for the 2^D corners of the centre brackets: the corner's weight and cell.
  template <class F>
  static void for_each_corner(const std::array<std::array<std::size_t, 2>, D>& off,
                              const std::array<std::array<double, 2>, D>& wt, F&& f);
  // The harmonic mean of two cells' beta: a face's coefficient (as in PoissonSolver).
  static double harmonic(double a, double b) { return 2.0 * a * b / (a + b); }
  // Without a geometry: face k's difference along axis a in the row of cells from `base` (times
  // the faces' beta if given). An inner face (or any on a periodic axis, face n being face 0) the
  // difference of its two cells, a Dirichlet face the one-sided difference to the zero face value,
  // a wall face zero.
  double face_difference(int a, std::size_t base, int k, std::span<const double> field,
                         std::span<const double> beta) const;
  // interpolate() from the centre brackets of every axis (cell offsets and weights).
  double interpolate(std::span<const double> field,
                     const std::array<std::array<std::size_t, 2>, D>& off,
                     const std::array<std::array<double, 2>, D>& wt) const;

  Box<D> domain_;
  std::array<int, D> n_{};
  std::array<double, D> dx_{}, inv_dx_{};
  std::array<bool, D> periodic_{};
  std::array<std::array<bool, 2>, D> dirichlet_{};
  std::array<std::size_t, D> stride_{};
  std::array<std::array<std::size_t, D>, D> face_stride_{};  // see face_stride()
  std::size_t size_ = 0;
  std::shared_ptr<const MeshGeometry<D>> geometry_;  // null: the fluid fills the box

  // flux() and interpolate() with a geometry (kept apart so the filled box's loops stay as they
  // are).
  Vec<D> flux_in_geometry(std::span<const double> field, std::span<const double> beta,
                          const Vec<D>& x, double* value) const;
  double interpolate_in_geometry(std::span<const double> field,
                                 const std::array<std::array<std::size_t, 2>, D>& off,
                                 const std::array<std::array<double, 2>, D>& wt) const;
  // Is the face between cells lo and hi = lo + stride(axis) (or the periodic wrap) closed?
  bool face_closed(int axis, std::size_t lo, std::size_t hi) const;
};

// The axes of a mesh as SeparablePoisson takes them (2-D, 3-D).
template <int D>
typename SeparablePoisson<D>::Axes separable_axes(const AuxMesh<D>& mesh);

// Solves div(beta grad phi) = q on an AuxMesh with second-order finite volumes (5-point stencil in
// 2-D), beta given per cell and averaged to faces harmonically. The Neumann / periodic problem is
// singular: the mean of q is removed (compatibility condition, integral of q = 0) and the constant
// is fixed by making the mean of phi zero. With a Dirichlet face the problem is regular and solved
// as it is. SuiteSparse CHOLMOD does the factorisations.
template <int D>
class PoissonSolver {
 public:
  enum class VariableStrategy {
    Refactor,          // reuse the symbolic analysis, refactor numerically when beta changes
    PreconditionedCG,  // keep the constant-coefficient factor and use it to precondition CG
  };

  // How CHOLMOD factors. Auto = CHOLMOD's own choice. The one-argument constructor uses Simplicial
  // with METIS (AMD in 1-D), the fastest on 2-D meshes (bench/results/history-sim.md).
  enum class Factorisation { Auto, Simplicial, Supernodal };
  enum class Ordering { Auto, Amd, Metis, NestedDissection };

  explicit PoissonSolver(const AuxMesh<D>& mesh);
  PoissonSolver(const AuxMesh<D>& mesh, Factorisation factorisation, Ordering ordering);
  ~PoissonSolver();
  PoissonSolver(const PoissonSolver&) = delete;
  PoissonSolver& operator=(const PoissonSolver&) = delete;

  // Constant coefficient: the matrix is assembled and factored once; later calls with the same beta
  // do nothing.
  void set_constant_coefficient(double beta);
  // Variable coefficient per cell (size() values).
  void set_coefficient(std::span<const double> beta, VariableStrategy strategy);

  // Bodies and free surfaces: unknowns only in the Fluid cells; Solid and Empty cells hold phi = 0.
  // A face between two Fluid cells carries aperture x beta_f x (phi_b - phi_a) / dx^2; a face of
  // aperture 0 or touching a Solid cell carries no flux (zero normal derivative, as a wall); a
  // face between a Fluid and an Empty cell has phi = 0 at the Empty cell's centre (Dirichlet,
  // first order in the position of the surface). A Fluid cell's equation is weighted by its volume
  // fraction (cut cells: sum_f aperture_f F_f = volume_c q_c V). A connected fluid region that
  // touches neither an Empty cell nor a Dirichlet face is singular: the volume-weighted mean of q
  // over it is removed, and that of phi set to zero, region by region. The first call redoes the
  // symbolic analysis on the whole mesh (once); later calls (moving bodies, free surfaces) only
  // refactor numerically. Throws std::invalid_argument on wrong sizes or ranges.
  void set_geometry(const MeshGeometry<D>& geometry);

  // Solves for phi (size() values). Removes the mean of q first.
  void solve(std::span<const double> q, std::span<double> phi);

  // Counters, so tests can prove that factors are reused.
  int symbolic_analyses() const;
  int numeric_factorisations() const;
  int last_iterations() const;   // CG iterations of the last solve (0 for a direct solve)
  double last_residual() const;  // relative residual of the last solve
  // Nonzeros of the Cholesky factor (0 before the first factorisation); is it supernodal?
  double factor_nonzeros() const;
  bool factor_is_supernodal() const;
  // PCG stopping tolerance on the relative residual (default 1e-10) and iteration cap.
  void set_cg_tolerance(double relative_tolerance, int max_iterations = 500);

  // The filled box (no geometry; 2-D and 3-D) with a constant coefficient: its solves, and the
  // preconditioner of PreconditionedCG, by the separable eigen-decomposition of the operator
  // (separable_poisson.hpp) instead of the CHOLMOD factor (same solution to round-off). Auto:
  // where that is the faster; Cholmod: never (the factor is then made at the next solve).
  enum class BoxSolver { Auto, Cholmod, Separable };
  void set_box_solver(BoxSolver solver);
  bool uses_separable() const;  // do the constant-coefficient solves take it (now)?

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ------------------------------------------------------------------------------------------------
// The interpolation from the mesh to a point, defined here so that the loops over the particles
// (every correction's way back, twice per step) inline it.

// Inlined into the callers' loops (the references then live in registers: as calls they were a
// third of the interpolation's time, BM_MeshGradient).
template <int D>
[[gnu::always_inline]] inline void AuxMesh<D>::centre_bracket(int axis, double xa, int& i0, int& i1,
                                                              double& w0, double& w1) const {
  const int n = n_[axis];
  double s = (xa - domain_.lo[axis]) * inv_dx_[axis] - 0.5;  // in cells, 0 at the first centre
  if (periodic_[axis]) {
    const double fl = std::floor(s);
    const double t = s - fl;
    long k = static_cast<long>(fl) % n;
    if (k < 0) k += n;
    i0 = static_cast<int>(k);
    i1 = (i0 + 1 == n) ? 0 : i0 + 1;
    w0 = 1.0 - t;
    w1 = t;
    return;
  }
  // Dirichlet face: between the face and the outermost centre the field runs linearly from zero
  // (as with a ghost cell holding minus the outermost value), beyond the face it is zero.
  if (s < 0.0 && dirichlet_[axis][0]) {
    i0 = i1 = 0;
    w0 = std::max(0.0, 1.0 + 2.0 * s);
    w1 = 0.0;
    return;
  }
  if (s > n - 1 && dirichlet_[axis][1]) {
    i0 = i1 = n - 1;
    w0 = std::max(0.0, 1.0 - 2.0 * (s - (n - 1)));
    w1 = 0.0;
    return;
  }
  // Wall: mirror continuation (zero normal derivative) = constant beyond the outermost centres.
  s = std::clamp(s, 0.0, static_cast<double>(n - 1));
  i0 = std::min(static_cast<int>(s), std::max(n - 2, 0));
  i1 = std::min(i0 + 1, n - 1);
  w1 = s - i0;
  w0 = 1.0 - w1;
}

template <int D>
[[gnu::always_inline]] inline void AuxMesh<D>::face_bracket(int axis, double xa, int& k0,
                                                            double& t) const {
  const int n = n_[axis];
  double s = (xa - domain_.lo[axis]) * inv_dx_[axis];  // face k sits at s = k
  if (periodic_[axis]) {
    s -= n * std::floor(s / n);  // into [0, n]
  } else {
    s = std::clamp(s, 0.0, static_cast<double>(n));
  }
  k0 = std::clamp(static_cast<int>(s), 0, n - 1);
  t = std::clamp(s - k0, 0.0, 1.0);
}

template <int D>
[[gnu::always_inline]] inline void AuxMesh<D>::centre_brackets(
    const Vec<D>& x, std::array<std::array<std::size_t, 2>, D>& off,
    std::array<std::array<double, 2>, D>& wt) const {
#pragma GCC unroll 3
  for (int a = 0; a < D; ++a) {
    int i0 = 0, i1 = 0;
    centre_bracket(a, x[a], i0, i1, wt[a][0], wt[a][1]);
    off[a] = {static_cast<std::size_t>(i0) * stride_[a], static_cast<std::size_t>(i1) * stride_[a]};
  }
}

template <int D>
double AuxMesh<D>::interpolate(std::span<const double> field, const Vec<D>& x) const {
  std::array<std::array<std::size_t, 2>, D> off{};
  std::array<std::array<double, 2>, D> wt{};
  centre_brackets(x, off, wt);
  if (geometry_) return interpolate_in_geometry(field, off, wt);
  return interpolate(field, off, wt);
}

template <int D>
template <class F>
[[gnu::always_inline]] inline void AuxMesh<D>::for_each_corner(
    const std::array<std::array<std::size_t, 2>, D>& off,
    const std::array<std::array<double, 2>, D>& wt, F&& f) {
#pragma GCC unroll 8
  for (int corner = 0; corner < (1 << D); ++corner) {
    double w = 1.0;
    std::size_t id = 0;
#pragma GCC unroll 3
    for (int a = 0; a < D; ++a) {
      const int bit = (corner >> a) & 1;
      w *= wt[a][bit];
      id += off[a][bit];
    }
    f(w, id);
  }
}

template <int D>
double AuxMesh<D>::interpolate(std::span<const double> field,
                               const std::array<std::array<std::size_t, 2>, D>& off,
                               const std::array<std::array<double, 2>, D>& wt) const {
  double sum = 0.0;
  for_each_corner(off, wt, [&](double w, std::size_t id) { sum += w * field[id]; });
  return sum;
}

template <int D>
Vec<D> AuxMesh<D>::gradient(std::span<const double> field, const Vec<D>& x) const {
  return flux(field, {}, x);
}

template <int D>
[[gnu::always_inline]] inline double AuxMesh<D>::face_difference(
    int a, std::size_t base, int k, std::span<const double> field,
    std::span<const double> beta) const {
  const bool weighted = !beta.empty();
  const int n = n_[a];
  const double inv_dx = inv_dx_[a];
  const std::size_t st = stride_[a];
  double fg = 0.0;  // zero on a wall face
  if (periodic_[a]) {
    const int kp = (k == n) ? 0 : k;
    const int km = (k == 0) ? n - 1 : k - 1;
    fg = (field[base + kp * st] - field[base + km * st]) * inv_dx;
    if (weighted) fg *= harmonic(beta[base + kp * st], beta[base + km * st]);
  } else if (k > 0 && k < n) {
    fg = (field[base + k * st] - field[base + (k - 1) * st]) * inv_dx;
    if (weighted) fg *= harmonic(beta[base + k * st], beta[base + (k - 1) * st]);
  } else if (k == 0 && dirichlet_[a][0]) {
    fg = 2.0 * field[base] * inv_dx;  // (phi_0 - (-phi_0)) / dx
    if (weighted) fg *= beta[base];
  } else if (k == n && dirichlet_[a][1]) {
    fg = -2.0 * field[base + (n - 1) * st] * inv_dx;
    if (weighted) fg *= beta[base + (n - 1) * st];
  }
  return fg;
}

template <int D>
Vec<D> AuxMesh<D>::flux(std::span<const double> field, std::span<const double> beta,
                        const Vec<D>& x, double* value) const {
  if (geometry_) return flux_in_geometry(field, beta, x, value);
  // Centre brackets of every axis (used across the component's own axis).
  std::array<std::array<std::size_t, 2>, D> off{};
  std::array<std::array<double, 2>, D> wc{};
  centre_brackets(x, off, wc);
  if (value) *value = interpolate(field, off, wc);  // the same brackets as interpolate(field, x)
  Vec<D> g = Vec<D>::Zero();
#pragma GCC unroll 3
  for (int a = 0; a < D; ++a) {
    int k0 = 0;
    double tf = 0.0;
    face_bracket(a, x[a], k0, tf);
    double sum = 0.0;
    // Unrolled, the corners' bit tests and axis choices fold away (a loop, they were most of the
    // interpolation's instructions).
#pragma GCC unroll 8
    for (int corner = 0; corner < (1 << D); ++corner) {
      double w = 1.0;
      std::size_t base = 0;
      int k = k0;
#pragma GCC unroll 3
      for (int b = 0; b < D; ++b) {
        const int bit = (corner >> b) & 1;
        if (b == a) {
          w *= bit ? tf : 1.0 - tf;
          k += bit;
        } else {
          w *= wc[b][bit];
          base += off[b][bit];
        }
      }
      if (w == 0.0) continue;
      sum += w * face_difference(a, base, k, field, beta);
    }
    g[a] = sum;
  }
  return g;
}

template <int D>
Vec<D> AuxMesh<D>::flux(const FaceDifferences& faces, std::span<const double> field,
                        const Vec<D>& x, double* value) const {
  std::array<std::array<int, 2>, D> ic{};
  std::array<std::array<double, 2>, D> wc{};
#pragma GCC unroll 3
  for (int a = 0; a < D; ++a) centre_bracket(a, x[a], ic[a][0], ic[a][1], wc[a][0], wc[a][1]);
  if (value) {
    std::array<std::array<std::size_t, 2>, D> off{};
#pragma GCC unroll 3
    for (int a = 0; a < D; ++a)
      off[a] = {static_cast<std::size_t>(ic[a][0]) * stride_[a],
                static_cast<std::size_t>(ic[a][1]) * stride_[a]};
    *value = interpolate(field, off, wc);
  }
  Vec<D> g = Vec<D>::Zero();
#pragma GCC unroll 3
  for (int a = 0; a < D; ++a) {
    int k0 = 0;
    double tf = 0.0;
    face_bracket(a, x[a], k0, tf);
    const double* fg = faces.g[a].data();
    const auto& fs = face_stride_[a];
    double sum = 0.0;
#pragma GCC unroll 8
    for (int corner = 0; corner < (1 << D); ++corner) {
      double w = 1.0;  // as in flux(): the same products in the same order
      std::size_t id = 0;
#pragma GCC unroll 3
      for (int b = 0; b < D; ++b) {
        const int bit = (corner >> b) & 1;
        if (b == a) {
          w *= bit ? tf : 1.0 - tf;
          id += static_cast<std::size_t>(k0 + bit) * fs[b];
        } else {
          w *= wc[b][bit];
          id += static_cast<std::size_t>(ic[b][bit]) * fs[b];
        }
      }
      if (w == 0.0) continue;
      sum += w * fg[id];
    }
    g[a] = sum;
  }
  return g;
}

}  // namespace sph
