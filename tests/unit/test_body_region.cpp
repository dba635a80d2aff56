// Region bodies (sim/body_region.hpp): the sampled signed distance against the exact one of a
// circle (its order in the lattice spacing), the cut cells it gives against the circle's, the
// boundary particles, the outlines and a rotated pose.
#include "sim/bodies.hpp"
#include "sim/body_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

namespace sph {
namespace {

const Vec<2> kCentre(0.2, 0.2);
constexpr double kRadius = 0.05;

RegionDistance<2> disc(double s, double band, const Vec<2>& centre = kCentre) {
  Box<2> box;
  box.lo = Vec<2>(0.0, 0.0);
  box.hi = Vec<2>(0.41, 0.41);
  return RegionDistance<2>(
      [&](const Vec<2>& x) { return (x - centre).squaredNorm() < kRadius * kRadius; }, box, s,
      band);
}

// The largest error of the sampled distance within `band` of the circle, on a fine probe lattice.
double max_error(const RegionDistance<2>& r, double band) {
  double e = 0;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j) {
      const Vec<2> x = kCentre + Vec<2>(-0.09 + 0.18 * i / 400.0, -0.09 + 0.18 * j / 400.0);
      const double exact = (x - kCentre).norm() - kRadius;
      if (std::abs(exact) < 0.8 * band) e = std::max(e, std::abs(r(x) - exact));
    }
  return e;
}

TEST(RegionBody, DistanceIsSecondOrderInTheSpacing) {
  const double band = 0.04;
  const double e1 = max_error(disc(0.0025, band), band);
  const double e2 = max_error(disc(0.00125, band), band);
  EXPECT_LT(e1, 2e-4);  // dx / 4 for dx = 0.01: well below the lattice spacing
  EXPECT_GT(e1 / e2, 3.0) << e1 << " " << e2;  // order about 2
  const RegionDistance<2> r = disc(0.0025, band);
  EXPECT_FALSE(r.empty());
  EXPECT_NEAR(r.centroid()[0], kCentre[0], 3e-4);
  EXPECT_NEAR(r.bounds().lo[0], kCentre[0] - kRadius, 1e-6);  // a surface point on y = 0.2
  EXPECT_NEAR(r.bounds().hi[1], kCentre[1] + kRadius, 1e-6);
  EXPECT_DOUBLE_EQ(r.depth(), band);  // held at the band deeper inside
  EXPECT_GT(r(Vec<2>(0.4, 0.4)), 0.0);
  EXPECT_GT(r(Vec<2>(5.0, 0.2)), band);  // beyond the lattice: outside
}

TEST(RegionBody, CutCellsMatchTheCircles) {
  // Off the mesh's nodes (a corner exactly on the surface is a tie either way).
  const Vec<2> c(0.2037, 0.1971);
  const RegionDistance<2> r = disc(0.0025, 0.04, c);
  Box<2> box;
  box.hi = Vec<2>(0.41, 0.41);
  AuxMesh<2> mesh(box, 0.41 / 41, {false, false});
  const MeshGeometry<2> a = solid_geometry<2>(mesh, r);
  const MeshGeometry<2> b =
      solid_geometry<2>(mesh, [&](const Vec<2>& x) { return (x - c).norm() - kRadius; });
  double dv = 0, da = 0;
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    EXPECT_EQ(a.kind_of(c), b.kind_of(c)) << c;
    dv = std::max(dv, std::abs(a.volume_of(c) - b.volume_of(c)));
    for (int k = 0; k < 2; ++k)
      da = std::max(da, std::abs(a.aperture_of(k, c) - b.aperture_of(k, c)));
  }
  EXPECT_LT(dv, 0.01);
  EXPECT_LT(da, 0.01);
}

TEST(RegionBody, BoundaryParticlesOutlinesAndPose) {
  SolverParams<2> params;
  params.h = 0.016;
  params.domain.hi = Vec<2>(0.41, 0.41);
  BodyParams<2> circle;
  circle.shape = BodyShape::Circle;
  circle.centre = kCentre;
  circle.radius = kRadius;
  BodyParams<2> region = circle;
  region.shape = BodyShape::Region;
  region.radius = 0;
  region.region = std::make_shared<const RegionDistance<2>>(disc(0.0025, 2 * params.h + 0.005));
  for (const BodyParams<2>& b : {circle, region}) {
    SolverParams<2> p = params;
    p.bodies.push_back(b);
    CubicSpline<2> kernel(p.h);
    Bodies<2> bodies(p, kernel);
    bodies.setup(0.01, 0.0);
    EXPECT_EQ(bodies.particles().size(), 68u);  // as `sph check cases/cylinder-re20.toml`
  }
  // One loop around the disc, of the disc's area.
  const auto loops = body_outlines(region, BodyPose<2>{});
  ASSERT_EQ(loops.size(), 1u);
  double area = 0;
  for (std::size_t i = 0, j = loops[0].size() - 1; i < loops[0].size(); j = i++)
    area += loops[0][j][0] * loops[0][i][1] - loops[0][i][0] * loops[0][j][1];
  EXPECT_NEAR(std::abs(0.5 * area), std::numbers::pi * kRadius * kRadius, 2e-5);
  // Moved and turned: the distance follows the body as the circle's does.
  BodyPose<2> pose;
  pose.displacement = Vec<2>(0.03, -0.01);
  pose.angle = 0.7;
  for (const Vec<2>& x : {Vec<2>(0.25, 0.2), Vec<2>(0.23, 0.24), Vec<2>(0.18, 0.15)})
    EXPECT_NEAR(body_distance(region, pose, x), body_distance(circle, pose, x), 2e-4);
}

}  // namespace
}  // namespace sph
