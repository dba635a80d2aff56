// The auxiliary mesh and its Poisson solvers (paper sections 3 and 4.1, eqs. 3.4 and 3.12).
//
// Discretisation. Cell-centred finite volumes on a uniform Cartesian mesh: for cell i,
//   sum over faces f of  beta_f (phi_nb - phi_i) / dx_f^2  =  q_i,
// i.e. the (2D+1)-point stencil, with beta_f the harmonic mean of the two cell values. A wall face
// carries no flux (homogeneous Neumann), a periodic side connects the first and last cells of the
// row. The operator A is symmetric negative semi-definite with the constants as its null space, so
// the problem is solved as follows:
//   1. remove the (volume-weighted; the cells are equal) mean of q: the compatibility condition
//      "integral of q dV = 0" of section 3.2;
//   2. pin the last cell (phi = 0 there) by deleting its row and column: the remaining matrix
//      M = -A (m = n - 1 unknowns) is symmetric positive definite and is given to CHOLMOD. Because
//      the columns of A sum to zero and q now sums to zero, the deleted equation holds as well;
//   3. shift phi so that its mean is zero.
// A Dirichlet face (an outlet, phi = 0 on the face) adds 2 beta_c / dx^2 to its cell's diagonal
// (the ghost value is minus the cell's); with one the matrix is definite and none of 1.-3. applies.
//
// Factor reuse. The unit-coefficient matrix M1 is analysed and factored once; a constant beta is
// M = beta M1, so it only scales the back-substitution. A variable beta (eq. 3.12: rho^n / rho0)
// either refactors numerically on the same symbolic analysis (a second factor, Refactor) or runs
// conjugate gradients preconditioned with mean(beta) M1 (PreconditionedCG). The back-substitutions
// with a simplicial factor run on both cores (LdlSolve, ldl_solve.hpp); a supernodal factor stays
// with cholmod_solve2.
#include "aux_mesh.hpp"

#include "kernel.hpp"
#include "ldl_solve.hpp"
#include "mls.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace sph {

// ------------------------------------------------------------------------------------------------
// AuxMesh

template <int D>
AuxMesh<D>::AuxMesh(const Box<D>& domain, double target_spacing,
                    const std::array<bool, D>& periodic)
    : AuxMesh(domain, target_spacing, periodic, std::array<std::array<bool, 2>, D>{}) {}

template <int D>
AuxMesh<D>::AuxMesh(const Box<D>& domain, double target_spacing,
                    const std::array<bool, D>& periodic,
                    const std::array<std::array<bool, 2>, D>& dirichlet)
    : domain_(domain), periodic_(periodic), dirichlet_(dirichlet) {
  for (int a = 0; a < D; ++a)
    if (periodic_[a] && (dirichlet_[a][0] || dirichlet_[a][1]))
      throw std::invalid_argument("AuxMesh: a periodic axis cannot have a Dirichlet face");
  if (!(target_spacing > 0.0)) throw std::invalid_argument("AuxMesh: spacing must be positive");
  size_ = 1;
  for (int a = 0; a < D; ++a) {
    const double extent = domain.hi[a] - domain.lo[a];
    if (!(extent > 0.0)) throw std::invalid_argument("AuxMesh: empty domain");
    n_[a] = std::max(1, static_cast<int>(std::lround(extent / target_spacing)));
    dx_[a] = extent / n_[a];
    inv_dx_[a] = 1.0 / dx_[a];
    stride_[a] = size_;
    size_ *= static_cast<std::size_t>(n_[a]);
  }
  for (int a = 0; a < D; ++a) {
    std::size_t s = 1;
    for (int b = 0; b < D; ++b) {
      face_stride_[a][b] = s;
      s *= static_cast<std::size_t>(n_[b] + (b == a ? 1 : 0));
    }
  }
}

// face_difference() of every face: on an axis of n cells, faces 0..n.
template <int D>
void AuxMesh<D>::face_differences(std::span<const double> field, std::span<const double> beta,
                                  FaceDifferences& out) const {
  for (int a = 0; a < D; ++a) {
    const int n = n_[a];
    auto& g = out.g[static_cast<std::size_t>(a)];
    g.assign(size_ / static_cast<std::size_t>(n) * static_cast<std::size_t>(n + 1), 0.0);
    const std::size_t fs = face_stride_[a][a];
    // Every line of cells along a: its first cell `base` (cell indices c, c[a] = 0) and first face.
    std::array<int, D> c{};
    for (std::size_t line = 0; line < size_ / static_cast<std::size_t>(n); ++line) {
      std::size_t base = 0, face = 0;
      for (int b = 0; b < D; ++b) {
        base += static_cast<std::size_t>(c[b]) * stride_[b];
        face += static_cast<std::size_t>(c[b]) * face_stride_[a][b];
      }
      for (int b = 0; b < D; ++b) {  // the next line: step the indices other than a
        if (b == a) continue;
        if (++c[b] < n_[b]) break;
        c[b] = 0;
      }
      for (int k = 0; k <= n; ++k)
        g[face + static_cast<std::size_t>(k) * fs] = face_difference(a, base, k, field, beta);
    }
  }
}

template <int D>
bool AuxMesh<D>::has_dirichlet() const {
  for (int a = 0; a < D; ++a)
    if (dirichlet_[a][0] || dirichlet_[a][1]) return true;
  return false;
}

template <int D>
double AuxMesh<D>::cell_volume() const {
  double v = 1.0;
  for (int a = 0; a < D; ++a) v *= dx_[a];
  return v;
}

template <int D>
std::size_t AuxMesh<D>::index(const std::array<int, D>& ijk) const {
  std::size_t id = 0;
  for (int a = 0; a < D; ++a) id += static_cast<std::size_t>(ijk[a]) * stride_[a];
  return id;
}

template <int D>
std::array<int, D> AuxMesh<D>::ijk(std::size_t index) const {
  std::array<int, D> r{};
  for (int a = 0; a < D; ++a) {
    r[a] = static_cast<int>(index % static_cast<std::size_t>(n_[a]));
    index /= static_cast<std::size_t>(n_[a]);
  }
  return r;
}

template <int D>
Vec<D> AuxMesh<D>::centre(std::size_t index) const {
  const auto c = ijk(index);
  Vec<D> x;
  for (int a = 0; a < D; ++a) x[a] = domain_.lo[a] + (c[a] + 0.5) * dx_[a];
  return x;
}

// ------------------------------------------------------------------------------------------------
// The fluid's geometry on the mesh (bodies, free surfaces)

namespace {

template <int D>
void check_geometry(const MeshGeometry<D>& g, std::size_t cells) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("MeshGeometry: " + what); };
  if (!g.kind.empty() && g.kind.size() != cells) fail("kind has the wrong size");
  for (int a = 0; a < D; ++a) {
    if (g.aperture[a].empty()) continue;
    if (g.aperture[a].size() != cells) fail("aperture has the wrong size");
    for (double v : g.aperture[a])
      if (!(v >= 0.0 && v <= 1.0)) fail("an aperture is outside [0, 1]");
  }
  if (!g.volume.empty() && g.volume.size() != cells) fail("volume has the wrong size");
  for (double v : g.volume)
    if (!(v > 0.0 && v <= 1.0)) fail("a volume fraction is outside (0, 1]");
}

}  // namespace

template <int D>
void AuxMesh<D>::set_geometry(const MeshGeometry<D>& geometry) {
  check_geometry(geometry, size_);
  geometry_ = std::make_shared<const MeshGeometry<D>>(geometry);
}

template <int D>
bool AuxMesh<D>::face_closed(int axis, std::size_t lo, std::size_t hi) const {
  const auto& g = *geometry_;
  return g.kind_of(lo) == CellKind::Solid || g.kind_of(hi) == CellKind::Solid ||
         g.aperture_of(axis, lo) == 0.0;
}

template <int D>
double AuxMesh<D>::interpolate_in_geometry(std::span<const double> field,
                                           const std::array<std::array<std::size_t, 2>, D>& off,
                                           const std::array<std::array<double, 2>, D>& wt) const {
  double sum = 0.0, kept = 0.0, all = 0.0;
  for_each_corner(off, wt, [&](double w, std::size_t id) {
    all += w;
    if (geometry_->kind_of(id) == CellKind::Solid) return;
    sum += w * field[id];
    kept += w;
  });
  if (kept == all) return sum;
  return kept > 0.0 ? sum * all / kept : 0.0;
}

template <int D>
double AuxMesh<D>::fitted_value(std::span<const double> field, const Vec<D>& x, int reach) const {
  // The cells whose centres lie within (reach + 1/2) cells of x along every axis.
  const double radius = reach + 0.5;
  std::array<int, D> lo{}, n{};
  int total = 1;
  for (int k = 0; k < D; ++k) {
    const double s = (x[k] - domain_.lo[k]) * inv_dx_[k] - 0.5;  // in cells from the first centre
    lo[k] = std::max(0, static_cast<int>(std::ceil(s - radius)));
    n[k] = std::max(0, std::min(n_[k] - 1, static_cast<int>(std::floor(s + radius))) - lo[k] + 1);
    total *= n[k];
  }
  const CubicSpline<D> kernel(0.5);  // support 1, at the distance in cells / radius
  const double scale = 1.0 / radius;
  MlsMoments<D> m;
  for (int i = 0; i < total; ++i) {
    std::array<int, D> at{};
    int rem = i;
    for (int k = 0; k < D; ++k) {
      at[k] = lo[k] + rem % n[k];
      rem /= n[k];
    }
    const std::size_t c = index(at);
    // Full cells only: a cut cell's value stands for its fluid part rather than for its centre,
    // and its source, divided by its small fluid volume, is the noisiest.
    if (geometry_ && (geometry_->kind_of(c) == CellKind::Solid || geometry_->volume_of(c) < 1.0))
      continue;
    const Vec<D> d = centre(c) - x;
    double r2 = 0.0;  // in cells
    for (int k = 0; k < D; ++k) r2 += d[k] * d[k] * inv_dx_[k] * inv_dx_[k];
    const double w = kernel.value(scale * std::sqrt(r2));
    if (w > 0) m.add(d, w, field[c]);
  }
  return m.value(1e-12);
}

template <int D>
Vec<D> AuxMesh<D>::flux_in_geometry(std::span<const double> field, std::span<const double> beta,
                                    const Vec<D>& x, double* value) const {
  const bool weighted = !beta.empty();
  std::array<std::array<std::size_t, 2>, D> off{};
  std::array<std::array<double, 2>, D> wc{};
  centre_brackets(x, off, wc);
  if (value) *value = interpolate_in_geometry(field, off, wc);
  // Face k's difference along axis a in the row of cells at offset `base`; closed: no flow.
  auto face = [&](int a, std::size_t base, int k, bool& closed) {
    const int n = n_[a];
    const std::size_t st = stride_[a];
    closed = false;
    std::size_t lo = 0, hi = 0;
    if (periodic_[a]) {
      lo = base + static_cast<std::size_t>(k == 0 ? n - 1 : k - 1) * st;
      hi = base + static_cast<std::size_t>(k == n ? 0 : k) * st;
    } else if (k > 0 && k < n) {
      lo = base + static_cast<std::size_t>(k - 1) * st;
      hi = base + static_cast<std::size_t>(k) * st;
    } else {  // a side of the box: a wall (zero) or a Dirichlet face
      const std::size_t c = base + (k == 0 ? 0 : static_cast<std::size_t>(n - 1) * st);
      if (!dirichlet_[a][k == 0 ? 0 : 1]) return 0.0;
      closed = geometry_->kind_of(c) == CellKind::Solid;
      if (closed) return 0.0;
      const double fg = (k == 0 ? 2.0 : -2.0) * field[c] * inv_dx_[a];
      return weighted ? fg * beta[c] : fg;
    }
    closed = face_closed(a, lo, hi);
    if (closed) return 0.0;
    const double fg = (field[hi] - field[lo]) * inv_dx_[a];
    return weighted ? fg * harmonic(beta[hi], beta[lo]) : fg;
  };
  Vec<D> g = Vec<D>::Zero();
  // Unrolled as in flux() (the bit tests fold away).
#pragma GCC unroll 3
  for (int a = 0; a < D; ++a) {
    int k0 = 0;
    double tf = 0.0;
    face_bracket(a, x[a], k0, tf);
    double sum = 0.0, kept = 0.0, dropped = 0.0;
#pragma GCC unroll 8
    for (int row = 0; row < (1 << D); ++row) {
      if ((row >> a) & 1) continue;  // rows: the corners across axis a
      double w = 1.0;
      std::size_t base = 0;
#pragma GCC unroll 3
      for (int b = 0; b < D; ++b) {
        if (b == a) continue;
        const int bit = (row >> b) & 1;
        w *= wc[b][bit];
        base += off[b][bit];
      }
      if (w == 0.0) continue;
      bool closed0 = false, closed1 = false;
      const double f0 = face(a, base, k0, closed0);
      const double f1 = face(a, base, k0 + 1, closed1);
      if (closed0 && closed1) {  // the row lies in a body
        dropped += w;
        continue;
      }
      sum += w * ((1.0 - tf) * f0 + tf * f1);
      kept += w;
    }
    g[a] = (dropped > 0.0 && kept > 0.0) ? sum * (kept + dropped) / kept : sum;
  }
  return g;
}

template <int D>
typename SeparablePoisson<D>::Axes separable_axes(const AuxMesh<D>& mesh) {
  typename SeparablePoisson<D>::Axes axes;
  for (int a = 0; a < D; ++a)
    axes[a] = SeparableAxis{mesh.cells(a),
                            mesh.spacing(a),
                            mesh.periodic(a),
                            {mesh.dirichlet(a, 0), mesh.dirichlet(a, 1)}};
  return axes;
}

// ------------------------------------------------------------------------------------------------
// PoissonSolver

template <int D>
struct PoissonSolver<D>::Impl {
  enum class Mode { None, Constant, Refactor, Pcg };

  AuxMesh<D> mesh;
  std::size_t n = 0;  // cells
  std::size_t m = 0;  // unknowns after pinning the last cell (all cells with a Dirichlet face)
  bool singular = true;

  // Interior and periodic faces: the two cells, the unit-coefficient weight 1 / dx^2 and the
  // current weight beta_f / dx^2.
  std::vector<std::int32_t> fa, fb;
  std::vector<double> funit, fcoef;
  // Positions in A->x of each face's contributions (-1 where the pinned cell is involved).
  std::vector<std::int32_t> pos_aa, pos_bb, pos_ab;
  // Dirichlet faces: the cell, the unit weight 2 / dx^2, the current weight and the diagonal entry.
  std::vector<std::int32_t> da;
  std::vector<double> dunit, dcoef;
  std::vector<std::int32_t> pos_d;
  // Per cell: its faces (indices into fa, fb) and Dirichlet faces (a range of da), for multiply().
  std::vector<std::int32_t> cell_face_start, cell_face, cell_dirichlet_start;
  std::vector<std::int8_t> faxis;  // each face's axis (fa[f] is the cell below it)

  // Geometry (set_geometry; `geometric` from its first call on, with all n cells unknowns): each
  // face's weight multiplies g_diag_a / g_diag_b in its cells' diagonals and g_couple in the
  // coupling; a Dirichlet face's weight multiplies g_dirichlet; a cell held at zero (Solid, Empty,
  // or the pinned cell of a singular region) has g_ident = 1 on its diagonal. g_region is each
  // cell's singular region (-1: none), g_region_volume each region's summed volume fractions.
  bool geometric = false;
  Factorisation factorisation = Factorisation::Simplicial;
  Ordering ordering = Ordering::Metis;
  std::vector<double> g_diag_a, g_diag_b, g_couple, g_dirichlet, g_ident, g_volume;
  std::vector<std::int32_t> g_region, pos_diag;
  std::vector<double> g_region_volume, g_region_sum;
  bool unit_stale = false, variable_stale = false;  // L1 / Lv from an earlier geometry

  cholmod_common c{};
  bool started = false;
  cholmod_sparse* A = nullptr;     // upper triangle of M (stype = 1)
  cholmod_factor* Lsym = nullptr;  // symbolic analysis, done once
  cholmod_factor* L1 = nullptr;    // factor of the unit-coefficient matrix M1
  cholmod_factor* Lv = nullptr;    // factor of the variable-coefficient matrix (Refactor)
  cholmod_dense* B = nullptr;      // right-hand side, reused
  cholmod_dense* X = nullptr;      // solution, reused by cholmod_solve2
  cholmod_dense* Y = nullptr;      // cholmod_solve2 workspaces
  cholmod_dense* E = nullptr;
  LdlSolve ldl1, ldlv;  // the back-substitutions with L1 and Lv on both cores (ldl_solve.hpp)
  // The filled box's constant-coefficient solve by separable_poisson.hpp (separable_active()).
  BoxSolver box_solver = BoxSolver::Auto;
  std::unique_ptr<SeparablePoisson<D>> separable;
  std::vector<double> separable_rhs;

  Mode mode = Mode::None;
  double beta_const = 1.0;  // Constant: M = beta_const M1
  double beta_mean = 1.0;   // Pcg: the preconditioner is beta_mean M1

  double cg_tol = 1e-10;
  int cg_max = 500;
  std::vector<double> rhs, r, z, p, Ap, xs;  // full-length work vectors (pinned entry kept 0)
  std::vector<double> partial;               // dot(): the chunks' sums

  int n_symbolic = 0;
  int n_numeric = 0;
  int iterations = 0;
  double residual = 0.0;
  // defer_residual: what the residual of the last solve needs until it is computed.
  std::vector<double> residual_phi, residual_fcoef, residual_dcoef;
  double residual_qnorm2 = 0.0, residual_beta = 1.0;
  bool residual_pending = false, residual_unit = true, residual_own_coef = false;

  Impl(const AuxMesh<D>& mesh_in, Factorisation fact, Ordering ord)
      : mesh(mesh_in), factorisation(fact), ordering(ord) {
    n = mesh.size();
    singular = !mesh.has_dirichlet();
    m = singular ? n - 1 : n;
    build_faces();
    rhs.assign(n, 0.0);
    r.assign(n, 0.0);
    z.assign(n, 0.0);
    p.assign(n, 0.0);
    Ap.assign(n, 0.0);
    xs.assign(n, 0.0);
    if (m == 0) return;  // a single cell of a singular problem: phi = 0, no linear algebra
    if (n > static_cast<std::size_t>(INT32_MAX / 8))
      throw std::invalid_argument("PoissonSolver: mesh too large");

    start_cholmod(fact, ord);
    build_pattern();
    B = cholmod_zeros(m, 1, CHOLMOD_REAL, &c);
    check("cholmod_zeros");
    X = cholmod_zeros(m, 1, CHOLMOD_REAL, &c);
    check("cholmod_zeros");
  }

  void start_cholmod(Factorisation fact, Ordering ord) {
    cholmod_start(&c);
    started = true;
    c.print = 0;  // CHOLMOD prints nothing; errors are checked through c.status
    c.error_handler = nullptr;
    switch (fact) {
      case Factorisation::Auto:
        c.supernodal = CHOLMOD_AUTO;
        break;
      case Factorisation::Simplicial:
        c.supernodal = CHOLMOD_SIMPLICIAL;
        break;
      case Factorisation::Supernodal:
        c.supernodal = CHOLMOD_SUPERNODAL;
        break;
    }
    switch (ord) {
      case Ordering::Auto:
        break;  // CHOLMOD's default: AMD, and METIS too if AMD's fill is poor
      case Ordering::Amd:
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_AMD;
        break;
      case Ordering::Metis:
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_METIS;
        break;
      case Ordering::NestedDissection:
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_NESDIS;
        break;
    }
    c.postorder = 1;
  }

  ~Impl() {
    if (!started) return;
    free_linear_algebra();
    cholmod_finish(&c);
  }

  void free_linear_algebra() {
    cholmod_free_dense(&B, &c);
    cholmod_free_dense(&X, &c);
    cholmod_free_dense(&Y, &c);
    cholmod_free_dense(&E, &c);
    cholmod_free_factor(&Lv, &c);
    cholmod_free_factor(&L1, &c);
    cholmod_free_factor(&Lsym, &c);
    cholmod_free_sparse(&A, &c);
  }

  void check(const char* what) const {
    if (c.status < CHOLMOD_OK) {
      throw std::runtime_error(std::string("PoissonSolver: ") + what + " failed, CHOLMOD status " +
                               std::to_string(c.status));
    }
    if (c.status == CHOLMOD_NOT_POSDEF) {
      throw std::runtime_error(std::string("PoissonSolver: ") + what +
                               ": matrix not positive definite (non-positive coefficient?)");
    }
  }

  void build_faces() {
    for (std::size_t id = 0; id < n; ++id) {
      const auto c3 = mesh.ijk(id);
      for (int a = 0; a < D; ++a) {
        const int na = mesh.cells(a);
        const double h = mesh.spacing(a);
        for (int side = 0; side < 2; ++side)
          if (mesh.dirichlet(a, side) && c3[a] == (side ? na - 1 : 0)) {
            da.push_back(static_cast<std::int32_t>(id));
            dunit.push_back(2.0 / (h * h));
          }
        std::size_t nb = 0;
        if (c3[a] + 1 < na) {
          nb = id + mesh.stride(a);
        } else if (mesh.periodic(a) && na > 1) {
          nb = id - static_cast<std::size_t>(na - 1) * mesh.stride(a);
        } else {
          continue;  // wall face: zero flux
        }
        fa.push_back(static_cast<std::int32_t>(id));
        fb.push_back(static_cast<std::int32_t>(nb));
        faxis.push_back(static_cast<std::int8_t>(a));
        funit.push_back(1.0 / (h * h));
      }
    }
    fcoef = funit;
    dcoef = dunit;
    build_cell_faces();
  }

  // The CSC pattern of the upper triangle of M (pinned cell n - 1 removed). Two faces joining the
  // same pair of cells (a periodic axis of two cells) share one entry.
  void build_pattern() {
    const std::size_t nf = fa.size();
    const std::int32_t pin = static_cast<std::int32_t>(m);
    std::vector<std::vector<std::int32_t>> rows(m);
    for (std::size_t j = 0; j < m; ++j) rows[j].push_back(static_cast<std::int32_t>(j));
    for (std::size_t f = 0; f < nf; ++f) {
      const std::int32_t lo = std::min(fa[f], fb[f]), hi = std::max(fa[f], fb[f]);
      if (hi == pin) continue;
      rows[hi].push_back(lo);
    }
    std::size_t nnz = 0;
    for (auto& col : rows) {
      std::sort(col.begin(), col.end());
      col.erase(std::unique(col.begin(), col.end()), col.end());
      nnz += col.size();
    }
    A = cholmod_allocate_sparse(m, m, nnz, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL,
                                &c);
    check("cholmod_allocate_sparse");
    auto* Ap_ = static_cast<std::int32_t*>(A->p);
    auto* Ai_ = static_cast<std::int32_t*>(A->i);
    std::size_t k = 0;
    for (std::size_t j = 0; j < m; ++j) {
      Ap_[j] = static_cast<std::int32_t>(k);
      for (std::int32_t i : rows[j]) Ai_[k++] = i;
    }
    Ap_[m] = static_cast<std::int32_t>(k);
    auto find = [&](std::int32_t i, std::int32_t j) {  // position of (i, j), i <= j
      const std::int32_t* b = Ai_ + Ap_[j];
      const std::int32_t* e = Ai_ + Ap_[j + 1];
      return static_cast<std::int32_t>(std::lower_bound(b, e, i) - Ai_);
    };
    pos_aa.assign(nf, -1);
    pos_bb.assign(nf, -1);
    pos_ab.assign(nf, -1);
    for (std::size_t f = 0; f < nf; ++f) {
      const std::int32_t a = fa[f], b = fb[f];
      if (a != pin) pos_aa[f] = find(a, a);
      if (b != pin) pos_bb[f] = find(b, b);
      if (a != pin && b != pin) pos_ab[f] = find(std::min(a, b), std::max(a, b));
    }
    pos_d.resize(da.size());
    for (std::size_t f = 0; f < da.size(); ++f) pos_d[f] = find(da[f], da[f]);
    pos_diag.resize(m);
    for (std::size_t j = 0; j < m; ++j)
      pos_diag[j] = find(static_cast<std::int32_t>(j), static_cast<std::int32_t>(j));
  }

  // A->x from face weights w (and Dirichlet weights wd): M_ii = sum of w over the faces of i,
  // M_ij = -w.
  void fill(const std::vector<double>& w, const std::vector<double>& wd) {
    auto* Ax = static_cast<double*>(A->x);
    std::fill(Ax, Ax + A->nzmax, 0.0);
    if (geometric) {
      fill_geometric(Ax, w, wd);
      return;
    }
    for (std::size_t f = 0; f < fa.size(); ++f) {
      if (pos_aa[f] >= 0) Ax[pos_aa[f]] += w[f];
      if (pos_bb[f] >= 0) Ax[pos_bb[f]] += w[f];
      if (pos_ab[f] >= 0) Ax[pos_ab[f]] -= w[f];
    }
    for (std::size_t f = 0; f < da.size(); ++f) Ax[pos_d[f]] += wd[f];
  }

  // y = M x for face weights w, wd on full-length vectors: per cell, the fluxes through its faces
  // in face order, then its Dirichlet faces (the cells are independent: parallel).
  void multiply(const std::vector<double>& w, const std::vector<double>& wd,
                std::span<const double> x, std::vector<double>& y) const {
    const auto nb = static_cast<std::int64_t>((n + kBlock - 1) / kBlock);
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
    for (std::int64_t b = 0; b < nb; ++b) multiply_block(w, wd, x, y, b);
  }
  // multiply() on the cells of block b (kBlock cells).
  static constexpr std::size_t kBlock = 256;
  void multiply_block(const std::vector<double>& w, const std::vector<double>& wd,
                      std::span<const double> x, std::vector<double>& y, std::int64_t b) const {
    const std::size_t c0 = static_cast<std::size_t>(b) * kBlock;
    multiply_range(w, wd, x, y, c0, std::min(n, c0 + kBlock));
  }
  // y = M x on the cells c0 .. c1 - 1.
  void multiply_range(const std::vector<double>& w, const std::vector<double>& wd,
                      std::span<const double> x, std::vector<double>& y, std::size_t c0,
                      std::size_t c1) const {
    if (geometric) {
      multiply_geometric(w, wd, x, y, c0, c1);
      return;
    }
    for (std::size_t c = c0; c < c1; ++c) {
      double yc = 0.0;
      for (std::int32_t k = cell_face_start[c]; k < cell_face_start[c + 1]; ++k) {
        const auto f = static_cast<std::size_t>(cell_face[static_cast<std::size_t>(k)]);
        const std::int32_t other = fa[f] == static_cast<std::int32_t>(c) ? fb[f] : fa[f];
        yc += w[f] * (x[c] - x[static_cast<std::size_t>(other)]);
      }
      for (std::int32_t k = cell_dirichlet_start[c]; k < cell_dirichlet_start[c + 1]; ++k)
        yc += wd[static_cast<std::size_t>(k)] * x[c];
      y[c] = yc;
    }
  }

  // The faces of each cell in face order, and its Dirichlet faces (da is in cell order).
  void build_cell_faces() {
    std::vector<std::vector<std::int32_t>> faces(n);
    for (std::size_t f = 0; f < fa.size(); ++f) {
      faces[static_cast<std::size_t>(fa[f])].push_back(static_cast<std::int32_t>(f));
      faces[static_cast<std::size_t>(fb[f])].push_back(static_cast<std::int32_t>(f));
    }
    cell_face_start.assign(n + 1, 0);
    cell_face.clear();
    for (std::size_t c = 0; c < n; ++c) {
      cell_face.insert(cell_face.end(), faces[c].begin(), faces[c].end());
      cell_face_start[c + 1] = static_cast<std::int32_t>(cell_face.size());
    }
    cell_dirichlet_start.assign(n + 1, 0);
    for (std::int32_t c : da) ++cell_dirichlet_start[static_cast<std::size_t>(c) + 1];
    for (std::size_t c = 0; c < n; ++c) cell_dirichlet_start[c + 1] += cell_dirichlet_start[c];
  }

  void ensure_analysed() {
    if (Lsym) return;
    fill(funit, dunit);
    Lsym = cholmod_analyze(A, &c);
    check("cholmod_analyze");
    ++n_symbolic;
  }

  // Does the constant-coefficient operator (the solves' and the PCG preconditioner's) go through
  // SeparablePoisson? Auto: where its work per cell is at most kSeparableWork.
  bool separable_active() const {
    if constexpr (D == 1) {
      return false;
    } else {
      if (geometric || m == 0 || box_solver == BoxSolver::Cholmod) return false;
      if (box_solver == BoxSolver::Separable) return true;
      const auto axes = separable_axes(mesh);
      return SeparablePoisson<D>::work_per_cell(axes, SeparablePoisson<D>::best_method(axes)) <=
             kSeparableWork;
    }
  }
  // One thread's solve time equals the back-substitution's at a work per cell of about 240 (the
  // cavity's tridiagonal method at 480 x 480 cells, the dense one at 240 x 240;
  // bench/results/history-speed9.md): below it the separable solve is the faster.
  static constexpr double kSeparableWork = 200.0;

  void make_separable() {
    if constexpr (D > 1) {
      if (separable) return;
      const auto axes = separable_axes(mesh);
      separable =
          std::make_unique<SeparablePoisson<D>>(axes, SeparablePoisson<D>::best_method(axes));
      separable_rhs.assign(n, 0.0);
    }
  }

  void separable_solve(std::span<const double> b, std::span<double> x) {
    if constexpr (D > 1) separable->solve(b, x);
  }

  void ensure_unit_factor() {
    if (m == 0) return;
    if (separable_active()) {
      make_separable();
      return;
    }
    if (L1 && !unit_stale) return;
    ensure_analysed();
    if (L1) {  // a new geometry: the same pattern, new values
      fill(funit, dunit);
      cholmod_factorize(A, L1, &c);
      check("cholmod_factorize");
      ++n_numeric;
      take_factor(L1, ldl1, false);
      unit_stale = false;
      return;
    }
    unit_stale = false;
    L1 = cholmod_copy_factor(Lsym, &c);
    check("cholmod_copy_factor");
    fill(funit, dunit);
    cholmod_factorize(A, L1, &c);
    check("cholmod_factorize");
    ++n_numeric;
    take_factor(L1, ldl1, true);
  }

  // Copies a simplicial L D L^T factor into `ldl` (the pattern too when `pattern`); a supernodal
  // or L L^T factor (Factorisation::Supernodal or Auto) stays with cholmod_solve2.
  static void take_factor(const cholmod_factor* L, LdlSolve& ldl, bool pattern) {
    if (L->is_super || L->is_ll || L->itype != CHOLMOD_INT || L->xtype != CHOLMOD_REAL) return;
    const auto* p = static_cast<const std::int32_t*>(L->p);
    const auto* x = static_cast<const double*>(L->x);
    const auto* nz = static_cast<const std::int32_t*>(L->nz);
    if (pattern || ldl.empty())
      ldl.assign(static_cast<std::int32_t>(L->n), p, static_cast<const std::int32_t*>(L->i), x, nz,
                 static_cast<const std::int32_t*>(L->Perm));
    else
      ldl.update_values(p, x, nz);
  }

  void refactor_variable() {
    if (m == 0) return;
    ensure_analysed();
    if (!Lv) {
      Lv = cholmod_copy_factor(Lsym, &c);
      check("cholmod_copy_factor");
    }
    fill(fcoef, dcoef);
    cholmod_factorize(A, Lv, &c);  // numeric only: Lv carries the symbolic analysis
    check("cholmod_factorize");
    ++n_numeric;
    take_factor(Lv, ldlv, false);
    variable_stale = false;
  }

  // X = L^{-T} L^{-1} B with the workspaces reused (no allocation after the first call).
  void back_substitute(cholmod_factor* L) {
    LdlSolve& ldl = L == L1 ? ldl1 : ldlv;
    if (!ldl.empty()) {
      ldl.solve({static_cast<const double*>(B->x), m}, {static_cast<double*>(X->x), m});
      return;
    }
    cholmod_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &c);
    check("cholmod_solve2");
  }

  // z = (beta_mean M1)^{-1} r (pinned entry zero).
  void precondition(const std::vector<double>& rr, std::vector<double>& zz) {
    if (separable_active()) {
      precondition_separable(rr, zz);
      return;
    }
    auto* bx = static_cast<double*>(B->x);
    std::copy(rr.begin(), rr.begin() + static_cast<std::ptrdiff_t>(m), bx);
    back_substitute(L1);
    const auto* xx = static_cast<const double*>(X->x);
    const double s = 1.0 / beta_mean;
    for (std::size_t i = 0; i < m; ++i) zz[i] = s * xx[i];
    if (singular) zz[m] = 0.0;
  }

  // The same by SeparablePoisson's pseudo-inverse: the pinned row's right-hand side is minus the
  // others' sum (the full system is then compatible and its rows but the pinned one are the pinned
  // system's), and the constant is fixed by the pinned cell's zero.
  void precondition_separable(const std::vector<double>& rr, std::vector<double>& zz) {
    std::copy(rr.begin(), rr.end(), separable_rhs.begin());
    if (singular) {
      double sum = 0.0;
      for (std::size_t i = 0; i < m; ++i) sum += rr[i];
      separable_rhs[m] = -sum;
    }
    separable_solve(separable_rhs, zz);
    const double pinned = singular ? zz[m] : 0.0;
    const double s = 1.0 / beta_mean;
    for (std::size_t i = 0; i < n; ++i) zz[i] = s * (zz[i] - pinned);
  }

  // The dot products run in fixed chunks added in order: the same bits for any number of threads
  // (and the one copy of the chunk's loop, not inlined, gives the same bits wherever it is used).
  static constexpr std::size_t kChunk = 4096;
  [[gnu::noinline]] static double chunk_dot(const double* u, const double* v, std::size_t i0,
                                            std::size_t i1) {
    double s = 0.0;
#pragma omp simd reduction(+ : s)
    for (std::size_t i = i0; i < i1; ++i) s += u[i] * v[i];
    return s;
  }
  double sum_partials(std::size_t nchunk) const {
    double s = 0.0;
    for (std::size_t k = 0; k < nchunk; ++k) s += partial[k];
    return s;
  }

  // u . v.
  double dot(const std::vector<double>& u, const std::vector<double>& v) {
    const std::size_t nchunk = (u.size() + kChunk - 1) / kChunk;
    partial.resize(nchunk);
    const auto nc = static_cast<std::int64_t>(nchunk);
#pragma omp parallel for schedule(static) if (u.size() >= kStreamingThreshold)
    for (std::int64_t k = 0; k < nc; ++k) {
      const std::size_t i0 = static_cast<std::size_t>(k) * kChunk;
      partial[static_cast<std::size_t>(k)] =
          chunk_dot(u.data(), v.data(), i0, std::min(u.size(), i0 + kChunk));
    }
    return sum_partials(nchunk);
  }

  // Ap = M p on full-length vectors whose pinned entry is zero (Ap's pinned entry set to zero) and
  // p . Ap, in one parallel region.
  double apply_dot(const std::vector<double>& w, const std::vector<double>& wd) {
    const std::size_t nchunk = (n + kChunk - 1) / kChunk;
    partial.resize(nchunk);
    const auto nc = static_cast<std::int64_t>(nchunk);
    const auto nb = static_cast<std::int64_t>((n + kBlock - 1) / kBlock);
#pragma omp parallel if (n >= kStreamingThreshold)
    {
#pragma omp for schedule(static)
      for (std::int64_t b = 0; b < nb; ++b) {
        multiply_block(w, wd, p, Ap, b);
        if (singular && static_cast<std::int64_t>(m / kBlock) == b) Ap[m] = 0.0;
      }
#pragma omp for schedule(static)
      for (std::int64_t k = 0; k < nc; ++k) {
        const std::size_t i0 = static_cast<std::size_t>(k) * kChunk;
        partial[static_cast<std::size_t>(k)] =
            chunk_dot(p.data(), Ap.data(), i0, std::min(n, i0 + kChunk));
      }
    }
    return sum_partials(nchunk);
  }

  // xs += alpha p, r -= alpha Ap, and r . r.
  double update_dot(double alpha) {
    const std::size_t nchunk = (n + kChunk - 1) / kChunk;
    partial.resize(nchunk);
    const auto nc = static_cast<std::int64_t>(nchunk);
#pragma omp parallel for schedule(static) if (n >= kStreamingThreshold)
    for (std::int64_t k = 0; k < nc; ++k) {
      const std::size_t i0 = static_cast<std::size_t>(k) * kChunk, i1 = std::min(n, i0 + kChunk);
      for (std::size_t i = i0; i < i1; ++i) {
        xs[i] += alpha * p[i];
        r[i] -= alpha * Ap[i];
      }
      partial[static_cast<std::size_t>(k)] = chunk_dot(r.data(), r.data(), i0, i1);
    }
    return sum_partials(nchunk);
  }

  // Preconditioned conjugate gradients for M x = rhs (pinned system), x starting from zero.
  void pcg() {
    std::fill(xs.begin(), xs.end(), 0.0);
    r = rhs;
    if (singular) r[m] = 0.0;
    const double bnorm = std::sqrt(dot(r, r));
    iterations = 0;
    if (bnorm == 0.0) return;
    precondition(r, z);
    p = z;
    double rz = dot(r, z);
    for (int it = 1; it <= cg_max; ++it) {
      const double alpha = rz / apply_dot(fcoef, dcoef);
      const double rr = update_dot(alpha);
      iterations = it;
      if (std::sqrt(rr) <= cg_tol * bnorm) break;
      precondition(r, z);
      const double rz_new = dot(r, z);
      const double beta = rz_new / rz;
      rz = rz_new;
      const auto nn = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (n >= kStreamingThreshold)
      for (std::int64_t ii = 0; ii < nn; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        p[i] = z[i] + beta * p[i];
      }
    }
  }

  // ---- Geometry (bodies, free surfaces) ----

  // From the first geometry on, every cell is an unknown (the pinned cell of the filled box's
  // singular problem becomes an identity row where needed): new pattern, analysis and factors.
  void enable_geometry() {
    if (geometric) return;
    geometric = true;
    if (started)
      free_linear_algebra();
    else
      start_cholmod(factorisation, ordering);
    Lsym = L1 = Lv = nullptr;
    ldl1 = LdlSolve{};
    ldlv = LdlSolve{};
    singular = false;
    m = n;
    build_pattern();
    B = cholmod_zeros(m, 1, CHOLMOD_REAL, &c);
    check("cholmod_zeros");
    X = cholmod_zeros(m, 1, CHOLMOD_REAL, &c);
    check("cholmod_zeros");
  }

  void set_geometry(const MeshGeometry<D>& g) {
    check_geometry(g, n);
    enable_geometry();
    const std::size_t nf = fa.size();
    g_diag_a.assign(nf, 0.0);
    g_diag_b.assign(nf, 0.0);
    g_couple.assign(nf, 0.0);
    g_ident.assign(n, 0.0);
    g_volume.assign(n, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      g_ident[i] = g.kind_of(i) == CellKind::Fluid ? 0.0 : 1.0;
      g_volume[i] = g.volume_of(i);
    }
    for (std::size_t f = 0; f < nf; ++f) {
      const auto a = static_cast<std::size_t>(fa[f]), b = static_cast<std::size_t>(fb[f]);
      const CellKind ka = g.kind_of(a), kb = g.kind_of(b);
      const double open = g.aperture_of(faxis[f], a);
      if (ka == CellKind::Fluid && kb == CellKind::Fluid) {
        g_diag_a[f] = g_diag_b[f] = g_couple[f] = open;
      } else if (ka == CellKind::Fluid && kb == CellKind::Empty) {
        g_diag_a[f] = open;  // phi = 0 at b's centre
      } else if (ka == CellKind::Empty && kb == CellKind::Fluid) {
        g_diag_b[f] = open;
      }
    }
    g_dirichlet.assign(da.size(), 0.0);
    for (std::size_t k = 0; k < da.size(); ++k)
      g_dirichlet[k] = g.kind_of(static_cast<std::size_t>(da[k])) == CellKind::Fluid ? 1.0 : 0.0;
    find_singular_regions();
    unit_stale = L1 != nullptr;
    variable_stale = Lv != nullptr;
  }

  // The connected fluid regions (through faces that couple) that touch neither an Empty cell nor a
  // Dirichlet face: singular. Each one's highest cell is pinned (held at zero, its equation the
  // redundant one) and its couplings become Dirichlet conditions of its neighbours.
  void find_singular_regions() {
    g_region.assign(n, -1);
    g_region_volume.clear();
    std::vector<std::int32_t> seen(n, -1), stack, members;
    std::int32_t label = 0;
    for (std::size_t start = 0; start < n; ++start) {
      if (g_ident[start] != 0.0 || seen[start] >= 0) continue;
      bool regular = false;
      members.clear();
      stack.assign(1, static_cast<std::int32_t>(start));
      seen[start] = label;
      while (!stack.empty()) {
        const auto cc = static_cast<std::size_t>(stack.back());
        stack.pop_back();
        members.push_back(static_cast<std::int32_t>(cc));
        for (std::int32_t k = cell_face_start[cc]; k < cell_face_start[cc + 1]; ++k) {
          const auto f = static_cast<std::size_t>(cell_face[static_cast<std::size_t>(k)]);
          const bool is_a = fa[f] == static_cast<std::int32_t>(cc);
          const auto other = static_cast<std::size_t>(is_a ? fb[f] : fa[f]);
          if (g_couple[f] > 0.0) {
            if (seen[other] < 0) {
              seen[other] = label;
              stack.push_back(static_cast<std::int32_t>(other));
            }
          } else if ((is_a ? g_diag_a[f] : g_diag_b[f]) > 0.0) {
            regular = true;  // an open face to an Empty cell
          }
        }
        for (std::int32_t k = cell_dirichlet_start[cc]; k < cell_dirichlet_start[cc + 1]; ++k)
          if (g_dirichlet[static_cast<std::size_t>(k)] > 0.0) regular = true;
      }
      ++label;
      if (regular) continue;
      const auto region = static_cast<std::int32_t>(g_region_volume.size());
      double volume = 0.0;
      for (std::int32_t c : members) {
        g_region[static_cast<std::size_t>(c)] = region;
        volume += g_volume[static_cast<std::size_t>(c)];
      }
      g_region_volume.push_back(volume);
      pin(static_cast<std::size_t>(*std::max_element(members.begin(), members.end())));
    }
  }

  void pin(std::size_t cell) {
    g_ident[cell] = 1.0;
    for (std::int32_t k = cell_face_start[cell]; k < cell_face_start[cell + 1]; ++k) {
      const auto f = static_cast<std::size_t>(cell_face[static_cast<std::size_t>(k)]);
      if (g_couple[f] == 0.0) continue;
      (fa[f] == static_cast<std::int32_t>(cell) ? g_diag_a[f] : g_diag_b[f]) = 0.0;
      g_couple[f] = 0.0;
    }
  }

  void fill_geometric(double* Ax, const std::vector<double>& w, const std::vector<double>& wd) {
    for (std::size_t f = 0; f < fa.size(); ++f) {
      Ax[pos_aa[f]] += w[f] * g_diag_a[f];
      Ax[pos_bb[f]] += w[f] * g_diag_b[f];
      Ax[pos_ab[f]] -= w[f] * g_couple[f];
    }
    for (std::size_t f = 0; f < da.size(); ++f) Ax[pos_d[f]] += wd[f] * g_dirichlet[f];
    for (std::size_t i = 0; i < n; ++i) Ax[pos_diag[i]] += g_ident[i];
  }

  void multiply_geometric(const std::vector<double>& w, const std::vector<double>& wd,
                          std::span<const double> x, std::vector<double>& y, std::size_t c0,
                          std::size_t c1) const {
    for (std::size_t c = c0; c < c1; ++c) {
      double yc = g_ident[c] * x[c];
      for (std::int32_t k = cell_face_start[c]; k < cell_face_start[c + 1]; ++k) {
        const auto f = static_cast<std::size_t>(cell_face[static_cast<std::size_t>(k)]);
        const bool is_a = fa[f] == static_cast<std::int32_t>(c);
        const auto other = static_cast<std::size_t>(is_a ? fb[f] : fa[f]);
        yc += w[f] * ((is_a ? g_diag_a[f] : g_diag_b[f]) * x[c] - g_couple[f] * x[other]);
      }
      for (std::int32_t k = cell_dirichlet_start[c]; k < cell_dirichlet_start[c + 1]; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        yc += wd[kk] * g_dirichlet[kk] * x[c];
      }
      y[c] = yc;
    }
  }

  // The right-hand side with a geometry: -volume (q - the region's mean) in the unknown cells,
  // zero in the cells held at zero.
  double geometric_rhs(std::span<const double> q) {
    g_region_sum.assign(g_region_volume.size(), 0.0);
    for (std::size_t i = 0; i < n; ++i)
      if (g_region[i] >= 0)
        g_region_sum[static_cast<std::size_t>(g_region[i])] += g_volume[i] * q[i];
    double qnorm2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double mean = g_region[i] >= 0
                              ? g_region_sum[static_cast<std::size_t>(g_region[i])] /
                                    g_region_volume[static_cast<std::size_t>(g_region[i])]
                              : 0.0;
      rhs[i] = g_ident[i] != 0.0 ? 0.0 : -g_volume[i] * (q[i] - mean);
      qnorm2 += rhs[i] * rhs[i];
    }
    return qnorm2;
  }

  // phi exactly zero outside the fluid, and the volume-weighted mean zero in each singular region.
  void geometric_gauge(std::span<double> phi) {
    g_region_sum.assign(g_region_volume.size(), 0.0);
    for (std::size_t i = 0; i < n; ++i)
      if (g_region[i] >= 0)
        g_region_sum[static_cast<std::size_t>(g_region[i])] += g_volume[i] * phi[i];
    for (std::size_t i = 0; i < n; ++i) {
      if (g_region[i] >= 0) {
        const auto r = static_cast<std::size_t>(g_region[i]);
        phi[i] -= g_region_sum[r] / g_region_volume[r];
      } else if (g_ident[i] != 0.0) {
        phi[i] = 0.0;
      }
    }
  }

  void solve(std::span<const double> q, std::span<double> phi) {
    residual_pending = false;  // the residual of the solve before is no longer asked for
    if (q.size() != n || phi.size() != n)
      throw std::invalid_argument("PoissonSolver::solve: field size differs from the mesh");
    if (mode == Mode::None) {
      ensure_unit_factor();
      mode = Mode::Constant;
      beta_const = 1.0;
    }
    if (geometric) {  // the factors of an earlier geometry
      if (mode == Mode::Refactor && variable_stale) refactor_variable();
      if (mode != Mode::Refactor) ensure_unit_factor();
    } else if (mode != Mode::Refactor) {
      ensure_unit_factor();  // the factor or SeparablePoisson, as set_box_solver says now
    }
    // Compatibility condition (section 3.2): integral of q dV = 0. Equal cells: plain mean.
    double mean = 0.0;
    if (singular) {
      for (double v : q) mean += v;
      mean /= static_cast<double>(n);
    }
    double qnorm2 = 0.0;
    if (geometric) {
      qnorm2 = geometric_rhs(q);
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        rhs[i] = -(q[i] - mean);  // M phi = -A phi = -q
        qnorm2 += rhs[i] * rhs[i];
      }
    }
    iterations = 0;
    if (m == 0) {
      phi[0] = 0.0;
      residual = 0.0;
      return;
    }
    if (mode == Mode::Pcg) {
      pcg();
      for (std::size_t i = 0; i < n; ++i) phi[i] = xs[i];
    } else if (mode == Mode::Constant && separable_active()) {
      separable_solve(rhs, phi);  // the zero mode dropped: zero mean (made exact below)
      const double s = 1.0 / beta_const;
      for (std::size_t i = 0; i < n; ++i) phi[i] *= s;
    } else {
      auto* bx = static_cast<double*>(B->x);
      std::copy(rhs.begin(), rhs.begin() + static_cast<std::ptrdiff_t>(m), bx);
      back_substitute(mode == Mode::Constant ? L1 : Lv);
      const auto* xx = static_cast<const double*>(X->x);
      const double s = (mode == Mode::Constant) ? 1.0 / beta_const : 1.0;
      for (std::size_t i = 0; i < m; ++i) phi[i] = s * xx[i];
      if (singular) phi[m] = 0.0;
    }
    if (geometric) {  // the residual of the pinned system solved, then the gauge
      defer_residual(phi, qnorm2);
      geometric_gauge(phi);
      return;
    }
    if (singular) {  // fix the constant: zero mean
      double pm = 0.0;
      for (std::size_t i = 0; i < n; ++i) pm += phi[i];
      pm /= static_cast<double>(n);
      for (std::size_t i = 0; i < n; ++i) phi[i] -= pm;
    }
    defer_residual(phi, qnorm2);  // of the full (unpinned) system
  }

  // The residual of the last solve is computed when asked for (last_residual; a matrix product
  // per solve otherwise): the solution, the mode and the coefficients it needs are kept (the
  // coefficients only when set_coefficient changes them before it was asked for), and a new
  // geometry settles it first.
  void defer_residual(std::span<const double> phi, double qnorm2) {
    residual_phi.assign(phi.begin(), phi.end());
    residual_qnorm2 = qnorm2;
    residual_unit = mode == Mode::Constant;
    residual_beta = beta_const;
    residual_own_coef = false;
    residual_pending = true;
  }
  // Before fcoef and dcoef change.
  void keep_residual_coefficients() {
    if (!residual_pending || residual_unit || residual_own_coef) return;
    residual_fcoef = fcoef;
    residual_dcoef = dcoef;
    residual_own_coef = true;
  }
  void settle_residual() {
    if (!residual_pending) return;
    residual = relative_residual();
    residual_pending = false;
  }

  double relative_residual() {
    const std::span<const double> phi = residual_phi;
    const bool unit = residual_unit;
    const double s = unit ? residual_beta : 1.0;
    const auto& w = unit ? funit : residual_own_coef ? residual_fcoef : fcoef;
    const auto& wd = unit ? dunit : residual_own_coef ? residual_dcoef : dcoef;
    multiply(w, wd, phi, Ap);
    const double qnorm2 = residual_qnorm2;
    double rn2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = s * Ap[i] - rhs[i];
      rn2 += d * d;
    }
    return qnorm2 > 0.0 ? std::sqrt(rn2 / qnorm2) : std::sqrt(rn2);
  }
};

// Defaults: the simplicial factor with METIS ordering, faster than CHOLMOD's automatic choice in
// factorisation and back-substitution, METIS for its smaller fill (its costlier analysis is done
// once per run; bench/results/history-sim.md). A 1-D (tridiagonal) matrix has no fill with AMD.
template <int D>
PoissonSolver<D>::PoissonSolver(const AuxMesh<D>& mesh)
    : PoissonSolver(mesh, Factorisation::Simplicial, D == 1 ? Ordering::Amd : Ordering::Metis) {}

template <int D>
PoissonSolver<D>::PoissonSolver(const AuxMesh<D>& mesh, Factorisation factorisation,
                                Ordering ordering)
    : impl_(std::make_unique<Impl>(mesh, factorisation, ordering)) {}

template <int D>
PoissonSolver<D>::~PoissonSolver() = default;

template <int D>
void PoissonSolver<D>::set_constant_coefficient(double beta) {
  if (!(beta > 0.0)) throw std::invalid_argument("PoissonSolver: coefficient must be positive");
  Impl& s = *impl_;
  s.ensure_unit_factor();  // the first call assembles, analyses and factors; later ones only scale
  s.mode = Impl::Mode::Constant;
  s.beta_const = beta;
}

template <int D>
void PoissonSolver<D>::set_coefficient(std::span<const double> beta, VariableStrategy strategy) {
  Impl& s = *impl_;
  s.keep_residual_coefficients();
  if (beta.size() != s.n)
    throw std::invalid_argument("PoissonSolver::set_coefficient: size differs from the mesh");
  double sum = 0.0;
  for (double b : beta) {
    if (!(b > 0.0)) throw std::invalid_argument("PoissonSolver: coefficient must be positive");
    sum += b;
  }
  // Harmonic mean to the faces: the flux through a face between cells of conductances b_a, b_b.
  for (std::size_t f = 0; f < s.fa.size(); ++f) {
    const double ba = beta[s.fa[f]], bb = beta[s.fb[f]];
    s.fcoef[f] = s.funit[f] * (2.0 * ba * bb / (ba + bb));
  }
  for (std::size_t f = 0; f < s.da.size(); ++f) s.dcoef[f] = s.dunit[f] * beta[s.da[f]];
  if (strategy == VariableStrategy::Refactor) {
    s.refactor_variable();
    s.mode = Impl::Mode::Refactor;
  } else {
    s.ensure_unit_factor();
    s.beta_mean = sum / static_cast<double>(s.n);
    s.mode = Impl::Mode::Pcg;
  }
}

template <int D>
void PoissonSolver<D>::set_geometry(const MeshGeometry<D>& geometry) {
  impl_->settle_residual();
  impl_->set_geometry(geometry);
}

template <int D>
void PoissonSolver<D>::solve(std::span<const double> q, std::span<double> phi) {
  impl_->solve(q, phi);
}

template <int D>
int PoissonSolver<D>::symbolic_analyses() const {
  return impl_->n_symbolic;
}

template <int D>
int PoissonSolver<D>::numeric_factorisations() const {
  return impl_->n_numeric;
}

template <int D>
int PoissonSolver<D>::last_iterations() const {
  return impl_->iterations;
}

template <int D>
double PoissonSolver<D>::last_residual() const {
  impl_->settle_residual();
  return impl_->residual;
}

template <int D>
double PoissonSolver<D>::factor_nonzeros() const {
  const cholmod_factor* L = impl_->L1 ? impl_->L1 : impl_->Lv;
  if (!L) return 0.0;
  if (L->is_super) {
    // Supernodal: the column counts of each supernode times its column count.
    const auto* super = static_cast<const std::int32_t*>(L->super);
    const auto* pi = static_cast<const std::int32_t*>(L->pi);
    double nz = 0.0;
    for (std::size_t s = 0; s < L->nsuper; ++s) {
      const double ncols = super[s + 1] - super[s];
      const double nrows = pi[s + 1] - pi[s];
      nz += ncols * nrows - ncols * (ncols - 1) / 2;
    }
    return nz;
  }
  const auto* colcount = static_cast<const std::int32_t*>(L->ColCount);
  double nz = 0.0;
  for (std::size_t j = 0; j < L->n; ++j) nz += colcount[j];
  return nz;
}

template <int D>
bool PoissonSolver<D>::factor_is_supernodal() const {
  const cholmod_factor* L = impl_->L1 ? impl_->L1 : impl_->Lv;
  return L && L->is_super;
}

template <int D>
void PoissonSolver<D>::set_cg_tolerance(double relative_tolerance, int max_iterations) {
  impl_->cg_tol = relative_tolerance;
  impl_->cg_max = max_iterations;
}

template <int D>
void PoissonSolver<D>::set_box_solver(BoxSolver solver) {
  impl_->box_solver = solver;
}

template <int D>
bool PoissonSolver<D>::uses_separable() const {
  return impl_->separable_active();
}

template class AuxMesh<1>;
template class AuxMesh<2>;
template class AuxMesh<3>;
template class PoissonSolver<1>;
template class PoissonSolver<2>;
template class PoissonSolver<3>;
template SeparablePoisson<2>::Axes separable_axes(const AuxMesh<2>&);
template SeparablePoisson<3>::Axes separable_axes(const AuxMesh<3>&);

}  // namespace sph
