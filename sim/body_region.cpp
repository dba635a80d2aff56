#include "body_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph {

namespace {

// The lattice's nodes: flat index <-> multi-index, first axis fastest.
template <int D>
struct Lattice {
  std::array<long, D> n{};
  long size() const {
    long t = 1;
    for (int k = 0; k < D; ++k) t *= n[k];
    return t;
  }
  std::array<long, D> unflat(long q) const {
    std::array<long, D> i{};
    for (int k = 0; k < D; ++k) {
      i[k] = q % n[k];
      q /= n[k];
    }
    return i;
  }
  long flat(const std::array<long, D>& i) const {
    long q = 0;
    for (int k = D - 1; k >= 0; --k) q = q * n[k] + i[k];
    return q;
  }
};

// The surface point on the segment from a (inside == ina) to b: bisection of the indicator, the
// end kept on the inside.
template <int D>
Vec<D> bisect(const std::function<bool(const Vec<D>&)>& inside, Vec<D> a, bool ina, Vec<D> b,
              double tolerance) {
  Vec<D> in = ina ? a : b, out = ina ? b : a;
  while ((in - out).norm() > tolerance) {
    const Vec<D> m = 0.5 * (in + out);
    (inside(m) ? in : out) = m;
  }
  return in;
}

// The distance from y to the segment [a, b].
template <int D>
double segment_distance(const Vec<D>& y, const Vec<D>& a, const Vec<D>& b) {
  const Vec<D> e = b - a;
  const double len2 = e.squaredNorm();
  const double t = len2 > 0 ? std::clamp((y - a).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (y - (a + t * e)).norm();
}

// 2-D: the segments of marching squares, as pairs of surface-point indices, from the points on
// the lattice's edges (edge_point[node * 2 + axis], -1 where the edge does not cross).
std::vector<std::array<long, 2>> squares(const Lattice<2>& lat, const std::vector<long>& edge) {
  std::vector<std::array<long, 2>> seg;
  for (long j = 0; j + 1 < lat.n[1]; ++j)
    for (long i = 0; i + 1 < lat.n[0]; ++i) {
      const long c = lat.flat({i, j});
      // Counter-clockwise: bottom, right, top, left.
      const long e[4] = {edge[2 * c], edge[2 * lat.flat({i + 1, j}) + 1],
                         edge[2 * lat.flat({i, j + 1})], edge[2 * c + 1]};
      long pts[4];
      int m = 0;
      for (long p : e)
        if (p >= 0) pts[m++] = p;
      for (int q = 0; q + 1 < m; q += 2) seg.push_back({pts[q], pts[q + 1]});
    }
  return seg;
}

// 2-D: the loops of the segments (each surface point has two segments when the region lies
// inside the lattice; an open chain ends where it leaves it).
std::vector<std::vector<Vec<2>>> loops(const std::vector<Vec<2>>& pts,
                                       const std::vector<std::array<long, 2>>& seg) {
  std::vector<std::array<long, 2>> next(pts.size(), {-1, -1});
  for (const auto& s : seg)
    for (int e = 0; e < 2; ++e) {
      auto& slot = next[static_cast<std::size_t>(s[e])];
      (slot[0] < 0 ? slot[0] : slot[1]) = s[1 - e];
    }
  std::vector<char> seen(pts.size(), 0);
  std::vector<std::vector<Vec<2>>> out;
  for (std::size_t start = 0; start < pts.size(); ++start) {
    if (seen[start] || next[start][0] < 0) continue;
    out.emplace_back();
    long prev = -1, cur = static_cast<long>(start);
    while (cur >= 0 && !seen[static_cast<std::size_t>(cur)]) {
      seen[static_cast<std::size_t>(cur)] = 1;
      out.back().push_back(pts[static_cast<std::size_t>(cur)]);
      const auto& nx = next[static_cast<std::size_t>(cur)];
      const long step = nx[0] != prev ? nx[0] : nx[1];
      prev = cur;
      cur = step;
    }
  }
  return out;
}

}  // namespace

template <int D>
RegionDistance<D>::RegionDistance(const std::function<bool(const Vec<D>&)>& inside,
                                  const Box<D>& box, double spacing, double band)
    : lo_(box.lo), s_(spacing), band_(band) {
  Lattice<D> lat;
  for (int k = 0; k < D; ++k)
    lat.n[k] = std::max(2L, static_cast<long>(std::floor(box.extent()[k] / s_)) + 1);
  n_ = lat.n;
  const long total = lat.size();
  auto node = [&](long q) {
    const auto i = lat.unflat(q);
    Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = lo_[k] + s_ * static_cast<double>(i[k]);
    return x;
  };
  std::vector<char> in(static_cast<std::size_t>(total));
  bounds_.lo = Vec<D>::Constant(std::numeric_limits<double>::infinity());
  bounds_.hi = -bounds_.lo;
  long count = 0;
  for (long q = 0; q < total; ++q) {
    const Vec<D> x = node(q);
    in[static_cast<std::size_t>(q)] = inside(x) ? 1 : 0;
    if (!in[static_cast<std::size_t>(q)]) continue;
    ++count;
    centroid_ += x;
    bounds_.lo = bounds_.lo.cwiseMin(x);
    bounds_.hi = bounds_.hi.cwiseMax(x);
  }
  empty_ = count == 0;
  if (empty_) return;
  centroid_ /= static_cast<double>(count);
  // The surface points on the lattice's edges.
  std::vector<Vec<D>> pts;
  std::vector<long> edge(static_cast<std::size_t>(total * D), -1);
  for (long q = 0; q < total; ++q) {
    const auto i = lat.unflat(q);
    for (int k = 0; k < D; ++k) {
      if (i[k] + 1 >= lat.n[k]) continue;
      auto j = i;
      ++j[k];
      const long r = lat.flat(j);
      const bool a = in[static_cast<std::size_t>(q)], b = in[static_cast<std::size_t>(r)];
      if (a == b) continue;
      edge[static_cast<std::size_t>(q * D + k)] = static_cast<long>(pts.size());
      pts.push_back(bisect<D>(inside, node(q), a, node(r), 1e-12 * s_));
      bounds_.lo = bounds_.lo.cwiseMin(pts.back());
      bounds_.hi = bounds_.hi.cwiseMax(pts.back());
    }
  }
  // The surface's elements: segments in 2-D, points otherwise.
  std::vector<std::array<long, 2>> seg;
  if constexpr (D == 2) {
    seg = squares(lat, edge);
    outlines_ = loops(pts, seg);
  } else {
    for (std::size_t p = 0; p < pts.size(); ++p)
      seg.push_back({static_cast<long>(p), static_cast<long>(p)});
  }
  // Buckets of side >= band + 2 s (an element within band of a node has an end point in the
  // node's bucket or a neighbouring one).
  const long nodes_per_bucket = static_cast<long>(std::ceil(band_ / s_)) + 2;
  Lattice<D> buckets;
  for (int k = 0; k < D; ++k) buckets.n[k] = lat.n[k] / nodes_per_bucket + 1;
  auto bucket_of = [&](const Vec<D>& x) {
    std::array<long, D> b{};
    for (int k = 0; k < D; ++k)
      b[k] = std::clamp(static_cast<long>(std::floor((x[k] - lo_[k]) / s_)) / nodes_per_bucket, 0L,
                        buckets.n[k] - 1);
    return b;
  };
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(buckets.size()));
  for (std::size_t e = 0; e < seg.size(); ++e)
    for (int end = 0; end < 2; ++end) {
      auto& m = members[static_cast<std::size_t>(
          buckets.flat(bucket_of(pts[static_cast<std::size_t>(seg[e][end])])))];
      if (m.empty() || m.back() != e) m.push_back(e);
    }
  value_.assign(static_cast<std::size_t>(total), 0.0);
  for (long q = 0; q < total; ++q) {
    const Vec<D> x = node(q);
    const auto b = bucket_of(x);
    double d = band_;
    long around = 1;
    for (int k = 0; k < D; ++k) around *= 3;
    for (long o = 0; o < around; ++o) {
      std::array<long, D> c = b;
      long rem = o;
      bool valid = true;
      for (int k = 0; k < D; ++k) {
        c[k] += rem % 3 - 1;
        rem /= 3;
        valid = valid && c[k] >= 0 && c[k] < buckets.n[k];
      }
      if (!valid) continue;
      for (std::size_t e : members[static_cast<std::size_t>(buckets.flat(c))])
        d = std::min(d, segment_distance<D>(x, pts[static_cast<std::size_t>(seg[e][0])],
                                            pts[static_cast<std::size_t>(seg[e][1])]));
    }
    const bool inner = in[static_cast<std::size_t>(q)];
    value_[static_cast<std::size_t>(q)] = inner ? -d : d;
    if (inner) depth_ = std::max(depth_, d);
  }
}

template <int D>
double RegionDistance<D>::operator()(const Vec<D>& x) const {
  // Multilinear interpolation in the lattice cell of x; beyond the lattice, outside by at least
  // the band.
  std::array<long, D> i0{};
  Vec<D> f;
  double outside = 0;
  for (int k = 0; k < D; ++k) {
    const double u = (x[k] - lo_[k]) / s_;
    const double top = static_cast<double>(n_[k] - 1);
    if (u < 0 || u > top) outside += std::pow(s_ * std::max(-u, u - top), 2);
    const double c = std::clamp(u, 0.0, top);
    i0[k] = std::min(static_cast<long>(std::floor(c)), n_[k] - 2);
    f[k] = c - static_cast<double>(i0[k]);
  }
  if (outside > 0) return band_ + std::sqrt(outside);
  double v = 0;
  for (int corner = 0; corner < (1 << D); ++corner) {
    double w = 1;
    long q = 0, stride = 1;
    for (int k = 0; k < D; ++k) {
      const int up = (corner >> k) & 1;
      w *= up ? f[k] : 1.0 - f[k];
      q += (i0[k] + up) * stride;
      stride *= n_[k];
    }
    if (w != 0.0) v += w * value_[static_cast<std::size_t>(q)];
  }
  return v;
}

template class RegionDistance<1>;
template class RegionDistance<2>;
template class RegionDistance<3>;

}  // namespace sph
