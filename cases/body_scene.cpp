#include "body_scene.hpp"

#include "case_error.hpp"
#include "schema.hpp"
#include "sim/bodies.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph::cases {

std::string body_table(const std::string& name) { return "body." + name; }

namespace {

// A key that the body's shape does not use must not be given.
void refuse_key(const io::Config& cfg, const std::string& key, const std::string& shape) {
  if (!cfg.is_set(key)) return;
  // A resolved case.toml (written beside every output) spells out the defaults: a radius of 0 or
  // an empty region there is no use of the key, and the file must load again as it is.
  if (key.ends_with(".radius") && cfg.get_float(key) == 0.0) return;
  if (key.ends_with(".region") && cfg.get_string(key).empty()) return;
  case_error(cfg, key, fmt::format("is not a key of a {} (see `sph docs`, [body.<name>])", shape));
}

// An expression in t alone: a value that changes with x is refused (the motion is rigid).
void refuse_space(const io::Config& cfg, const ScalarExpression& e, const std::string& key) {
  const double a = e(0.0, 0.0, 0.0, 0.0), b = e(1.0, 1.0, 1.0, 0.0);
  if (!(std::isfinite(a)))
    case_error(cfg, key, fmt::format("\"{}\" is not finite at t = 0", e.text()));
  if (a != b)
    case_error(cfg, key,
               fmt::format("\"{}\" must be an expression in t only (a rigid motion)", e.text()));
}

// A region body: the expression in x, y, z sampled over the domain and a margin around it
// (sim/body_region.hpp), on a lattice of dx / 4 (dx / 2 in 3-D).
template <int D>
void build_region(const io::Config& cfg, const std::string& t, const ExpressionContext& spacetime,
                  const SolverParams<D>& p, BodyParams<D>& body) {
  const std::string& text = cfg.get_string(t + ".region");
  if (text.empty()) case_error(cfg, t + ".region", "a region body needs its region expression");
  ExpressionContext space = spacetime;
  space.time = false;
  const ScalarExpression e(text, space, t + ".region");
  const double s = (D == 3 ? 0.5 : 0.25) * p.spacing;
  const double band = 2.0 * p.h + 2.0 * s;
  Box<D> box = p.domain;
  box.lo.array() -= band + 2.0 * s;
  box.hi.array() += band + 2.0 * s;
  body.shape = BodyShape::Region;
  body.region_text = text;
  body.region = std::make_shared<const RegionDistance<D>>(
      [&e](const Vec<D>& x) { return e(x) > 0.0; }, box, s, band);
  if (body.region->empty())
    case_error(
        cfg, t + ".region",
        fmt::format("\"{}\" holds no point of the domain (sampled every {:.4g} m)", text, s));
  body.centre = body.region->centroid();
}

template <int D>
void build_shape(const io::Config& cfg, const std::string& t, const ExpressionContext& spacetime,
                 const SolverParams<D>& p, BodyParams<D>& body) {
  const std::string shape = cfg.get_string(t + ".shape");
  for (const char* key : {".radius", ".size", ".points", ".region"}) {
    const bool used = (shape == "circle" && std::string(key) == ".radius") ||
                      (shape == "rectangle" && std::string(key) == ".size") ||
                      (shape == "polygon" && std::string(key) == ".points") ||
                      (shape == "region" && std::string(key) == ".region");
    if (!used) refuse_key(cfg, t + key, shape);
  }
  if (shape == "circle") {
    body.shape = BodyShape::Circle;
    body.radius = cfg.get_float(t + ".radius");
    if (!(body.radius > 0)) case_error(cfg, t + ".radius", "a circle needs a radius > 0");
  } else if (shape == "rectangle") {
    body.shape = BodyShape::Rectangle;
    if (!cfg.has(t + ".size")) case_error(cfg, t + ".size", "a rectangle needs its size");
    body.size = vector_key<D>(cfg, t + ".size", true);
    if (!(body.size.minCoeff() > 0)) case_error(cfg, t + ".size", "every extent must be > 0");
  } else if (shape == "region") {
    build_region<D>(cfg, t, spacetime, p, body);
  } else {
    body.shape = BodyShape::Polygon;
    if (D != 2) case_error(cfg, t + ".shape", "a polygon is a 2-D shape");
    if (!cfg.has(t + ".points")) case_error(cfg, t + ".points", "a polygon needs its points");
    const auto& a = cfg.get_array(t + ".points");
    if (a.size() % 2 != 0 || a.size() < 6)
      case_error(
          cfg, t + ".points",
          fmt::format("needs x, y pairs of at least three vertices, got {} numbers", a.size()));
    Vec<D> mean = Vec<D>::Zero();
    for (std::size_t i = 0; i + 1 < a.size(); i += 2) {
      Vec<D> x = Vec<D>::Zero();
      x[0] = a[i];
      if constexpr (D >= 2) x[1] = a[i + 1];
      body.points.push_back(x);
      mean += x;
    }
    body.centre = mean / static_cast<double>(body.points.size());
  }
  if (cfg.has(t + ".centre")) {
    body.centre = vector_key<D>(cfg, t + ".centre", true);
  } else if (body.shape == BodyShape::Circle || body.shape == BodyShape::Rectangle) {
    case_error(cfg, t + ".centre", fmt::format("a {} needs its centre", shape));
  }
}

template <int D>
void build_motion(const io::Config& cfg, const std::string& t, const ExpressionContext& spacetime,
                  BodyParams<D>& body) {
  if (cfg.has(t + ".velocity")) {
    const VectorExpression<D> v(cfg.get_strings(t + ".velocity"), spacetime, t + ".velocity");
    for (int k = 0; k < D; ++k)
      refuse_space(cfg, v.component(k), fmt::format("{}.velocity[{}]", t, k + 1));
    body.velocity = [v](double time) { return v(Vec<D>::Zero(), time); };
  }
  const std::string w = cfg.get_string(t + ".angular_velocity");
  const ScalarExpression omega(w, spacetime, t + ".angular_velocity");
  refuse_space(cfg, omega, t + ".angular_velocity");
  const bool rotates = cfg.is_set(t + ".angular_velocity") && !(omega(0.0) == 0.0 && w == "0");
  if (rotates) {
    if (D != 2) case_error(cfg, t + ".angular_velocity", "a rotation is for 2-D cases");
    body.angular_velocity = [omega](double time) { return omega(0.0, 0.0, 0.0, time); };
  }
}

// The key a placement error names: a region body's region, another body's centre.
template <int D>
std::string placement_key(const std::string& t, const BodyParams<D>& body) {
  return t + (body.shape == BodyShape::Region ? ".region" : ".centre");
}
template <int D>
std::string shape_key(const std::string& t, const BodyParams<D>& body) {
  return t + (body.shape == BodyShape::Region ? ".region" : ".shape");
}

// The radius of the sphere about the reference point that holds the body at any rotation.
template <int D>
double body_reach(const BodyParams<D>& body) {
  const Box<D> box0 = body_bounds(body);
  return (box0.lo - body.centre).cwiseAbs().cwiseMax((box0.hi - body.centre).cwiseAbs()).norm();
}

// The body's bounding box at `pose`: its box at rest moved, or the sphere of its reach about the
// moved reference point once it has turned.
template <int D>
Box<D> posed_bounds(const BodyParams<D>& body, const BodyPose<D>& pose) {
  Box<D> box = body_bounds(body);
  if (pose.angle != 0.0) {
    const Vec<D> c = body.centre + pose.displacement;
    box.lo = c.array() - body_reach(body);
    box.hi = c.array() + body_reach(body);
  } else {
    box.lo += pose.displacement;
    box.hi += pose.displacement;
  }
  return box;
}

// The times at which a prescribed motion is checked over [0, time.end]: 0 alone for a body at
// rest; else evenly spaced, from 200 samples refined until the body moves less than dx / 2 from
// one to the next (at most 20 000).
template <int D>
std::vector<double> motion_times(const BodyParams<D>& body, double end, double dx) {
  if (!body.moving() || !(end > 0)) return {0.0};
  const double reach = body_reach(body);
  long n = 200;
  for (int pass = 0; pass < 2; ++pass) {
    double largest = 0;
    BodyPose<D> prev;
    for (long i = 1; i <= n; ++i) {
      const BodyPose<D> pose = body_pose(body, end * static_cast<double>(i) / n);
      largest = std::max(largest, (pose.displacement - prev.displacement).norm() +
                                      std::abs(pose.angle - prev.angle) * reach);
      prev = pose;
    }
    if (largest <= 0.5 * dx) break;
    n = std::min(20000L, static_cast<long>(std::ceil(n * largest / (0.5 * dx))));
  }
  std::vector<double> times;
  for (long i = 0; i <= n; ++i) times.push_back(end * static_cast<double>(i) / n);
  return times;
}

// The gaps from the body's bounding box at `pose` to the domain's sides: a body outside the
// domain, or nearer than the kernel support 2h to an inlet, outlet or periodic side, is refused.
template <int D>
void check_sides(const io::Config& cfg, const std::string& t, const SolverParams<D>& p,
                 const BodyParams<D>& body, const BodyPose<D>& pose, const std::string& when) {
  const double support = 2.0 * p.h;
  const Box<D> box = posed_bounds(body, pose);
  const std::string key = placement_key(t, body);
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      const double gap = s ? p.domain.hi[k] - box.hi[k] : box.lo[k] - p.domain.lo[k];
      const SideKind kind = p.sides[k][s].kind;
      const std::string side = kSideNames[2 * k + s];
      if (gap < 0 && kind != SideKind::Periodic)
        case_error(cfg, key,
                   fmt::format("the body reaches {:.4g} m outside the domain at side {}{}", -gap,
                               side, when));
      if ((kind == SideKind::Inlet || kind == SideKind::Outlet) && gap < support)
        case_error(cfg, key,
                   fmt::format("the body is {:.4g} m from the {} side {}{}: it must stay "
                               "farther than the kernel support 2h = {:.4g} from an inlet or "
                               "outlet zone",
                               gap, to_string(kind), side, when, support));
      if (kind == SideKind::Periodic && gap < support)
        case_error(cfg, key,
                   fmt::format("the body is {:.4g} m from the periodic side {}{}: bodies must "
                               "stay farther than 2h = {:.4g} from a periodic side",
                               gap, side, when, support));
    }
}

// The body against the domain's sides over the poses of the run (motion_times), and its
// thickness against the kernel support.
template <int D>
void check_placement(const io::Config& cfg, const std::string& t, const SolverParams<D>& p,
                     const BodyParams<D>& body) {
  for (double time : motion_times(body, cfg.get_float("time.end"), p.spacing))
    check_sides<D>(cfg, t, p, body, body_pose(body, time),
                   body.moving() ? fmt::format(" at t = {:.4g}", time) : std::string());
  const double support = 2.0 * p.h;
  const double thickness = body_thickness(body, 0.25 * p.spacing);
  if (2.0 * thickness < support)
    case_error(cfg, shape_key(t, body),
               fmt::format("the body is {:.4g} m thick, thinner than the kernel support 2h = "
                           "{:.4g}: the fluid on one side would see the other through it "
                           "(use a smaller particles.spacing or a thicker body)",
                           2.0 * thickness, support));
}

// A point inside both bodies at their poses, on a lattice of spacing dx/4 over their common
// bounding box; false when there is none.
template <int D>
bool common_point(const BodyParams<D>& a, const BodyPose<D>& pa, const BodyParams<D>& b,
                  const BodyPose<D>& pb, double dx, Vec<D>& x) {
  const Box<D> ba = posed_bounds(a, pa), bb = posed_bounds(b, pb);
  Box<D> c;
  c.lo = ba.lo.cwiseMax(bb.lo);
  c.hi = ba.hi.cwiseMin(bb.hi);
  if ((c.hi.array() < c.lo.array()).any()) return false;
  const double step = 0.25 * dx;
  std::array<long, D> n{};
  long total = 1;
  for (int k = 0; k < D; ++k) {
    n[k] = static_cast<long>(std::floor(c.extent()[k] / step)) + 1;
    total *= n[k];
  }
  for (long q = 0; q < total; ++q) {
    long rem = q;
    for (int k = 0; k < D; ++k) {
      x[k] = c.lo[k] + step * static_cast<double>(rem % n[k]);
      rem /= n[k];
    }
    if (body_distance(a, pa, x) < 0 && body_distance(b, pb, x) < 0) return true;
  }
  return false;
}

// Two bodies overlap when they hold a common point (common_point) at one of the times of the
// finer of their motions' samples (motion_times; t = 0 alone for two bodies at rest).
template <int D>
void check_overlaps(const io::Config& cfg, const std::vector<BodyParams<D>>& bodies, double dx) {
  const double end = cfg.get_float("time.end");
  std::vector<std::vector<double>> times;
  for (const auto& b : bodies) times.push_back(motion_times(b, end, dx));
  for (std::size_t i = 0; i < bodies.size(); ++i)
    for (std::size_t j = i + 1; j < bodies.size(); ++j) {
      const auto& ts = times[i].size() >= times[j].size() ? times[i] : times[j];
      for (double time : ts) {
        Vec<D> x;
        if (!common_point(bodies[i], body_pose(bodies[i], time), bodies[j],
                          body_pose(bodies[j], time), dx, x))
          continue;
        const bool moving = bodies[i].moving() || bodies[j].moving();
        case_error(cfg, shape_key(body_table(bodies[j].name), bodies[j]),
                   fmt::format("[{}] overlaps [{}]{} (both hold the point x = {:.4g}{})",
                               body_table(bodies[j].name), body_table(bodies[i].name),
                               moving ? fmt::format(" at t = {:.4g}", time) : std::string(), x[0],
                               D > 1 ? fmt::format(", y = {:.4g}", x[D > 1 ? 1 : 0]) : ""));
      }
    }
}

}  // namespace

template <int D>
std::vector<BodyParams<D>> build_bodies(const io::Config& cfg, const ExpressionContext& spacetime,
                                        const SolverParams<D>& p) {
  std::vector<BodyParams<D>> bodies;
  for (const std::string& name : cfg.table_names("body")) {
    const std::string t = body_table(name);
    BodyParams<D> body;
    body.name = name;
    build_shape<D>(cfg, t, spacetime, p, body);
    build_motion<D>(cfg, t, spacetime, body);
    body.free_slip = cfg.get_string(t + ".boundary") == "free-slip";
    body.reference_speed = cfg.get_float(t + ".reference_speed");
    body.reference_length = cfg.get_float(t + ".reference_length");
    check_placement<D>(cfg, t, p, body);
    bodies.push_back(std::move(body));
  }
  check_overlaps<D>(cfg, bodies, p.spacing);
  return bodies;
}

template std::vector<BodyParams<1>> build_bodies<1>(const io::Config&, const ExpressionContext&,
                                                    const SolverParams<1>&);
template std::vector<BodyParams<2>> build_bodies<2>(const io::Config&, const ExpressionContext&,
                                                    const SolverParams<2>&);
template std::vector<BodyParams<3>> build_bodies<3>(const io::Config&, const ExpressionContext&,
                                                    const SolverParams<3>&);

}  // namespace sph::cases
