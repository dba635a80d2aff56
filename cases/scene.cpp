#include "scene.hpp"

#include "expression.hpp"
#include "schema.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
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

template <int D>
std::string point_text(const Vec<D>& x) {
  std::string s = "(";
  for (int k = 0; k < D; ++k) s += fmt::format("{}{:.6g}", k ? ", " : "", x[k]);
  return s + ")";
}

// A vector field's value at x, refused when not finite.
template <int D>
Vec<D> finite_value(const io::Config& cfg, const VectorExpression<D>& f, const std::string& key,
                    const Vec<D>& x, double t) {
  const Vec<D> v = f(x, t);
  for (int k = 0; k < D; ++k)
    if (!std::isfinite(v[k]))
      case_error(cfg, fmt::format("{}[{}]", key, k + 1),
                 fmt::format("\"{}\" is {} at x = {}{}", f.component(k).text(),
                             std::isnan(v[k]) ? std::string("nan") : fmt::format("{}", v[k]),
                             point_text<D>(x), key == "initial.velocity" ? "" : ", t = 0"));
  return v;
}

// The fluids of the scene: [fluid] (phase 0) and [fluid2] ... [fluid4] (phases 1..3).
template <int D>
struct Fluid {
  std::string table;  // "fluid", "fluid2", ...
  double rho0 = 1.0, nu = 0.0;
  std::optional<ScalarExpression> region;
  std::optional<Box<D>> box;
  bool holds(const Vec<D>& x) const {
    return (!region || (*region)(x) > 0.0) && (!box || box->contains(x));
  }
};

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

  // The [constants] of the expressions.
  Constants constants;
  for (const auto& path : cfg.keys_of("constants"))
    constants.emplace_back(path.substr(path.rfind('.') + 1), cfg.get_float(path));
  {
    std::string bad;
    const std::string why = check_constant_names(constants, bad);
    if (!why.empty()) case_error(cfg, "constants." + bad, why);
  }
  // Expressions in the coordinates (regions, initial velocity) and in the coordinates and t.
  const ExpressionContext space{cfg.origin(), D, false, constants};
  const ExpressionContext spacetime{cfg.origin(), D, true, constants};

  double wall_speed = 0.0;
  std::string first_inlet;  // key of the first inlet side's kind
  bool has_outlet = false;
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      const std::string base = std::string("boundary.") + kSideNames[2 * k + s];
      auto& side = p.sides[k][s];
      side.kind = side_kind(cfg.get_string(base + ".kind"));
      side.velocity = vector_key<D>(cfg, base + ".velocity", false);
      const bool inlet = side.kind == SideKind::Inlet, outlet = side.kind == SideKind::Outlet;
      if (side.kind == SideKind::NoSlip || side.kind == SideKind::FreeSlip) {
        if (side.velocity[k] != 0.0)
          case_error(cfg, base + ".velocity", "a wall cannot move along its own normal");
        wall_speed = std::max(wall_speed, side.velocity.norm());
      }
      const std::string kind_name = cfg.get_string(base + ".kind");
      if ((inlet || outlet) && side.velocity.norm() != 0.0)
        case_error(cfg, base + ".velocity",
                   fmt::format("is for walls: an {} has no wall velocity{}", kind_name,
                               inlet ? fmt::format(" (its inflow velocity is {}.profile)", base)
                                     : std::string()));
      side.zone_width = cfg.get_float(base + ".zone_width");
      if (!(inlet || outlet) && side.zone_width != 0.0)
        case_error(cfg, base + ".zone_width",
                   fmt::format("is for inlet and outlet sides only (this side is {})", kind_name));
      side.phase = static_cast<int>(cfg.get_int(base + ".phase"));
      if (!inlet && side.phase != 0)
        case_error(cfg, base + ".phase",
                   fmt::format("is for inlet sides only (this side is {})", kind_name));
      const std::string profile = base + ".profile";
      if (inlet) {
        if (first_inlet.empty()) first_inlet = base + ".kind";
        if (!cfg.has(profile))
          case_error(cfg, profile,
                     fmt::format("an inlet needs its inflow velocity: {} expression{} in x, y, z "
                                 "and t",
                                 D, D > 1 ? "s" : ""));
        const VectorExpression<D> u_in(cfg.get_strings(profile), spacetime, profile);
        // The inflow speed over the face at t = 0 (a grid of points) feeds the velocity scale.
        constexpr int kSamples = 17;
        long total = 1;
        for (int b = 0; b < D - 1; ++b) total *= kSamples;
        for (long i = 0; i < total; ++i) {
          Vec<D> x;
          long rem = i;
          for (int b = 0; b < D; ++b) {
            if (b == k) {
              x[b] = s == 0 ? p.domain.lo[b] : p.domain.hi[b];
              continue;
            }
            const double f = static_cast<double>(rem % kSamples) / (kSamples - 1);
            rem /= kSamples;
            x[b] = p.domain.lo[b] + f * (p.domain.hi[b] - p.domain.lo[b]);
          }
          wall_speed = std::max(wall_speed, finite_value<D>(cfg, u_in, profile, x, 0.0).norm());
        }
        side.profile = u_in;
      } else if (cfg.has(profile)) {
        case_error(cfg, profile,
                   fmt::format("is for inlet sides only (this side is {})", kind_name));
      }
      has_outlet = has_outlet || outlet;
    }
  for (int k = 0; k < D; ++k) {
    const bool lo = p.sides[k][0].kind == SideKind::Periodic,
               hi = p.sides[k][1].kind == SideKind::Periodic;
    if (lo != hi)
      case_error(cfg, std::string("boundary.") + kSideNames[2 * k + (lo ? 1 : 0)] + ".kind",
                 "must be periodic because the opposite side is periodic");
  }
  if (!first_inlet.empty() && !has_outlet)
    case_error(cfg, first_inlet,
               "an inlet needs an outlet side somewhere (the particles that enter must be able to "
               "leave)");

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
  p.spacing = dx;  // the particles an inlet creates are of this size
  p.seed = static_cast<std::uint64_t>(cfg.get_int("particles.seed"));
  // Renumber the particles in cell order every 20 steps (2-D and 3-D; a 1-D line stays ordered
  // by itself): neighbours then sit together in memory (measured 5-10 % faster pair loops once
  // the flow has disordered them).
  p.reorder_every = D >= 2 ? 20 : 0;

  // The fluids: [fluid] is phase 0, [fluid2] ... [fluid4] phases 1..3.
  std::vector<Fluid<D>> fluids(1);
  fluids[0].table = "fluid";
  fluids[0].rho0 = cfg.get_float("fluid.density");
  fluids[0].nu = cfg.get_float("fluid.viscosity");
  for (int f = 2; f <= 4; ++f) {
    Fluid<D> fl;
    fl.table = "fluid" + std::to_string(f);
    if (!cfg.has_table(fl.table)) continue;
    if (fluids.size() != static_cast<std::size_t>(f - 1))
      case_error(cfg, fl.table + ".density",
                 fmt::format("[{}] needs [fluid{}] (the fluids are numbered without gaps)",
                             fl.table, fluids.size() + 1));
    fl.rho0 = cfg.get_float(fl.table + ".density");
    fl.nu = cfg.get_float(fl.table + ".viscosity");
    const std::string& region = cfg.get_string(fl.table + ".region");
    if (!region.empty()) fl.region.emplace(region, space, fl.table + ".region");
    if (cfg.has(fl.table + ".box")) {
      const std::string key = fl.table + ".box";
      const auto& b = cfg.get_array(key);
      if (b.size() != static_cast<std::size_t>(2 * D))
        case_error(cfg, key,
                   fmt::format("needs {} numbers for a {}-D case ([lo..., hi...]), got {}", 2 * D,
                               D, b.size()));
      Box<D> box;
      for (int k = 0; k < D; ++k) {
        box.lo[k] = b[static_cast<std::size_t>(k)];
        box.hi[k] = b[static_cast<std::size_t>(D + k)];
        if (!(box.hi[k] > box.lo[k]))
          case_error(cfg, key,
                     fmt::format("the upper corner must exceed the lower one (axis {}: {} to {})",
                                 k + 1, box.lo[k], box.hi[k]));
      }
      fl.box = box;
    }
    if (!fl.region && !fl.box)
      case_error(cfg, fl.table + ".region",
                 fmt::format("[{}] needs a region or a box (where its particles are)", fl.table));
    fluids.push_back(std::move(fl));
  }
  p.rho0 = fluids[0].rho0;
  p.nu = fluids[0].nu;
  const bool number_density = cfg.get_string("scheme.density") == "number-density";
  for (const auto& fl : fluids)
    if (fl.rho0 != fluids[0].rho0 && !number_density)
      case_error(cfg, "scheme.density",
                 fmt::format("the fluids' densities differ ({} in [fluid], {} in [{}]): the "
                             "summation (eq. 2.7) smears the density jump over the interface; "
                             "set scheme.density = \"number-density\"",
                             fluids[0].rho0, fl.rho0, fl.table));
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s)
      if (static_cast<std::size_t>(p.sides[k][s].phase) >= fluids.size())
        case_error(cfg, std::string("boundary.") + kSideNames[2 * k + s] + ".phase",
                   fmt::format("names phase {} ([fluid{}]), which the case does not have",
                               p.sides[k][s].phase, p.sides[k][s].phase + 1));
  if (fluids.size() > 1)
    for (const auto& fl : fluids) p.phases.push_back(PhaseParams{fl.rho0, fl.nu});

  std::optional<ScalarExpression> region;
  if (const std::string& r = cfg.get_string("particles.region"); !r.empty())
    region.emplace(r, space, "particles.region");

  std::mt19937_64 rng(static_cast<std::uint64_t>(cfg.get_int("particles.seed")));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double jitter_amp = cfg.get_float("particles.jitter");
  std::vector<Vec<D>> pos;
  std::size_t n_layout = 0;  // positions of the layout before particles.region
  if (layout == "random") {
    const long n = count > 0 ? count : std::lround(volume / std::pow(dx, D));
    while (static_cast<long>(pos.size()) < n) {
      Vec<D> x;
      for (int k = 0; k < D; ++k) x[k] = p.domain.lo[k] + uni(rng) * ext[k];
      pos.push_back(x);
    }
    n_layout = pos.size();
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
      pos.push_back(x);
    }
    n_layout = pos.size();
  }
  if (region) {
    std::erase_if(pos, [&](const Vec<D>& x) { return !((*region)(x) > 0.0); });
    if (pos.empty())
      case_error(cfg, "particles.region",
                 fmt::format("\"{}\" holds at none of the {} positions of the layout",
                             region->text(), n_layout));
  }
  if (pos.empty()) case_error(cfg, "particles.spacing", "the scene has no particles");

  // Each particle's fluid: the highest-numbered one that holds it, else [fluid].
  std::vector<std::int32_t> phase(pos.size(), 0);
  std::vector<std::size_t> per_phase(fluids.size(), 0);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    for (std::size_t f = fluids.size() - 1; f > 0; --f)
      if (fluids[f].holds(pos[i])) {
        phase[i] = static_cast<std::int32_t>(f);
        break;
      }
    ++per_phase[static_cast<std::size_t>(phase[i])];
  }
  for (std::size_t f = 1; f < fluids.size(); ++f)
    if (per_phase[f] == 0) {
      const auto& fl = fluids[f];
      case_error(
          cfg, fl.table + (fl.region ? ".region" : ".box"),
          fmt::format("[{}] gets no particle: {} at none of the {} initial particles{}", fl.table,
                      fl.region && fl.box ? "its region and box hold together"
                      : fl.region         ? "its region holds"
                                          : "its box holds",
                      pos.size(),
                      f + 1 < fluids.size() ? " (or a higher-numbered fluid takes them)" : ""));
    }

  // Equal volumes; the total mass is that of the domain filled, as if the hole (or what the region
  // leaves out) were filled too.
  auto mass = [&](double rho) {
    return layout == "random" ? rho * volume / static_cast<double>(n_layout)
                              : rho * std::pow(dx, D);
  };
  std::optional<VectorExpression<D>> u0;
  if (cfg.has("initial.velocity"))
    u0.emplace(cfg.get_strings("initial.velocity"), space, "initial.velocity");
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const double rho = fluids[static_cast<std::size_t>(phase[i])].rho0;
    const Vec<D> u =
        u0 ? finite_value<D>(cfg, *u0, "initial.velocity", pos[i], 0.0) : Vec<D>::Zero();
    sc.particles.push_back(pos[i], u, mass(rho), rho, phase[i], static_cast<std::int64_t>(i));
  }

  // Physics and scheme.
  p.gravity = vector_key<D>(cfg, "physics.body_force", false);
  if (!std::isfinite(p.gravity.squaredNorm()))
    case_error(cfg, "physics.body_force", "is too large (its magnitude overflows)");
  if (cfg.has("physics.body_force_field")) {
    const std::string key = "physics.body_force_field";
    if (p.gravity.norm() != 0.0)
      case_error(cfg, key,
                 "give physics.body_force or physics.body_force_field, not both (body_force must "
                 "be zero with a field)");
    const VectorExpression<D> field(cfg.get_strings(key), spacetime, key);
    // |g| of the time-step limit and of the default velocity scale: the largest force on the
    // initial particles at t = 0.
    Vec<D> g = Vec<D>::Zero();
    for (const auto& x : sc.particles.r) {
      const Vec<D> v = finite_value<D>(cfg, field, key, x, 0.0);
      if (v.squaredNorm() > g.squaredNorm()) g = v;
    }
    if (!std::isfinite(g.squaredNorm()))
      case_error(cfg, key, "is too large (its magnitude overflows)");
    p.gravity = g;
    p.body_force_field = field;
  }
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
  // The schema admits only the table's names (sim/scheme.hpp).
  p.scheme = *parse_scheme(cfg.get_string("scheme.name"));
  p.eos = *parse_eos(cfg.get_string("scheme.eos"));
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
  p.number_density = number_density;
  p.aux_spacing = cfg.get_float("scheme.aux_spacing");
  if (p.aux_spacing <= 0) p.aux_spacing = dx;
  p.projection_passes = static_cast<int>(cfg.get_int("scheme.projection_passes"));
  p.refactor_density_matrix = cfg.get_string("scheme.density_matrix") == "refactor";
  p.poisson_tolerance = cfg.get_float("scheme.poisson_tolerance");

  p.dt = cfg.get_float("time.dt");
  p.cfl_coefficient = cfg.get_float("time.cfl");
  p.viscous_coefficient = cfg.get_float("time.viscous");
  p.force_coefficient = cfg.get_float("time.body_force");
  p.sound_coefficient = cfg.get_float("time.sound");
  p.max_speed = cfg.get_float("stability.max_speed");
  p.max_density_rms = cfg.get_float("stability.max_density_rms");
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
