// SPH sums at the auxiliary-mesh cell centres, the right-hand sides of the two corrections:
//   sum(w):       f(x_c) = sum_b w_b W(x_c - r_b)                     (eq. 3.5 with w = m)
//   divergence:   div U(x_c) = sum_b V_b (U_b - U_c) . grad W(x_c - r_b),  V_b = m_b / rho_b,
// with U_c the Shepard interpolant at the centre (the difference form is exact for a uniform field
// even where the kernel sum is incomplete). The points are binned on the mesh's own cells
// (MeshBins); each centre loops over its candidates where they lie, a few contiguous ranges of the
// bin-sorted arrays, branch-free (the cubic spline and its derivative are exactly zero beyond 2h).
// The order of the additions is fixed by the binning, so the sums are bit-identical whatever the
// number of threads.
//
// With SSE2 (the x86-64 baseline) the loop is written with intrinsics, four candidates at a time
// (two pairs of lanes), the end of a range masked off: the compiler's vectorisation of the plain
// loop over ranges this short spends more in its scalar remainders (with branches in the kernel)
// than in the vector part. Each sum is accumulated in four lanes, candidate p of a range into lane
// (p - p0) mod 4, the lanes added as (l0 + l2) + (l1 + l3) at the end: the AVX2 loop (four lanes
// in one register) then needs no more additions than lanes, and the SSE2 one gives the same bits.
// Elsewhere the plain loop, the reference the tests compare the fast one with.
#pragma once

#include "aux_mesh.hpp"
#include "kernel.hpp"
#include "mesh_bins.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__SSE2__) && defined(__x86_64__) && defined(__GNUC__)
#define SPH_MESH_SUMS_AVX2 1
#include <immintrin.h>
#endif

namespace sph {

template <int D>
class MeshSums {
 public:
  MeshSums(const AuxMesh<D>& mesh, const CubicSpline<D>& kernel)
      : mesh_(mesh),
        w_(kernel),
        bins_(mesh, kernel.support()),
        inv_h2_(1.0 / (kernel.h() * kernel.h())),
        norm_(CubicSpline<D>::normalisation(kernel.h())) {
    // The centres' coordinates per axis: coordinate k of the cell i steps along axis k from cell 0.
    for (int k = 0; k < D; ++k) {
      auto& x = centre_[static_cast<std::size_t>(k)];
      x.resize(static_cast<std::size_t>(mesh.cells(k)));
      for (int i = 0; i < mesh.cells(k); ++i)
        x[static_cast<std::size_t>(i)] =
            mesh.centre(static_cast<std::size_t>(i) * mesh.stride(k))[k];
    }
  }

  // Sorts the points (reals and ghosts) into the bins; the sums below then refer to them.
  void bin(const std::vector<Vec<D>>& x) { bins_.build(x); }
  std::size_t points() const { return bins_.order().size(); }

  // For the tests: run the portable loop even where the SSE2 one is available, or the SSE2 loop
  // where the AVX2 one is.
  void use_portable_loop(bool on) { portable_ = on; }
  void use_avx2_loop(bool on) { avx2_ = on && avx2_available(); }
  static bool avx2_available() {
#if defined(SPH_MESH_SUMS_AVX2)
    return cpu_has_avx2();
#else
    return false;
#endif
  }

  // out[c] = sum_b weight_b W(x_c - r_b), over the binned points.
  void sum(const std::vector<double>& weight, std::vector<double>& out) {
    bins_.sorted(weight, sorted_[0]);
    const Fields f = fields();
    out.assign(mesh_.size(), 0.0);
    for_each_cell([&](std::size_t c, const std::array<int, D>& ijk) {
#if defined(SPH_MESH_SUMS_AVX2)
      if (!portable_ && avx2_) {
        out[c] = sum_avx2(ijk, f);
        return;
      }
#endif
#if defined(__SSE2__)
      if (!portable_) {
        out[c] = sum_sse2(ijk, f);
        return;
      }
#endif
      out[c] = sum_portable(ijk, f);
    });
  }

  // out[c] = sum_b V_b (U_b - U_c) . grad W(x_c - r_b), V_b = m_b / rho_b, in one pass: with
  // S = sum V W, U_S = sum V W U, G = sum V U . grad W and G_1 = sum V grad W, it is
  // G - (U_S / S) . G_1. Centres without any point in their support get 0.
  void divergence(const std::vector<double>& m, const std::vector<double>& rho,
                  const std::vector<Vec<D>>& u, std::vector<double>& out) {
    divergence_and_sum(m, rho, u, nullptr, out, nullptr);
  }

  // The divergence above and, in the same pass, sum(weight) into `sum_out` (when both are given):
  // the kernel values are shared, so the second sum costs a multiply-add per candidate.
  void divergence_and_sum(const std::vector<double>& m, const std::vector<double>& rho,
                          const std::vector<Vec<D>>& u, const std::vector<double>* weight,
                          std::vector<double>& out, std::vector<double>* sum_out) {
    const bool with_sum = weight && sum_out;
    const auto& order = bins_.order();
    const std::size_t nt = order.size();
    // Sorted fields: the weight of the second sum, V, the velocity components; MeshBins::kPad
    // zeros after the last point, as the sorted coordinates.
    for (auto& f : sorted_) {
      f.resize(nt + MeshBins<D>::kPad);
      std::fill(f.begin() + static_cast<std::ptrdiff_t>(nt), f.end(), 0.0);
    }
#pragma omp parallel for schedule(static) if (nt >= kStreamingThreshold)
    for (std::size_t p = 0; p < nt; ++p) {
      const auto b = static_cast<std::size_t>(order[p]);
      sorted_[0][p] = with_sum ? (*weight)[b] : 0.0;
      sorted_[1][p] = m[b] / rho[b];
      for (int k = 0; k < D; ++k) sorted_[static_cast<std::size_t>(k) + 2][p] = u[b][k];
    }
    const Fields f = fields();
    out.assign(mesh_.size(), 0.0);
    if (with_sum) sum_out->assign(mesh_.size(), 0.0);
    for_each_cell([&](std::size_t c, const std::array<int, D>& ijk) {
      const Divergence d = with_sum ? divergence_at<true>(ijk, f) : divergence_at<false>(ijk, f);
      out[c] = d.div;
      if (with_sum) (*sum_out)[c] = d.sum;
    });
  }

 private:
  struct Divergence {
    double div = 0, sum = 0;
  };
  struct Fields;
  // The divergence at the centre of cell ijk with the fastest loop available (WithSum: and the
  // sum of the weight).
  template <bool WithSum>
  Divergence divergence_at(const std::array<int, D>& ijk, const Fields& f) const {
    if (portable_) return divergence_portable(ijk, f);
#if defined(SPH_MESH_SUMS_AVX2)
    if (avx2_) return divergence_avx2<WithSum>(ijk, f);
#endif
#if defined(__SSE2__)
    return divergence_sse2<WithSum>(ijk, f);
#else
    return divergence_portable(ijk, f);
#endif
  }

  // Calls f(c, ijk) for every cell c of the mesh (ijk its indices), in parallel over blocks of
  // consecutive cells, each centre's sum on one thread. Within a block the indices are stepped
  // along: AuxMesh::ijk's integer divisions for every cell cost as much as a tenth of sum().
  template <class F>
  void for_each_cell(F&& f) const {
    constexpr std::size_t kBlock = 64;
    const std::size_t n = mesh_.size(), blocks = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      const std::size_t c1 = std::min(n, (blk + 1) * kBlock);
      auto ijk = mesh_.ijk(blk * kBlock);
      for (std::size_t c = blk * kBlock; c < c1; ++c) {
        f(c, ijk);
        for (int k = 0; k < D && ++ijk[k] == mesh_.cells(k); ++k) ijk[k] = 0;
      }
    }
  }

  // The sorted arrays a centre's loop reads: positions x[k] (zero beyond D), the weight of the
  // sum, V and the velocity components u[k] (zero beyond D; the divergence only).
  struct Fields {
    std::array<const double*, 3> x, u;
    const double *wt, *vol;
  };
  Fields fields() const {
    Fields f;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t kk = k < D ? k : 0;
      f.x[k] = bins_.coord(static_cast<int>(kk)).data();
      f.u[k] = sorted_[kk + 2].data();
    }
    f.wt = sorted_[0].data();
    f.vol = sorted_[1].data();
    return f;
  }

  // The centre of cell ijk as three coordinates (zero beyond D).
  std::array<double, 3> centre3(const std::array<int, D>& ijk) const {
    std::array<double, 3> x{};
    for (int k = 0; k < D; ++k)
      x[static_cast<std::size_t>(k)] =
          centre_[static_cast<std::size_t>(k)][static_cast<std::size_t>(ijk[k])];
    return x;
  }

  double sum_portable(const std::array<int, D>& ijk, const Fields& f) const {
    const auto [c0, c1, c2] = centre3(ijk);
    const auto& w = w_;
    double s = 0;
    bins_.for_each_range(ijk, [&](std::int32_t p0, std::int32_t p1) {
#pragma omp simd reduction(+ : s)
      for (std::int32_t p = p0; p < p1; ++p) {
        const double r0 = c0 - f.x[0][p];
        const double r1 = D > 1 ? c1 - f.x[1][p] : 0.0;
        const double r2 = D > 2 ? c2 - f.x[2][p] : 0.0;
        s += f.wt[p] * w.value(std::sqrt(r0 * r0 + r1 * r1 + r2 * r2));
      }
    });
    return s;
  }

  Divergence divergence_portable(const std::array<int, D>& ijk, const Fields& f) const {
    const auto [c0, c1, c2] = centre3(ijk);
    const auto& w = w_;
    double den = 0, g = 0, n0 = 0, n1 = 0, n2 = 0, a0 = 0, a1 = 0, a2 = 0, ws = 0;
    bins_.for_each_range(ijk, [&](std::int32_t p0, std::int32_t p1) {
#pragma omp simd reduction(+ : den, g, n0, n1, n2, a0, a1, a2, ws)
      for (std::int32_t p = p0; p < p1; ++p) {
        const double r0 = c0 - f.x[0][p];
        const double r1 = D > 1 ? c1 - f.x[1][p] : 0.0;
        const double r2 = D > 2 ? c2 - f.x[2][p] : 0.0;
        const double r = std::sqrt(r0 * r0 + r1 * r1 + r2 * r2);
        const double wr = w.value(r);
        const double vol = f.vol[p];
        const double vw = vol * wr;
        ws += f.wt[p] * wr;
        // grad_x W(x - r_b) = (dW/dr / r) (x - r_b); zero beyond the support and at r = 0.
        const double fr = vol * w.derivative(r) / std::max(r, 1e-300);
        const double v0 = f.u[0][p], v1 = D > 1 ? f.u[1][p] : 0.0, v2 = D > 2 ? f.u[2][p] : 0.0;
        den += vw;
        n0 += vw * v0;
        n1 += vw * v1;
        n2 += vw * v2;
        g += fr * (r0 * v0 + r1 * v1 + r2 * v2);
        a0 += fr * r0;
        a1 += fr * r1;
        a2 += fr * r2;
      }
    });
    Divergence d;
    if (den > 0) d.div = g - (n0 * a0 + n1 * a1 + n2 * a2) / den;
    d.sum = ws;
    return d;
  }

#if defined(__SSE2__)
  // For two candidates at squared distances q2 (units of h): W / C in `wq` (C the normalisation of
  // eq. 2.4) and, when `gq` is given, (dW/dr / r) h^2 / C, the factor of the gradient
  // grad_x W(x - r_b) = (dW/dr / r) (x - r_b). The same branch-free form as CubicSpline::value
  // and derivative, W / C = (2 - q)_+^3 / 4 - (1 - q)_+^3; zero beyond q = 2 (also for far points
  // clamped into the outer bins, q as large as it gets, even infinite) and, for the gradient, at
  // q = 0 (dW/dr is zero there: no 0/0).
  // q and 1/q come from sqrtpd and divpd: the divider runs beside the multiply and add pipes, so
  // this is faster than an approximate reciprocal square root refined by Newton steps
  // (bench/results/history-sim.md).
  static void kernel2(__m128d q2, __m128d& wq, __m128d* gq) {
    const __m128d q = _mm_sqrt_pd(q2), zero = _mm_setzero_pd();
    const __m128d t = _mm_max_pd(_mm_sub_pd(_mm_set1_pd(2.0), q), zero);
    const __m128d s = _mm_max_pd(_mm_sub_pd(_mm_set1_pd(1.0), q), zero);
    const __m128d t2 = _mm_mul_pd(t, t), s2 = _mm_mul_pd(s, s);
    wq = _mm_sub_pd(_mm_mul_pd(_mm_set1_pd(0.25), _mm_mul_pd(t2, t)), _mm_mul_pd(s2, s));
    // dW/dr = (C / h) (3 (1 - q)_+^2 - 3/4 (2 - q)_+^2), and r = q h.
    if (gq)
      *gq = _mm_div_pd(
          _mm_sub_pd(_mm_mul_pd(_mm_set1_pd(3.0), s2), _mm_mul_pd(_mm_set1_pd(0.75), t2)),
          _mm_max_pd(q, _mm_set1_pd(1e-300)));
  }

  // Calls body(p, mask) for the candidates of the cell ijk four at a time: mask[0] for the lanes
  // p, p + 1, mask[1] for p + 2, p + 3, all ones but for lanes beyond the end of a range (the
  // arrays' MeshBins::kPad keeps those reads inside them).
  template <class F>
  void for_each_quad(const std::array<int, D>& ijk, F&& body) const {
    alignas(16) static constexpr std::uint64_t kMask[4][4] = {{~0ULL, 0, 0, 0},
                                                              {~0ULL, ~0ULL, 0, 0},
                                                              {~0ULL, ~0ULL, ~0ULL, 0},
                                                              {~0ULL, ~0ULL, ~0ULL, ~0ULL}};
    bins_.for_each_range(ijk, [&](std::int32_t p0, std::int32_t p1) {
      for (std::int32_t p = p0; p < p1; p += 4) {
        const std::uint64_t* m = kMask[std::min(p1 - p, 4) - 1];
        const __m128d mask[2] = {
            _mm_castsi128_pd(_mm_load_si128(reinterpret_cast<const __m128i*>(m))),
            _mm_castsi128_pd(_mm_load_si128(reinterpret_cast<const __m128i*>(m + 2)))};
        body(p, mask);
      }
    });
  }

  // The squared distances (units of h) and the distance vector from two candidates to the centre.
  __m128d q2_of(const std::array<double, 3>& c, const Fields& f, std::int32_t p,
                __m128d (&r)[3]) const {
    for (int k = 0; k < D; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      r[kk] = _mm_sub_pd(_mm_set1_pd(c[kk]), _mm_loadu_pd(f.x[kk] + p));
    }
    __m128d r2 = _mm_mul_pd(r[0], r[0]);  // not 0 + r0^2: without -ffast-math that is an add
    for (int k = 1; k < D; ++k)
      r2 = _mm_add_pd(r2,
                      _mm_mul_pd(r[static_cast<std::size_t>(k)], r[static_cast<std::size_t>(k)]));
    return _mm_mul_pd(r2, _mm_set1_pd(inv_h2_));
  }

  static double lanes_sum(__m128d v) { return _mm_cvtsd_f64(_mm_add_sd(v, _mm_unpackhi_pd(v, v))); }
  // The four lanes of a sum, lanes 0, 1 in lo and 2, 3 in hi: (l0 + l2) + (l1 + l3).
  static double lanes_sum(const __m128d (&v)[2]) { return lanes_sum(_mm_add_pd(v[0], v[1])); }

  double sum_sse2(const std::array<int, D>& ijk, const Fields& f) const {
    const auto c = centre3(ijk);
    __m128d s[2] = {_mm_setzero_pd(), _mm_setzero_pd()};
    for_each_quad(ijk, [&](std::int32_t p, const __m128d(&mask)[2]) {
      for (int l = 0; l < 2; ++l) {
        const std::int32_t q = p + 2 * l;
        __m128d r[3];
        __m128d wq;
        kernel2(q2_of(c, f, q, r), wq, nullptr);
        s[l] = _mm_add_pd(s[l], _mm_mul_pd(_mm_and_pd(_mm_loadu_pd(f.wt + q), mask[l]), wq));
      }
    });
    return norm_ * lanes_sum(s);
  }

  // WithSum: also the sum of the weight (skipped, with its load, for divergence() alone).
  template <bool WithSum>
  Divergence divergence_sse2(const std::array<int, D>& ijk, const Fields& f) const {
    const auto c = centre3(ijk);
    // The sums of the portable loop without the constant factors C (of W) and C / h^2 (of
    // dW/dr / r), applied once at the end.
    // Lanes 0, 1 in [0], 2, 3 in [1] (for_each_quad).
    const __m128d z = _mm_setzero_pd();
    __m128d den[2] = {z, z}, g[2] = {z, z}, ws[2] = {z, z};
    __m128d n[3][2] = {{z, z}, {z, z}, {z, z}}, a[3][2] = {{z, z}, {z, z}, {z, z}};
    for_each_quad(ijk, [&](std::int32_t p, const __m128d(&mask)[2]) {
      for (int l = 0; l < 2; ++l) {
        const std::int32_t q = p + 2 * l;
        __m128d r[3];
        __m128d wq, gq;
        kernel2(q2_of(c, f, q, r), wq, &gq);
        const __m128d vol = _mm_and_pd(_mm_loadu_pd(f.vol + q), mask[l]);
        const __m128d vw = _mm_mul_pd(vol, wq), fr = _mm_mul_pd(vol, gq);
        if constexpr (WithSum)
          ws[l] = _mm_add_pd(ws[l], _mm_mul_pd(_mm_and_pd(_mm_loadu_pd(f.wt + q), mask[l]), wq));
        den[l] = _mm_add_pd(den[l], vw);
        __m128d ru;  // (x_c - r_b) . U_b
        for (int k = 0; k < D; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          const __m128d v = _mm_loadu_pd(f.u[kk] + q);
          n[kk][l] = _mm_add_pd(n[kk][l], _mm_mul_pd(vw, v));
          a[kk][l] = _mm_add_pd(a[kk][l], _mm_mul_pd(fr, r[kk]));
          ru = k == 0 ? _mm_mul_pd(r[kk], v) : _mm_add_pd(ru, _mm_mul_pd(r[kk], v));
        }
        g[l] = _mm_add_pd(g[l], _mm_mul_pd(fr, ru));
      }
    });
    return finish_divergence(den, g, ws, n, a);
  }
  // The divergence and the sum from the four lanes of the SSE2 (and AVX2) loops' sums.
  Divergence finish_divergence(const __m128d (&den)[2], const __m128d (&g)[2],
                               const __m128d (&ws)[2], const __m128d (&n)[3][2],
                               const __m128d (&a)[3][2]) const {
    Divergence d;
    const double s = lanes_sum(den);
    if (s > 0) {
      double na = 0;
      for (int k = 0; k < D; ++k)
        na += lanes_sum(n[static_cast<std::size_t>(k)]) * lanes_sum(a[static_cast<std::size_t>(k)]);
      // C cancels in U_S / S; G and G_1 carry C / h^2.
      d.div = norm_ * inv_h2_ * (lanes_sum(g) - na / s);
    }
    d.sum = norm_ * lanes_sum(ws);
    return d;
  }
#endif

#if defined(SPH_MESH_SUMS_AVX2)
  // The SSE2 loops in one register of four lanes where the processor has AVX2 (chosen at run
  // time): the same operations on the same lanes, so the sums have the same bits. Lanes beyond a
  // range carry zeros (masked weights; adding a zero to a sum that started at +0 changes nothing),
  // and the arrays' MeshBins::kPad keeps their reads inside them. No FMA: the products are rounded
  // as in SSE2.
  [[gnu::target("avx2")]] static void kernel4(__m256d q2, __m256d& wq, __m256d* gq) {
    const __m256d q = _mm256_sqrt_pd(q2), zero = _mm256_setzero_pd();
    const __m256d t = _mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(2.0), q), zero);
    const __m256d s = _mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), q), zero);
    const __m256d t2 = _mm256_mul_pd(t, t), s2 = _mm256_mul_pd(s, s);
    wq = _mm256_sub_pd(_mm256_mul_pd(_mm256_set1_pd(0.25), _mm256_mul_pd(t2, t)),
                       _mm256_mul_pd(s2, s));
    if (gq)
      *gq = _mm256_div_pd(_mm256_sub_pd(_mm256_mul_pd(_mm256_set1_pd(3.0), s2),
                                        _mm256_mul_pd(_mm256_set1_pd(0.75), t2)),
                          _mm256_max_pd(q, _mm256_set1_pd(1e-300)));
  }
  // The four lanes of v as the SSE2 loops keep them: lanes 0, 1 in [0], 2, 3 in [1].
  struct Halves {
    __m128d v[2];
  };
  [[gnu::target("avx2")]] static Halves halves(__m256d v) {
    return {{_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1)}};
  }
  // The lanes p .. p + 3 that lie before p1.
  [[gnu::target("avx2")]] static __m256d mask4(std::int32_t p, std::int32_t p1) {
    const __m256i lane = _mm256_add_epi64(_mm256_set1_epi64x(p), _mm256_set_epi64x(3, 2, 1, 0));
    return _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(p1), lane));
  }
  [[gnu::target("avx2")]] __m256d q2_of4(const std::array<double, 3>& c, const Fields& f,
                                         std::int32_t p, __m256d (&r)[3]) const {
    for (int k = 0; k < D; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      r[kk] = _mm256_sub_pd(_mm256_set1_pd(c[kk]), _mm256_loadu_pd(f.x[kk] + p));
    }
    __m256d r2 = _mm256_mul_pd(r[0], r[0]);
    for (int k = 1; k < D; ++k)
      r2 = _mm256_add_pd(
          r2, _mm256_mul_pd(r[static_cast<std::size_t>(k)], r[static_cast<std::size_t>(k)]));
    return _mm256_mul_pd(r2, _mm256_set1_pd(inv_h2_));
  }

  [[gnu::target("avx2")]] double sum_avx2(const std::array<int, D>& ijk, const Fields& f) const {
    const auto c = centre3(ijk);
    __m256d s = _mm256_setzero_pd();
    const std::int64_t b = bins_.bin_of_cell(ijk);
    for (std::size_t row = 0; row < bins_.rows(); ++row) {
      const auto [p0, p1] = bins_.range(b, row);
      for (std::int32_t p = p0; p < p1; p += 4) {
        __m256d r[3];
        __m256d wq;
        kernel4(q2_of4(c, f, p, r), wq, nullptr);
        s = _mm256_add_pd(
            s, _mm256_mul_pd(_mm256_and_pd(_mm256_loadu_pd(f.wt + p), mask4(p, p1)), wq));
      }
    }
    return norm_ * lanes_sum(halves(s).v);
  }

  template <bool WithSum>
  [[gnu::target("avx2")]] Divergence divergence_avx2(const std::array<int, D>& ijk,
                                                     const Fields& f) const {
    const auto c = centre3(ijk);
    __m256d den = _mm256_setzero_pd(), g = den, ws = den;
    __m256d n[3] = {den, den, den}, a[3] = {den, den, den};
    const std::int64_t b = bins_.bin_of_cell(ijk);
    for (std::size_t row = 0; row < bins_.rows(); ++row) {
      const auto [p0, p1] = bins_.range(b, row);
      for (std::int32_t p = p0; p < p1; p += 4) {
        __m256d r[3];
        __m256d wq, gq;
        kernel4(q2_of4(c, f, p, r), wq, &gq);
        const __m256d mask = mask4(p, p1);
        const __m256d vol = _mm256_and_pd(_mm256_loadu_pd(f.vol + p), mask);
        const __m256d vw = _mm256_mul_pd(vol, wq), fr = _mm256_mul_pd(vol, gq);
        if constexpr (WithSum)
          ws = _mm256_add_pd(ws, _mm256_mul_pd(_mm256_and_pd(_mm256_loadu_pd(f.wt + p), mask), wq));
        den = _mm256_add_pd(den, vw);
        __m256d ru;  // (x_c - r_b) . U_b
        for (int k = 0; k < D; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          const __m256d v = _mm256_loadu_pd(f.u[kk] + p);
          n[kk] = _mm256_add_pd(n[kk], _mm256_mul_pd(vw, v));
          a[kk] = _mm256_add_pd(a[kk], _mm256_mul_pd(fr, r[kk]));
          ru = k == 0 ? _mm256_mul_pd(r[kk], v) : _mm256_add_pd(ru, _mm256_mul_pd(r[kk], v));
        }
        g = _mm256_add_pd(g, _mm256_mul_pd(fr, ru));
      }
    }
    const __m128d z = _mm_setzero_pd();
    __m128d n2[3][2] = {{z, z}, {z, z}, {z, z}}, a2[3][2] = {{z, z}, {z, z}, {z, z}};
    for (std::size_t k = 0; k < 3; ++k) {
      const Halves hn = halves(n[k]), ha = halves(a[k]);
      n2[k][0] = hn.v[0];
      n2[k][1] = hn.v[1];
      a2[k][0] = ha.v[0];
      a2[k][1] = ha.v[1];
    }
    return finish_divergence(halves(den).v, halves(g).v, halves(ws).v, n2, a2);
  }
#endif

  const AuxMesh<D>& mesh_;
  CubicSpline<D> w_;
  MeshBins<D> bins_;
  double inv_h2_, norm_;
  bool portable_ = false;
  bool avx2_ = avx2_available();
  std::array<std::vector<double>, D> centre_;      // centre coordinates per axis
  std::array<std::vector<double>, D + 2> sorted_;  // per-point fields in bin order
};

}  // namespace sph
