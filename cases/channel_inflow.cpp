// Channel with an inlet and an outlet (paper section 4.4).
//
// Mass balance: the solver counts the mass crossing the inlet face into the fluid and the outlet
// face out of it; over the last quarter of the run (a steady state) the two rates must agree, and
// both must equal rho0 Q with Q the inflow's volume flux (the integral of the inlet profile over
// the face). Developed profile: the velocity at x = lo + probe (a fraction of the length, default
// 0.8) interpolated from the particles, averaged over the outputs of the last quarter, against
// Poiseuille's u(y) = 6 (Q / H) eta (1 - eta), eta = (y - y_lo) / H, of the same flux.
#include "analysis_scenes.hpp"
#include "io/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace sph::cases {
namespace {

using io::ChartSpec;
using io::Series;

class ChannelInflow final : public Analysis<2> {
 public:
  ChannelInflow(const io::Config& cfg, const Scene<2>& sc) : sc_(sc) {
    const auto& s = sc.params.sides;
    const bool x_open = s[0][0].kind == SideKind::Inlet && s[0][1].kind == SideKind::Outlet;
    if (!x_open)
      case_error(cfg, "boundary.x_lo.kind",
                 "'channel-inflow' needs an inlet at x_lo and an outlet at x_hi");
    if (!is_wall(s[1][0].kind) || !is_wall(s[1][1].kind))
      case_error(cfg, "boundary.y_lo.kind", "'channel-inflow' needs walls at y_lo and y_hi");
    const auto& d = sc.params.domain;
    H_ = d.extent()[1];
    probe_x_ = d.lo[0] + 0.8 * d.extent()[0];
    rho0_ = sc.params.phases.empty() ? sc.params.rho0 : sc.params.phases[s[0][0].phase].rho0;
    for (int j = 0; j <= kPoints; ++j) y_.push_back(d.lo[1] + H_ * j / kPoints);
  }

  // Volume flux of the inflow at time t: the profile's normal component integrated over the face.
  double inflow_flux(double t) const {
    const auto& side = sc_.params.sides[0][0];
    const int m = 400;
    double q = 0;
    for (int j = 0; j < m; ++j) {
      const Vec<2> x(sc_.params.domain.lo[0], sc_.params.domain.lo[1] + H_ * (j + 0.5) / m);
      q += (side.profile ? side.profile(x, t) : side.velocity)[0] * H_ / m;
    }
    return q;
  }

  void on_output(const Solver<2>& s) override {
    if (!rows_.empty() && rows_.back()[0] == s.time()) return;
    std::size_t fluid = 0;
    for (const auto& x : s.particles().r) fluid += s.zone_of(x) == Zone::Fluid ? 1 : 0;
    rows_.push_back({s.time(), s.mass_in(), s.mass_out(), static_cast<double>(s.particles().size()),
                     static_cast<double>(fluid)});
    if (s.time() < 0.75 * sc_.end_time) return;
    std::vector<Vec<2>> pts;
    for (double y : y_) pts.emplace_back(probe_x_, y);
    const auto u = s.interpolate_velocity(pts);
    if (u_avg_.empty()) u_avg_.assign(y_.size(), 0.0);
    for (std::size_t i = 0; i < y_.size(); ++i)
      u_avg_[i] += (i == 0 || i + 1 == y_.size()) ? 0.0 : u[i][0];  // no slip on the walls
    ++n_avg_;
  }

  AnalysisResult finish(const Solver<2>& s, const std::filesystem::path& out) override {
    AnalysisResult res;
    on_output(s);
    const double q = inflow_flux(s.time());
    mass_balance_result(q, out, res);
    profile_result(q, out, res);
    return res;
  }

 private:
  // The mass rates in and out over the last quarter of the run against rho0 Q: mass_flux.csv, its
  // chart, figures and a summary line.
  void mass_balance_result(double q, const std::filesystem::path& out, AnalysisResult& res) const {
    const double t_end = rows_.back()[0];
    std::size_t first = 0;
    while (first + 1 < rows_.size() && rows_[first][0] < 0.75 * t_end) ++first;
    const auto& a = rows_[first];
    const auto& b = rows_.back();
    const double span = b[0] - a[0];
    const double expected = rho0_ * q;
    double rate_in = NAN, rate_out = NAN;
    if (span > 0) {
      rate_in = (b[1] - a[1]) / span;
      rate_out = (b[2] - a[2]) / span;
    }
    io::write_csv(out / "mass_flux.csv",
                  {"time", "mass_in", "mass_out", "particles", "fluid_particles"}, rows_);
    // The rates between outputs (the cumulative masses overlap and tell little), under the
    // expected rho0 Q.
    Series ref{"expected rho0 Q",
               {rows_.front()[0], rows_.back()[0]},
               {expected, expected},
               Series::Style::Line,
               7};
    Series rin{"rate in", {}, {}, Series::Style::Line},
        rout{"rate out", {}, {}, Series::Style::Line};
    for (std::size_t k = 1; k < rows_.size(); ++k) {
      const double dt = rows_[k][0] - rows_[k - 1][0];
      if (!(dt > 0)) continue;
      const double tm = 0.5 * (rows_[k][0] + rows_[k - 1][0]);
      rin.x.push_back(tm);
      rin.y.push_back((rows_[k][1] - rows_[k - 1][1]) / dt);
      rout.x.push_back(tm);
      rout.y.push_back((rows_[k][2] - rows_[k - 1][2]) / dt);
    }
    ChartSpec cf = make_chart("Mass flux rate through the inlet and the outlet", "time",
                              "mass per unit time", {ref, rin, rout});
    cf.legend_position = "bottom-right";
    res.charts.emplace_back(out / "mass_flux.png", std::move(cf));
    res.figures["inflow_flux_expected"] = expected;
    res.figures["mass_rate_in"] = rate_in;
    res.figures["mass_rate_out"] = rate_out;
    res.figures["mass_balance_rel_error"] = std::abs(rate_in - rate_out) / expected;
    res.summary.push_back(fmt::format(
        "channel-inflow: mass rate in {:.5g}, out {:.5g} (expected rho0 Q = {:.5g}; |in - out| / "
        "expected = {:.2e}) over t = {:.4g} ... {:.4g}",
        rate_in, rate_out, expected, res.figures["mass_balance_rel_error"], a[0], b[0]));
  }

  // The averaged profile at the probe against Poiseuille's of the same flux q:
  // outflow_profile.csv, its chart, figures and a summary line.
  void profile_result(double q, const std::filesystem::path& out, AnalysisResult& res) const {
    std::vector<std::vector<double>> prof;
    Series sph{"SPH", {}, {}, Series::Style::Points},
        ref{"Poiseuille, same flux", {}, {}, Series::Style::Line};
    const double umax = 1.5 * q / H_;
    double emax = 0, e2 = 0;
    int ne = 0;
    for (std::size_t i = 0; i < y_.size(); ++i) {
      const double eta = (y_[i] - sc_.params.domain.lo[1]) / H_;
      const double exact = 6.0 * q / H_ * eta * (1 - eta);
      const double u = n_avg_ ? u_avg_[i] / n_avg_ : NAN;
      prof.push_back({y_[i], u, exact});
      sph.x.push_back(u / umax);
      sph.y.push_back(eta);
      if (i > 0 && i + 1 < y_.size()) {
        emax = std::max(emax, std::abs(u - exact));
        e2 += (u - exact) * (u - exact);
        ++ne;
      }
    }
    for (int j = 0; j <= 100; ++j) {
      ref.x.push_back(4.0 * j / 100.0 * (1 - j / 100.0));
      ref.y.push_back(j / 100.0);
    }
    io::write_csv(out / "outflow_profile.csv", {"y", "u", "u_poiseuille"}, prof);
    ChartSpec cp = make_chart(fmt::format("Profile at x = {:.3g} against Poiseuille", probe_x_),
                              "u / u_max (Poiseuille)", "(y - y_lo) / H", {ref, sph});
    cp.legend_position = "bottom-right";
    res.charts.emplace_back(out / "outflow_profile.png", std::move(cp));
    const double rms = ne ? std::sqrt(e2 / ne) : NAN;
    res.figures["profile_max_error_over_umax"] = emax / umax;
    res.figures["profile_rms_error_over_umax"] = rms / umax;
    res.summary.push_back(fmt::format(
        "  profile at x = {:.4g} ({} outputs averaged) against Poiseuille: max error {:.3f} %, "
        "RMS {:.3f} % of u_max = {:.4g}; written mass_flux.csv, outflow_profile.csv",
        probe_x_, n_avg_, 100 * emax / umax, 100 * rms / umax, umax));
  }

  static constexpr int kPoints = 20;
  Scene<2> sc_;
  double H_ = 1, probe_x_ = 0, rho0_ = 1;
  std::vector<double> y_, u_avg_;
  int n_avg_ = 0;
  std::vector<std::vector<double>> rows_;
};

}  // namespace

std::unique_ptr<Analysis<2>> make_channel_inflow_analysis(const io::Config& cfg,
                                                          const Scene<2>& scene) {
  return std::make_unique<ChannelInflow>(cfg, scene);
}

}  // namespace sph::cases
