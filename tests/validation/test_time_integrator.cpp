// The order in time of the integrators (time.integrator) on the Taylor-Green vortex
// (cases/taylor-green.toml) at a fixed spatial resolution: the velocities at t = T of runs with
// fixed steps dt, dt/2, dt/4 (the same particles, compared by id); the differences between
// successive runs fall as dt^p, p the observed order of the step. The spatial error is the same in
// all three runs and drops out. Without the particle shifting, which is a first-order step of its
// own after the corrections. The midpoint rule restarts bit for bit (the Euler step's restart tests
// are in test_restart.cpp).
#include "io/checkpoint.hpp"
#include "run_case.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace sph::testing {
namespace {

// 20 x 20 particles, the case's mesh of 1.5 dx, to t = 0.25 (the amplitude decays by 18 %).
const std::vector<std::string> kCoarse = {"particles.spacing=0.05", "scheme.aux_spacing=0.075",
                                          "scheme.shifting=none", "time.end=0.25",
                                          "output.interval=0.125", "output.vtu=false",
                                          "analysis.charts=false"};

// The velocities at the end of a run with the fixed step dt, by particle id.
std::map<long, std::array<double, 2>> final_velocities(const std::string& integrator, double dt) {
  const auto out = fresh_dir("time-order-" + integrator + "-" + std::to_string(dt));
  auto args = kCoarse;
  args.push_back("time.integrator=" + integrator);
  args.push_back(fmt::format("time.dt={:.17g}", dt));
  if (const char* e = std::getenv("TO_END")) args.push_back(std::string("time.end=") + e);
  if (const char* e = std::getenv("TO_SHIFT")) args.push_back(std::string("scheme.shifting=") + e);
  if (const char* e = std::getenv("TO_SCHEME")) args.push_back(std::string("scheme.name=") + e);
  if (const char* e = std::getenv("TO_SET")) args.push_back(e);
  if (const char* e = std::getenv("TO_N")) args.push_back(std::string("particles.spacing=") + e);
  EXPECT_EQ(run_case("taylor-green.toml", out, args), 0);
  const auto c = io::read_checkpoint(out / "checkpoint.h5");
  std::map<long, std::array<double, 2>> u;
  for (std::size_t a = 0; a < c.size(); ++a)
    u[static_cast<long>(c.id[a])] = {c.u[2 * a], c.u[2 * a + 1]};
  return u;
}

double rms_difference(const std::map<long, std::array<double, 2>>& a,
                      const std::map<long, std::array<double, 2>>& b) {
  EXPECT_EQ(a.size(), b.size());
  double sum = 0;
  for (const auto& [id, ua] : a) {
    const auto& ub = b.at(id);
    sum += (ua[0] - ub[0]) * (ua[0] - ub[0]) + (ua[1] - ub[1]) * (ua[1] - ub[1]);
  }
  return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(a.size(), 1)));
}

// log2 of the ratio of the successive differences for the steps dt, dt/2, dt/4 (powers of two, so
// that the steps land exactly on the outputs and the end).
double observed_order(const std::string& integrator, double dt) {
  const auto u1 = final_velocities(integrator, dt);
  const auto u2 = final_velocities(integrator, dt / 2);
  const auto u4 = final_velocities(integrator, dt / 4);
  const double e1 = rms_difference(u1, u2), e2 = rms_difference(u2, u4);
  ::testing::Test::RecordProperty(integrator + "_difference_dt", std::to_string(e1));
  ::testing::Test::RecordProperty(integrator + "_difference_dt_half", std::to_string(e2));
  EXPECT_GT(e2, 0.0);
  fprintf(stderr, "ORDER %s dt %g e1 %g e2 %g p %g\n", integrator.c_str(), dt, e1, e2, std::log2(e1/e2));
  return std::log2(e1 / e2);
}

// Steps 1/64, 1/128, 1/256 (the case's cfl limit at 20 x 20 is 1/123).
TEST(TimeIntegrator, MidpointIsSecondOrderInTime) {
  const double p = observed_order("midpoint", std::getenv("TO_DT") ? std::atof(std::getenv("TO_DT")) : 1.0 / 64);
  ::testing::Test::RecordProperty("midpoint_order", std::to_string(p));
  EXPECT_GT(p, 1.6);
  EXPECT_LT(p, 2.6);
}

TEST(TimeIntegrator, EulerIsFirstOrderInTime) {
  const double p = observed_order("euler", std::getenv("TO_DT") ? std::atof(std::getenv("TO_DT")) : 1.0 / 64);
  ::testing::Test::RecordProperty("euler_order", std::to_string(p));
  EXPECT_GT(p, 0.7);
  EXPECT_LT(p, 1.4);
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

// N steps + restart from checkpoint.h5 + N steps give the particles of 2N steps straight, with
// walls (the cavity) and with a moving body.
void check_midpoint_restart(const std::string& case_file, std::vector<std::string> common, int n) {
  common.push_back("time.integrator=midpoint");
  const auto straight = fresh_dir(case_file + "-midpoint-straight");
  const auto half = fresh_dir(case_file + "-midpoint-half");
  auto args = [&](int steps) {
    auto a = common;
    a.push_back("time.max_steps=" + std::to_string(steps));
    return a;
  };
  ASSERT_EQ(run_case(case_file, straight, args(2 * n)), 0);
  ASSERT_EQ(run_case(case_file, half, args(n)), 0);
  ASSERT_EQ(run_case(case_file, half, args(2 * n), false, half / "checkpoint.h5"), 0);
  const auto a = io::read_checkpoint(straight / "checkpoint.h5");
  const auto b = io::read_checkpoint(half / "checkpoint.h5");
  EXPECT_EQ(a.step, 2 * n);
  EXPECT_EQ(b.step, 2 * n);
  EXPECT_EQ(a.time, b.time);
  EXPECT_TRUE(same_bits(a.r, b.r)) << "positions";
  EXPECT_TRUE(same_bits(a.u, b.u)) << "velocities";
  EXPECT_TRUE(same_bits(a.rho, b.rho)) << "densities";
  EXPECT_TRUE(same_bits(a.p, b.p)) << "pressures";
  EXPECT_TRUE(same_bits(a.id, b.id)) << "ids";
}

TEST(TimeIntegrator, MidpointRestartIsBitIdentical) {
  check_midpoint_restart("cavity-re100.toml",
                         {"particles.spacing=0.05", "output.interval=0.05", "time.end=100"}, 25);
  check_midpoint_restart("oscillating-cylinder.toml",
                         {"particles.spacing=0.02", "output.interval=0.05"}, 20);
}

TEST(TimeIntegrator, MidpointIsRefusedWithOpenBoundaries) {
  const auto out = fresh_dir("midpoint-inflow");
  ::testing::internal::CaptureStderr();
  const int status = run_case("channel-inflow.toml", out,
                              {"particles.spacing=0.05", "time.integrator=midpoint"});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 2);
  EXPECT_NE(err.find("time.integrator"), std::string::npos) << err;
}

}  // namespace
}  // namespace sph::testing
