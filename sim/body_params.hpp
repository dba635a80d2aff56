// Solid bodies inside the domain (issue 15): the shape of each body, its prescribed rigid motion
// and its wall condition, as the solver's parameters hold them. The boundary particles that
// represent a body in the SPH sums and its cells of the auxiliary mesh are made from these
// (bodies.hpp).
#pragma once

#include "body_region.hpp"
#include "types.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sph {

enum class BodyShape : std::uint8_t {
  Circle,     // |x - centre| < radius (a sphere in 3-D)
  Rectangle,  // |x_k - centre_k| < size_k / 2 on every axis
  Polygon,    // 2-D: the inside of the closed polygon through `points`
  Region,     // the points where a region expression holds (body_region.hpp), sampled at t = 0
};

// The rigid pose of a body at a time: the displacement of its reference point (centre) from
// where it was at t = 0, and its rotation angle about it (2-D; counter-clockwise, radians).
template <int D>
struct BodyPose {
  Vec<D> displacement = Vec<D>::Zero();
  double angle = 0.0;
};

template <int D>
struct BodyParams {
  std::string name;
  BodyShape shape = BodyShape::Circle;
  Vec<D> centre = Vec<D>::Zero();  // reference point and centre of rotation at t = 0
  double radius = 0.0;             // Circle
  Vec<D> size = Vec<D>::Zero();    // Rectangle: the full extent per axis
  std::vector<Vec<D>> points;      // Polygon: the vertices at t = 0, in order
  // Region: the expression and its sampled signed distance in the frame at t = 0.
  std::string region_text;
  std::shared_ptr<const RegionDistance<D>> region;
  // The prescribed motion: velocity of the reference point and angular velocity (2-D) at time t;
  // empty: at rest. The pose at t is their integral from 0 (body_pose).
  std::function<Vec<D>(double)> velocity{};
  std::function<double(double)> angular_velocity{};
  bool free_slip = false;  // false: no-slip
  // Reference speed and length of the force coefficients c = 2 F / (rho0 U^2 L) (0: none).
  double reference_speed = 0.0;
  double reference_length = 0.0;

  bool moving() const { return static_cast<bool>(velocity) || static_cast<bool>(angular_velocity); }
};

}  // namespace sph
