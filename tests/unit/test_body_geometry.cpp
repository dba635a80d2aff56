// The solid bodies on the auxiliary mesh (sim/body_geometry.hpp) and in the solver
// (sim/bodies.hpp): the cut-cell Poisson problem with a circular hole against a manufactured
// solution at two resolutions (the order of the method), the geometry's fractions, and the bodies'
// pose and boundary particles.
#include "sim/body_geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

namespace sph {
namespace {

constexpr double kPi = std::numbers::pi;

// phi(r) = cos(pi (r - R) / W) for R <= r <= R + W, -1 beyond: zero normal derivative on the hole
// r = R and constant near the box's sides (Neumann there too); q = phi'' + phi' / r.
struct Manufactured {
  Vec<2> c{0.5, 0.5};
  double R = 0.2, W = 0.25;
  double phi(const Vec<2>& x) const {
    const double r = (x - c).norm();
    return r >= R + W ? -1.0 : std::cos(kPi * (r - R) / W);
  }
  double q(const Vec<2>& x) const {
    const double r = (x - c).norm();
    if (r >= R + W || r < R) return 0.0;
    const double k = kPi / W;
    return -k * k * std::cos(k * (r - R)) - k * std::sin(k * (r - R)) / r;
  }
  double distance(const Vec<2>& x) const { return R - (x - c).norm(); }  // solid inside the hole
};

struct HoleErrors {
  double max = 0, l2 = 0, surface = 0;  // max, volume-weighted L2, max at the hole's surface
};

// The errors of the cut-cell solution on n x n cells; the surface error is that of the mesh's
// interpolation (AuxMesh::interpolate with the geometry) at 256 points of the circle. `cell_mean`:
// a cut cell's right-hand side is the mean of q over its fluid part (16 x 16 samples), the
// source the divergence-theorem form of sim/body_divergence.hpp gives the projection; otherwise q
// at the cell centre (or the nearest surface point), a first-order source in the cut cells.
HoleErrors hole_errors(int n, bool cell_mean = false) {
  const Manufactured m;
  Box<2> box;
  AuxMesh<2> mesh(box, 1.0 / n, {false, false});
  const MeshGeometry<2> g = solid_geometry<2>(mesh, [&](const Vec<2>& x) {
    return -m.distance(x);  // negative inside the solid
  });
  PoissonSolver<2> solver(mesh);
  solver.set_constant_coefficient(1.0);
  solver.set_geometry(g);
  std::vector<double> q(mesh.size(), 0.0), phi(mesh.size(), 0.0);
  // The right-hand side at the centroid of a cut cell's fluid part is not known to the solver;
  // the cell centre (or, inside the hole, the nearest surface point) stands for it.
  const double h = 1.0 / n;
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    Vec<2> x = mesh.centre(c);
    if (cell_mean && g.kind_of(c) == CellKind::Fluid && g.volume_of(c) < 1.0) {
      double sum = 0;
      int count = 0;
      for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j) {
          const Vec<2> y = x + h * Vec<2>((i + 0.5) / 16 - 0.5, (j + 0.5) / 16 - 0.5);
          if (m.distance(y) > 0) continue;
          sum += m.q(y);
          ++count;
        }
      q[c] = count > 0 ? sum / count : 0.0;
      continue;
    }
    if (m.distance(x) > 0) x = m.c + m.R * (x - m.c).normalized();
    q[c] = m.q(x);
  }
  solver.solve(q, phi);
  // Compare up to the constant: both with zero volume-weighted mean over the fluid.
  double mean_exact = 0, vol = 0;
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    if (g.kind_of(c) != CellKind::Fluid) continue;
    mean_exact += g.volume_of(c) * m.phi(mesh.centre(c));
    vol += g.volume_of(c);
  }
  mean_exact /= vol;
  double max_err = 0, l2 = 0;
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    if (g.kind_of(c) != CellKind::Fluid) continue;
    const double e = phi[c] - (m.phi(mesh.centre(c)) - mean_exact);
    max_err = std::max(max_err, std::abs(e));
    l2 += g.volume_of(c) * e * e;
  }
  mesh.set_geometry(g);
  double surface = 0;
  for (int k = 0; k < 256; ++k) {
    const double a = 2.0 * kPi * k / 256;
    const Vec<2> x = m.c + m.R * Vec<2>(std::cos(a), std::sin(a));
    surface = std::max(surface, std::abs(mesh.interpolate(phi, x) - (m.phi(x) - mean_exact)));
  }
  return {max_err, std::sqrt(l2 / vol), surface};
}

TEST(BodyGeometry, CircularHoleManufacturedSolutionConverges) {
  // Cut cells converge irregularly (the cut pattern changes with the mesh): the two resolutions are
  // a factor 4 apart.
  const auto [max80, l2_80, surface80] = hole_errors(80);  // q at the cells' centres
  const auto [max320, l2_320, surface320] = hole_errors(320);
  const double order_max = 0.5 * std::log2(max80 / max320),
               order_l2 = 0.5 * std::log2(l2_80 / l2_320);
  RecordProperty("order_max", std::to_string(order_max));
  RecordProperty("order_l2", std::to_string(order_l2));
  std::printf(
      "circular hole: max error %.3g -> %.3g (order %.2f), L2 %.3g -> %.3g (order %.2f), "
      "surface %.3g -> %.3g\n",
      max80, max320, order_max, l2_80, l2_320, order_l2, surface80, surface320);
  // First order in the cut cells (fluxes at the full faces' centres), at least that overall.
  EXPECT_GT(order_max, 1.0);
  EXPECT_GT(order_l2, 1.0);
  EXPECT_LT(max320, 0.01);
  // The pressure on the surface (what the body's forces and the cylinder's dp see) with each cut
  // cell's source the mean over its fluid part: measured n = 80 -> 320, the max surface error
  // 0.0297 -> 0.00417 (order 1.42) with the centre-sampled source, 0.00642 -> 0.000647 (order
  // 1.66) with the cell mean: the centre-sampled source is the larger part of the error.
  const double mean80 = hole_errors(80, true).surface, mean320 = hole_errors(320, true).surface;
  const double order_surface = 0.5 * std::log2(mean80 / mean320);
  RecordProperty("order_surface_cell_mean", std::to_string(order_surface));
  std::printf("hole surface max error with the cell-mean source %.3g -> %.3g (order %.2f)\n",
              mean80, mean320, order_surface);
  EXPECT_GT(order_surface, 1.5);
  EXPECT_LT(mean320, surface320 / 3.0);
  EXPECT_LT(mean320, 1e-3);
}

// The largest errors, at 256 points of the hole's surface, of a field sampled at the cell centres
// and read there by AuxMesh::interpolate (the Solid corners dropped: a constant continuation into
// the body) and by AuxMesh::fitted_value (a linear fit of the full cells).
template <class F>
std::pair<double, double> surface_read_errors(int n, F f) {
  const Manufactured m;
  AuxMesh<2> mesh(Box<2>{}, 1.0 / n, {false, false});
  mesh.set_geometry(solid_geometry<2>(mesh, [&](const Vec<2>& x) { return -m.distance(x); }));
  std::vector<double> v(mesh.size());
  for (std::size_t c = 0; c < mesh.size(); ++c) v[c] = f(mesh.centre(c));
  double interpolated = 0, fitted = 0;
  for (int k = 0; k < 256; ++k) {
    const double a = 2.0 * kPi * (k + 0.5) / 256;
    const Vec<2> x = m.c + m.R * Vec<2>(std::cos(a), std::sin(a));
    interpolated = std::max(interpolated, std::abs(mesh.interpolate(v, x) - f(x)));
    fitted = std::max(fitted, std::abs(mesh.fitted_value(v, x) - f(x)));
  }
  return {interpolated, fitted};
}

// The pressure at a no-slip surface has a normal derivative (dp/dn = rho nu (lap u).n): read on
// the surface from the cells, the constant continuation is first order, the linear fit exact for
// a linear field and about second order for a smooth one (what the cylinder's dp takes,
// cases/cylinder.cpp).
TEST(BodyGeometry, SurfaceValueOfAFieldWithANormalDerivative) {
  const auto linear = [](const Vec<2>& x) { return 1.0 + 3.0 * x[0] - 2.0 * x[1]; };
  const auto [interpolated, fitted] = surface_read_errors(40, linear);
  std::printf("linear field on the surface, n = 40: interpolate %.3g, fitted_value %.3g\n",
              interpolated, fitted);
  EXPECT_LT(fitted, 1e-10);
  EXPECT_GT(interpolated, 0.1 / 40);  // about |grad f| dx / 2
  const auto smooth = [](const Vec<2>& x) { return std::sin(3.0 * x[0]) * std::cos(2.0 * x[1]); };
  const auto [i40, f40] = surface_read_errors(40, smooth);
  const auto [i160, f160] = surface_read_errors(160, smooth);
  const double order_interpolated = 0.5 * std::log2(i40 / i160);
  const double order_fitted = 0.5 * std::log2(f40 / f160);
  std::printf(
      "smooth field, n = 40 -> 160: interpolate %.3g -> %.3g (order %.2f), fitted_value "
      "%.3g -> %.3g (order %.2f)\n",
      i40, i160, order_interpolated, f40, f160, order_fitted);
  EXPECT_LT(order_interpolated, 1.3);
  EXPECT_GT(order_fitted, 1.4);  // measured 1.51 (the cut pattern changes with n), 0.63
  EXPECT_LT(f160, i160 / 10.0);
}

TEST(BodyGeometry, FractionsOfAStraightCut) {
  Box<2> box;
  AuxMesh<2> mesh(box, 0.25, {false, false});
  // Solid where x < 0.3: the first column of cells is solid, the second (0.25 to 0.5) 80 % fluid.
  const MeshGeometry<2> g = solid_geometry<2>(mesh, [](const Vec<2>& x) { return x[0] - 0.3; });
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    const int i = mesh.ijk(c)[0];
    if (i == 0) {
      EXPECT_EQ(g.kind_of(c), CellKind::Solid);
      EXPECT_NEAR(g.aperture_of(0, c), 0.0, 1e-12);  // its high x face is the cut
    } else if (i == 1) {
      EXPECT_EQ(g.kind_of(c), CellKind::Fluid);
      EXPECT_NEAR(g.volume_of(c), 0.8, 1e-12);
      EXPECT_NEAR(g.aperture_of(1, c), 0.8, 1e-12);  // the high y face
      EXPECT_NEAR(g.aperture_of(0, c), 1.0, 1e-12);
    } else {
      EXPECT_NEAR(g.volume_of(c), 1.0, 1e-12);
    }
  }
  // All solid: every cell Solid.
  const MeshGeometry<2> s = solid_geometry<2>(mesh, [](const Vec<2>&) { return -1.0; });
  for (std::size_t c = 0; c < mesh.size(); ++c) EXPECT_EQ(s.kind_of(c), CellKind::Solid);
}

TEST(Bodies, PoseIntegratesTheMotion) {
  BodyParams<2> b;
  b.shape = BodyShape::Circle;
  b.radius = 0.1;
  b.centre = Vec<2>(0.5, 0.5);
  b.velocity = [](double t) { return Vec<2>(0.2 * std::cos(2.0 * t), 0.0); };
  b.angular_velocity = [](double) { return 1.5; };
  const BodyPose<2> p = body_pose(b, 1.3);
  EXPECT_NEAR(p.displacement[0], 0.1 * std::sin(2.6), 1e-10);
  EXPECT_NEAR(p.displacement[1], 0.0, 1e-14);
  EXPECT_NEAR(p.angle, 1.5 * 1.3, 1e-12);
  // The distance follows the body; a point on the moved circle is on the surface.
  const Vec<2> x = b.centre + p.displacement + Vec<2>(0.0, 0.1);
  EXPECT_NEAR(body_distance(b, p, x), 0.0, 1e-12);
  EXPECT_EQ(body_pose(b, 1.3).displacement, p.displacement);  // a function of t alone
}

TEST(Bodies, BoundaryParticlesFillTheKernelDepth) {
  SolverParams<2> params;
  params.h = 0.013;
  BodyParams<2> b;
  b.shape = BodyShape::Rectangle;
  b.centre = Vec<2>(0.5, 0.5);
  b.size = Vec<2>(0.2, 0.3);
  params.bodies.push_back(b);
  CubicSpline<2> kernel(params.h);
  Bodies<2> bodies(params, kernel);
  bodies.setup(0.01, 0.0);
  // Lattice points inside the rectangle within 2h = 0.026 of its surface: the 20 x 30 points
  // less the (20 - 2*2) x (30 - 2*2) deeper than 2 rows... here 0.026 covers 3 rows (0.005,
  // 0.015, 0.025 deep).
  EXPECT_EQ(bodies.particles().size(), 20u * 30u - 14u * 24u);
  for (const auto& x : bodies.particles().r) {
    const double d = body_distance(b, BodyPose<2>{}, x);
    EXPECT_LT(d, 0.0);
    EXPECT_GE(d, -kernel.support());
  }
}

}  // namespace
}  // namespace sph
