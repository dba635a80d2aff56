// The order in time of the integrators (time.integrator) at a fixed spatial resolution: the
// velocities at t = T of runs with fixed steps dt, dt/2, dt/4 (the same particles, compared by
// id); the differences between successive runs fall as dt^p, p the observed order of the step. The
// spatial error is the same in all three runs and drops out. The midpoint rule is refused with open
// boundaries (its restart tests are in test_restart.cpp).
//
// The order is measured with wcsph on the Taylor-Green vortex (cases/taylor-green.toml, no
// shifting): measured when the test was written, midpoint 1.99, Euler 1.01. With the projection
// schemes the differences stop falling as dt^2 (bench/results/history-cavity.md: the discrete
// projection leaves a part of each step's divergence, a first-order term in dt, and at a mesh
// finer than dx a per-projection error that grows with the number of steps), so there the test
// asks for a smaller difference than Euler's at the same steps (start-up Poiseuille flow,
// projection-density: 5.3e-5 against 3.2e-4 measured).
#include "io/checkpoint.hpp"
#include "run_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace sph::testing {
namespace {

using Velocities = std::map<long, std::array<double, 2>>;

// The velocities at the end of a run of `case_file` with the fixed step dt, by particle id.
Velocities final_velocities(const std::string& case_file, std::vector<std::string> args,
                            const std::string& integrator, double dt) {
  const auto out = fresh_dir(fmt::format("time-order-{}-{}-{:.17g}", case_file, integrator, dt));
  args.push_back("time.integrator=" + integrator);
  args.push_back(fmt::format("time.dt={:.17g}", dt));
  args.push_back("output.vtu=false");
  args.push_back("analysis.charts=false");
  EXPECT_EQ(run_case(case_file, out, args), 0);
  const auto c = io::read_checkpoint(out / "checkpoint.h5");
  Velocities u;
  for (std::size_t a = 0; a < c.size(); ++a)
    u[static_cast<long>(c.id[a])] = {c.u[2 * a], c.u[2 * a + 1]};
  return u;
}

double rms_difference(const Velocities& a, const Velocities& b) {
  EXPECT_EQ(a.size(), b.size());
  double sum = 0;
  for (const auto& [id, ua] : a) {
    const auto& ub = b.at(id);
    sum += (ua[0] - ub[0]) * (ua[0] - ub[0]) + (ua[1] - ub[1]) * (ua[1] - ub[1]);
  }
  return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(a.size(), 1)));
}

// The differences |u(dt) - u(dt/2)| and |u(dt/2) - u(dt/4)| (steps of powers of two, so that they
// land exactly on the outputs and the end).
std::pair<double, double> differences(const std::string& case_file,
                                      const std::vector<std::string>& args,
                                      const std::string& integrator, double dt) {
  const auto u1 = final_velocities(case_file, args, integrator, dt);
  const auto u2 = final_velocities(case_file, args, integrator, dt / 2);
  const auto u4 = final_velocities(case_file, args, integrator, dt / 4);
  const double e1 = rms_difference(u1, u2), e2 = rms_difference(u2, u4);
  ::testing::Test::RecordProperty(integrator + "_difference_dt", std::to_string(e1));
  ::testing::Test::RecordProperty(integrator + "_difference_dt_half", std::to_string(e2));
  EXPECT_GT(e2, 0.0);
  return {e1, e2};
}

// Taylor-Green at 20 x 20, wcsph (c = 10), to t = 1/8 with the steps 1/512, 1/1024, 1/2048 (the
// sound limit is 1/615), from the perfect lattice (from the case's jittered start Euler's observed
// order is 1.36, near this test's bound: the start's rearrangement enters the differences).
const std::vector<std::string> kTaylorGreen = {
    "particles.spacing=0.05", "particles.layout=\"lattice\"",
    "scheme.name=wcsph",      "scheme.shifting=none",
    "time.end=0.125",         "output.interval=0.0625"};

double taylor_green_order(const std::string& integrator) {
  const auto [e1, e2] = differences("taylor-green.toml", kTaylorGreen, integrator, 1.0 / 512);
  const double p = std::log2(e1 / e2);
  ::testing::Test::RecordProperty(integrator + "_order", std::to_string(p));
  return p;
}

TEST(TimeIntegrator, MidpointIsSecondOrderInTime) {
  const double p = taylor_green_order("midpoint");
  EXPECT_GT(p, 1.6);
  EXPECT_LT(p, 2.6);
}

TEST(TimeIntegrator, EulerIsFirstOrderInTime) {
  const double p = taylor_green_order("euler");
  EXPECT_GT(p, 0.7);
  EXPECT_LT(p, 1.4);
}

// Start-up Poiseuille flow (cases/poiseuille.toml, 20 across) with projection-density, to
// t = 1/8 with the steps 1/2048, 1/4096, 1/8192 (the viscous limit is 1/1894).
TEST(TimeIntegrator, MidpointHasTheSmallerTimeErrorWithTheProjection) {
  const std::vector<std::string> args = {"scheme.name=projection-density", "time.end=0.125",
                                         "output.interval=0.0625"};
  const double euler = differences("poiseuille.toml", args, "euler", 1.0 / 2048).first;
  const double midpoint = differences("poiseuille.toml", args, "midpoint", 1.0 / 2048).first;
  EXPECT_LT(midpoint, euler / 3);
}

// The numerical viscosity of the Euler step's projection, of order U^2 dt (the projection shortens
// each velocity it turns, sim/solver.cpp leapfrog_kick): Taylor-Green at Re 1000 (the case at
// 50 x 50, projection-density with shifting, from the perfect lattice) to t = 1 at time.cfl = 0.5.
// Measured when the test was written: decay rate +127 % off -8 pi^2 nu with euler, +2.1 % with
// leapfrog (whose kick keeps |U|; from the jittered start +129 % and +3.4 %); a leapfrog without
// the reflection (the Euler step) or with the projection at the half step's velocity alone fails.
double taylor_green_re1000_rate_error(const std::string& integrator) {
  const auto out = fresh_dir("taylor-green-re1000-" + integrator);
  EXPECT_EQ(run_case("taylor-green.toml", out,
                     {"fluid.viscosity=0.001", "particles.layout=\"lattice\"", "time.end=1",
                      "time.cfl=0.5", "output.vtu=false", "analysis.charts=false",
                      "time.integrator=" + integrator}),
            0);
  const double e = read_summary(out).at("decay_rate_error");
  ::testing::Test::RecordProperty(integrator + "_decay_rate_error", std::to_string(e));
  return e;
}

TEST(TimeIntegrator, LeapfrogHasNoNumericalViscosityOfTheProjection) {
  EXPECT_LT(std::abs(taylor_green_re1000_rate_error("leapfrog")), 0.1);
  EXPECT_GT(taylor_green_re1000_rate_error("euler"), 0.5);
}

// The leapfrog's two-step mode with an inlet and an outlet (sim/solver.cpp leapfrog_kick,
// sim/mesh_corrections.hpp filter_leapfrog_source): the kinetic energy's alternating part,
// rms over t > 0.5 of (KE^{n+1} - 2 KE^n + KE^{n-1}) / 4, over its mean, on the channel with a plug
// inflow at dx = 0.05 to t = 2. Measured when the test was written: euler 1.67e-3; leapfrog before
// the half-kick start 2.62e-2 (the reflection of the fluid at rest doubled the impulsive start),
// with it 3.6e-3, with time.leapfrog_filter = 0.5 2.1e-3.
double kinetic_energy_alternation(const std::vector<std::string>& extra) {
  std::string tag;
  for (const auto& kv : extra) tag += fmt::format("-{}", kv.substr(kv.find('=') + 1));
  const auto out = fresh_dir("two-step-mode" + tag);
  std::vector<std::string> args = {"particles.spacing=0.05", "time.end=2", "output.vtu=false",
                                   "analysis.charts=false"};
  args.insert(args.end(), extra.begin(), extra.end());
  EXPECT_EQ(run_case("channel-inflow.toml", out, args), 0);
  std::ifstream in(out / "diagnostics.csv");
  std::string line;
  std::getline(in, line);  // step,time,dt,kinetic_energy,...
  std::vector<double> t, ke;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string step, time, dt, k;
    std::getline(row, step, ',');
    std::getline(row, time, ',');
    std::getline(row, dt, ',');
    std::getline(row, k, ',');
    t.push_back(std::stod(time));
    ke.push_back(std::stod(k));
  }
  double sum = 0, mean = 0, count = 0;
  for (std::size_t i = 1; i + 1 < ke.size(); ++i) {
    if (t[i] <= 0.5) continue;
    const double d = (ke[i + 1] - 2.0 * ke[i] + ke[i - 1]) / 4.0;
    sum += d * d;
    mean += ke[i];
    count += 1;
  }
  EXPECT_GT(count, 100);
  return std::sqrt(sum / std::max(count, 1.0)) / (mean / std::max(count, 1.0));
}

TEST(TimeIntegrator, LeapfrogWithAnInletHasNoTwoStepMode) {
  const double euler = kinetic_energy_alternation({"time.integrator=euler"});
  const double leapfrog = kinetic_energy_alternation({"time.integrator=leapfrog"});
  const double filtered =
      kinetic_energy_alternation({"time.integrator=leapfrog", "time.leapfrog_filter=0.5"});
  EXPECT_LT(leapfrog, 4.0 * euler) << "leapfrog " << leapfrog << ", euler " << euler;
  EXPECT_LT(filtered, 1.6 * euler) << "filtered " << filtered << ", euler " << euler;
}

TEST(TimeIntegrator, MidpointIsRefusedWithOpenBoundaries) {
  const auto out = fresh_dir("midpoint-inflow");
  ::testing::internal::CaptureStderr();
  const int status =
      run_case("channel-inflow.toml", out, {"particles.spacing=0.05", "time.integrator=midpoint"});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 2);
  EXPECT_NE(err.find("time.integrator"), std::string::npos) << err;
}

}  // namespace
}  // namespace sph::testing
