#include "scene.hpp"

#include "schema.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

namespace sph::cases {

void case_error(const io::Config& cfg, const std::string& key, const std::string& why) {
  throw io::CaseError(fmt::format("{}: key '{}': {}", cfg.origin(), key, why));
}

namespace {

template <int D>
Vec<D> vector_key(const io::Config& cfg, const std::string& key, bool exact_length) {
  const auto& a = cfg.get_array(key);
  if (exact_length ? a.size() != static_cast<std::size_t>(D)
                   : a.size() < static_cast<std::size_t>(D))
    case_error(cfg, key,
               fmt::format("needs {} {} for a {}-D case, got {}",
                           exact_length ? "exactly" : "at least", D, D, a.size()));
  for (std::size_t k = D; k < a.size(); ++k)
    if (a[k] != 0.0)
      case_error(cfg, key, fmt::format("component {} must be zero in a {}-D case", k + 1, D));
  Vec<D> v;
  for (int k = 0; k < D; ++k) v[k] = a[static_cast<std::size_t>(k)];
  return v;
}

SideKind side_kind(const std::string& s) {
  if (s == "no-slip") return SideKind::NoSlip;
  if (s == "free-slip") return SideKind::FreeSlip;
  if (s == "periodic") return SideKind::Periodic;
  if (s == "inlet") return SideKind::Inlet;
  return SideKind::Outlet;
}

}  // namespace

template <int D>
Scene<D> build_scene(const io::Config& cfg) {
  Scene<D> sc;
  sc.name = cfg.get_string("case.name");
  // The name becomes a folder under output/: a plain name only.
  const bool plain = !sc.name.empty() && sc.name != "." && sc.name != ".." &&
                     sc.name.find_first_not_of(
                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                         "0123456789-_.") == std::string::npos;
  if (!plain)
    case_error(
        cfg, "case.name",
        fmt::format(
            "must be a plain name (letters, digits, '-', '_', '.'; not empty, no '/'), got '{}'",
            sc.name));
  auto& p = sc.params;
  p.domain.lo = vector_key<D>(cfg, "domain.lo", true);
  p.domain.hi = vector_key<D>(cfg, "domain.hi", true);
  for (int k = 0; k < D; ++k)
    if (!(p.domain.hi[k] > p.domain.lo[k]))
      case_error(cfg, "domain.hi",
                 fmt::format("must exceed domain.lo in every component (axis {} has size {})",
                             k + 1, p.domain.hi[k] - p.domain.lo[k]));

  double wall_speed = 0.0;
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      const std::string base = std::string("boundary.") + kSideNames[2 * k + s];
      p.sides[k][s].kind = side_kind(cfg.get_string(base + ".kind"));
      p.sides[k][s].velocity = vector_key<D>(cfg, base + ".velocity", false);
      if (p.sides[k][s].kind == SideKind::Inlet || p.sides[k][s].kind == SideKind::Outlet)
        case_error(cfg, base + ".kind", "inlet and outlet sides are not implemented yet");
      if (p.sides[k][s].kind == SideKind::NoSlip || p.sides[k][s].kind == SideKind::FreeSlip) {
        if (p.sides[k][s].velocity[k] != 0.0)
          case_error(cfg, base + ".velocity", "a wall cannot move along its own normal");
        wall_speed = std::max(wall_speed, p.sides[k][s].velocity.norm());
      }
    }
  for (int k = 0; k < D; ++k) {
    const bool lo = p.sides[k][0].kind == SideKind::Periodic,
               hi = p.sides[k][1].kind == SideKind::Periodic;
    if (lo != hi)
      case_error(cfg, std::string("boundary.") + kSideNames[2 * k + (lo ? 1 : 0)] + ".kind",
                 "must be periodic because the opposite side is periodic");
  }

  // Particles.
  const Vec<D> ext = p.domain.extent();
  double volume = 1.0;
  for (int k = 0; k < D; ++k) volume *= ext[k];
  const std::string layout = cfg.get_string("particles.layout");
  double dx = cfg.get_float("particles.spacing");
  const long count = static_cast<long>(cfg.get_int("particles.count"));
  if (dx <= 0 && count <= 0)
    case_error(cfg, "particles.spacing", "give a spacing > 0 or particles.count > 0");
  const std::string spacing_key = dx > 0 ? "particles.spacing" : "particles.count";
  if (dx <= 0) dx = std::pow(volume / static_cast<double>(count), 1.0 / D);
  sc.spacing = dx;
  // Refuse absurd sizes before any rounding or allocation.
  constexpr double kMaxParticles = 1e8;
  const double wanted =
      layout == "random" && count > 0 ? static_cast<double>(count) : volume / std::pow(dx, D);
  if (!(wanted <= kMaxParticles))
    case_error(cfg, spacing_key,
               fmt::format("asks for {:.3g} particles (limit {:.0e})", wanted, kMaxParticles));
  for (int k = 0; k < D; ++k)
    if (ext[k] < dx)
      case_error(
          cfg, "particles.spacing",
          fmt::format("{} is larger than the domain (axis {} has size {})", dx, k + 1, ext[k]));
  p.h = cfg.get_float("particles.h_factor") * dx;

  const double rho0 = cfg.get_float("fluid.density");
  p.rho0 = rho0;
  p.nu = cfg.get_float("fluid.viscosity");
  const auto& hole = cfg.get_array("particles.hole");
  const double hole_a = hole[0], hole_b = hole[1];
  if (hole_b < hole_a) case_error(cfg, "particles.hole", "needs a <= b");
  auto in_hole = [&](const Vec<D>& x) {
    return hole_b > hole_a && x[0] >= hole_a && x[0] < hole_b;
  };

  std::mt19937_64 rng(static_cast<std::uint64_t>(cfg.get_int("particles.seed")));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double jitter_amp = cfg.get_float("particles.jitter");
  std::vector<Vec<D>> pos;
  if (layout == "random") {
    const long n = count > 0 ? count : std::lround(volume / std::pow(dx, D));
    while (static_cast<long>(pos.size()) < n) {
      Vec<D> x;
      for (int k = 0; k < D; ++k) x[k] = p.domain.lo[k] + uni(rng) * ext[k];
      if (!in_hole(x)) pos.push_back(x);
    }
  } else {
    std::array<long, D> n{};
    Vec<D> step;
    long total = 1;
    for (int k = 0; k < D; ++k) {
      n[k] = std::max(1L, std::lround(ext[k] / dx));
      step[k] = ext[k] / static_cast<double>(n[k]);
      if (std::abs(step[k] - dx) > 1e-6 * dx)
        case_error(cfg, spacing_key,
                   fmt::format("spacing {} does not divide the domain size {} along axis {} "
                               "(nearest fitting spacing {})",
                               dx, ext[k], k + 1, step[k]));
      total *= n[k];
    }
    for (long i = 0; i < total; ++i) {
      long rem = i;
      Vec<D> x;
      for (int k = 0; k < D; ++k) {
        const long ik = rem % n[k];
        rem /= n[k];
        const double jitter = layout == "jittered" ? jitter_amp * (2.0 * uni(rng) - 1.0) : 0.0;
        x[k] = p.domain.lo[k] + (static_cast<double>(ik) + 0.5 + jitter) * step[k];
      }
      if (!in_hole(x)) pos.push_back(x);
    }
  }
  if (pos.empty()) case_error(cfg, "particles.spacing", "the scene has no particles");
  // Equal masses; the total mass is rho0 times the domain volume, as if the hole were filled.
  const double m =
      layout == "random" ? rho0 * volume / static_cast<double>(pos.size()) : rho0 * std::pow(dx, D);
  for (std::size_t i = 0; i < pos.size(); ++i)
    sc.particles.push_back(pos[i], Vec<D>::Zero(), m, rho0, 0, static_cast<std::int64_t>(i));

  // Physics and scheme.
  p.gravity = vector_key<D>(cfg, "physics.body_force", false);
  if (!std::isfinite(p.gravity.squaredNorm()))
    case_error(cfg, "physics.body_force", "is too large (its magnitude overflows)");
  double u_scale = cfg.get_float("physics.velocity_scale");
  if (u_scale <= 0) {
    u_scale = wall_speed;
    const double g = p.gravity.norm();
    if (u_scale <= 0 && g > 0) {
      const double l = ext.minCoeff();
      u_scale = std::sqrt(g * l);
      if (p.nu > 0) u_scale = std::min(u_scale, g * l * l / (8.0 * p.nu));
    }
  }
  p.velocity_scale = u_scale;
  const std::string scheme = cfg.get_string("scheme.name");
  p.scheme = scheme == "wcsph"        ? Scheme::Wcsph
             : scheme == "projection" ? Scheme::Projection
                                      : Scheme::ProjectionDensity;
  p.eos = cfg.get_string("scheme.eos") == "isothermal" ? Eos::Isothermal : Eos::Tait;
  p.sound_speed = cfg.get_float("scheme.sound_speed");
  if (p.scheme == Scheme::Wcsph && p.sound_speed <= 0) {
    if (u_scale <= 0)
      case_error(cfg, "scheme.sound_speed",
                 "wcsph needs a sound speed: no velocity scale to derive it from (set it, or "
                 "physics.velocity_scale)");
    p.sound_speed = 10.0 * u_scale;
  }
  if (!std::isfinite(p.sound_speed * p.sound_speed))
    case_error(cfg, "scheme.sound_speed",
               fmt::format("{} is too large (c^2 overflows)", p.sound_speed));
  p.tait_gamma = cfg.get_float("scheme.tait_gamma");
  p.eta2_factor = cfg.get_float("scheme.eta2_factor");
  p.number_density = cfg.get_string("scheme.density") == "number-density";
  p.aux_spacing = cfg.get_float("scheme.aux_spacing");
  if (p.aux_spacing <= 0) p.aux_spacing = dx;
  p.projection_passes = static_cast<int>(cfg.get_int("scheme.projection_passes"));
  p.refactor_density_matrix = cfg.get_string("scheme.density_matrix") == "refactor";

  p.dt = cfg.get_float("time.dt");
  p.cfl_coefficient = cfg.get_float("time.cfl");
  p.viscous_coefficient = cfg.get_float("time.viscous");
  p.force_coefficient = cfg.get_float("time.body_force");
  p.sound_coefficient = cfg.get_float("time.sound");
  p.max_speed = cfg.get_float("stability.max_speed");
  sc.end_time = cfg.get_float("time.end");
  sc.max_steps = static_cast<long>(cfg.get_int("time.max_steps"));
  sc.steady_tolerance = cfg.get_float("time.steady_tolerance");
  if (p.dt > 0 && p.dt > sc.end_time)
    case_error(cfg, "time.dt",
               fmt::format("{} is longer than the run (time.end = {})", p.dt, sc.end_time));
  if (p.dt <= 0 && p.nu <= 0 && p.gravity.norm() <= 0 && u_scale <= 0 && p.scheme != Scheme::Wcsph)
    case_error(cfg, "time.dt",
               "no stability limit applies (inviscid, no body force, no velocity scale): give a "
               "time step");
  return sc;
}

template Scene<1> build_scene<1>(const io::Config&);
template Scene<2> build_scene<2>(const io::Config&);
template Scene<3> build_scene<3>(const io::Config&);

}  // namespace sph::cases
