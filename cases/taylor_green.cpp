// Taylor-Green vortex analysis: the decaying vortex array on a periodic box, an exact solution of
// the Navier-Stokes equations,
//   u = -A(t) cos(k x) sin(k y),  v = A(t) sin(k x) cos(k y),  A(t) = A0 e^(-2 k^2 nu t),
// with k = 2 pi / L (on the unit box the rate is -8 pi^2 nu). The pressure balances the convection,
// so viscosity alone sets the decay: the test measures the viscous term and the projection without
// walls.
// Amplitude: the least-squares fit of the particles' velocities to the exact shape phi(r),
// A = sum_a V_a u_a . phi(r_a) / sum_a V_a |phi(r_a)|^2, with the particle volumes V_a = m_a /
// rho_a as quadrature weights (particles that cluster count for the volume they fill, not their
// number). Decay rate: the least-squares slope of ln A against time over all outputs. Velocity
// error: the relative L2 norm (sum_a V_a |u_a - A(t) phi(r_a)|^2 / sum_a V_a |A(t)
// phi(r_a)|^2)^(1/2), with the exact amplitude A(t) from the initial one.
#include "analysis_scenes.hpp"
#include "io/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sph::cases {
namespace {

using io::ChartSpec;
using io::Series;

class TaylorGreen final : public Analysis<2> {
 public:
  explicit TaylorGreen(const Scene<2>& sc) : sc_(sc) {
    const auto& d = sc.params.domain;
    k_ = 2 * std::numbers::pi / d.extent()[0];
    lo_ = d.lo;
    rate_exact_ = -2 * k_ * k_ * sc.params.nu;
  }

  void on_output(const Solver<2>& s) override {
    if (!rows_.empty() && rows_.back().t == s.time()) return;
    const auto& ps = s.particles();
    double up = 0, pp = 0;
    for (std::size_t a = 0; a < ps.size(); ++a) {
      const Vec<2> f = shape(ps.r[a]);
      const double v = ps.m[a] / ps.rho[a];
      up += v * ps.u[a].dot(f);
      pp += v * f.squaredNorm();
    }
    Row r;
    r.t = s.time();
    r.amplitude = pp > 0 ? up / pp : 0;
    if (rows_.empty()) {  // the exact solution starts from the initial state
      a0_ = r.amplitude;
      t0_ = r.t;
    }
    r.exact = a0_ * std::exp(rate_exact_ * (r.t - t0_));
    double e2 = 0;
    for (std::size_t a = 0; a < ps.size(); ++a)
      e2 += ps.m[a] / ps.rho[a] * (ps.u[a] - r.exact * shape(ps.r[a])).squaredNorm();
    r.l2 = pp > 0 && r.exact != 0 ? std::sqrt(e2 / (r.exact * r.exact * pp)) : NAN;
    rows_.push_back(r);
  }

  AnalysisResult finish(const Solver<2>& s, const std::filesystem::path& out) override {
    AnalysisResult res;
    on_output(s);  // the final state, if it was not an output
    std::vector<std::vector<double>> csv;
    Series amp{"SPH (fit to the exact shape)", {}, {}, Series::Style::Points};
    Series ex{"exact, A0 exp(-2 k^2 nu t)", {}, {}, Series::Style::Line};
    Series err{"SPH", {}, {}, Series::Style::LinePoints};
    double l2_max = 0;
    for (const auto& r : rows_) {
      csv.push_back({r.t, r.amplitude, r.exact, r.l2});
      ex.x.push_back(r.t);
      ex.y.push_back(r.exact);
      amp.x.push_back(r.t);
      amp.y.push_back(std::max(r.amplitude, 1e-12));
      err.x.push_back(r.t);
      err.y.push_back(r.l2);
      if (std::isfinite(r.l2)) l2_max = std::max(l2_max, r.l2);
    }
    io::write_csv(out / "taylor_green.csv",
                  {"time", "amplitude", "exact_amplitude", "l2_velocity_error"}, csv);
    ChartSpec ca = make_chart(fmt::format("Taylor-Green (nu = {:g}): velocity amplitude", nu()),
                              "time", "amplitude", {ex, amp});
    ca.log_y = true;
    res.charts.emplace_back(out / "taylor_green_amplitude.png", std::move(ca));
    res.charts.emplace_back(
        out / "taylor_green_error.png",
        make_chart(fmt::format("Taylor-Green (nu = {:g}): velocity error", nu()), "time",
                   "|u - u_exact|_2 / |u_exact|_2", {err}));
    const double rate = decay_rate();
    const double rate_err = (rate - rate_exact_) / rate_exact_;
    const double l2_final = rows_.back().l2;
    res.figures["decay_rate"] = rate;
    res.figures["decay_rate_exact"] = rate_exact_;
    res.figures["decay_rate_error"] = rate_err;
    res.figures["amplitude_initial"] = rows_.front().amplitude;
    res.figures["amplitude_final"] = rows_.back().amplitude;
    res.figures["l2_velocity_error_final"] = l2_final;
    res.figures["l2_velocity_error_max"] = l2_max;
    res.summary.push_back(fmt::format(
        "taylor-green: decay rate {:.5g} (exact -2 k^2 nu = {:.5g}, relative error {:+.3f} %) "
        "over {} outputs; amplitude {:.4g} -> {:.4g} (exact {:.4g})",
        rate, rate_exact_, 100 * rate_err, rows_.size(), rows_.front().amplitude,
        rows_.back().amplitude, rows_.back().exact));
    res.summary.push_back(fmt::format(
        "  L2 velocity error against the exact field {:.3f} % at the end (max {:.3f} %); written "
        "taylor_green.csv",
        100 * l2_final, 100 * l2_max));
    return res;
  }

 private:
  struct Row {
    double t = 0, amplitude = 0, exact = 0, l2 = 0;
  };

  // The exact velocity field's shape at unit amplitude (periodic, so the particles' positions need
  // no wrapping).
  Vec<2> shape(const Vec<2>& r) const {
    const double x = k_ * (r[0] - lo_[0]), y = k_ * (r[1] - lo_[1]);
    return Vec<2>(-std::cos(x) * std::sin(y), std::sin(x) * std::cos(y));
  }
  double nu() const { return sc_.params.nu; }

  // Least-squares slope of ln A against t over the outputs with a positive amplitude.
  double decay_rate() const {
    double n = 0, st = 0, sl = 0, stt = 0, stl = 0;
    for (const auto& r : rows_) {
      if (!(r.amplitude > 0)) continue;
      const double l = std::log(r.amplitude);
      n += 1;
      st += r.t;
      sl += l;
      stt += r.t * r.t;
      stl += r.t * l;
    }
    const double den = n * stt - st * st;
    return n >= 2 && den > 0 ? (n * stl - st * sl) / den : NAN;
  }

  Scene<2> sc_;
  double k_ = 2 * std::numbers::pi, rate_exact_ = 0, a0_ = 1, t0_ = 0;
  Vec<2> lo_ = Vec<2>::Zero();
  std::vector<Row> rows_;
};

}  // namespace

std::unique_ptr<Analysis<2>> make_taylor_green_analysis(const io::Config& cfg,
                                                        const Scene<2>& scene) {
  const auto& sides = scene.params.sides;
  for (int k = 0; k < 2; ++k)
    if (sides[k][0].kind != SideKind::Periodic || sides[k][1].kind != SideKind::Periodic)
      case_error(cfg, k == 0 ? "boundary.x_lo.kind" : "boundary.y_lo.kind",
                 "the taylor-green analysis needs a periodic box (all four sides periodic)");
  const auto e = scene.params.domain.extent();
  if (std::abs(e[0] - e[1]) > 1e-12 * e[0])
    case_error(cfg, "domain.hi", "the taylor-green analysis needs a square box");
  if (scene.params.nu <= 0) case_error(cfg, "fluid.viscosity", "must be > 0 for the decay");
  return std::make_unique<TaylorGreen>(scene);
}

}  // namespace sph::cases
