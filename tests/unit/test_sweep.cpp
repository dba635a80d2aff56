// sph sweep: the list options, the expansion into runs (names, overrides, dt factors) and the CSV
// table. Only the inline parts of app/sweep.hpp: no run loop.
#include "app/sweep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

namespace sph::app {
namespace {

bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(SweepLists, ParsesCommaSeparatedItems) {
  EXPECT_EQ(parse_list("a, b ,c", "--x"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_THROW(parse_list("a,,b", "--x"), std::invalid_argument);
  EXPECT_THROW(parse_list("", "--x"), std::invalid_argument);
  EXPECT_THROW(parse_list("a,", "--x"), std::invalid_argument);
}

TEST(SweepLists, NumbersMustBePositiveFiniteAndDistinct) {
  EXPECT_EQ(parse_number_list("0.5,1,2,4,8", "--dt-factors"),
            (std::vector<double>{0.5, 1, 2, 4, 8}));
  EXPECT_EQ(parse_number_list("1e-2, 0.025", "--spacings"), (std::vector<double>{0.01, 0.025}));
  for (const char* bad : {"1,x", "0", "-1", "1,1", "inf", "nan", "2.5.1", "1 2"})
    EXPECT_THROW(parse_number_list(bad, "--dt-factors"), std::invalid_argument) << bad;
  try {
    parse_number_list("1,abc", "--dt-factors");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--dt-factors"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("abc"), std::string::npos) << e.what();
  }
}

TEST(SweepLists, CountsAndSchemes) {
  EXPECT_EQ(parse_count_list("20,40,80", "--resolutions"), (std::vector<long>{20, 40, 80}));
  for (const char* bad : {"2.5", "0", "-4", "20,20", "x"})
    EXPECT_THROW(parse_count_list(bad, "--resolutions"), std::invalid_argument) << bad;
  EXPECT_EQ(parse_scheme_list("wcsph,projection-density", "--schemes"),
            (std::vector<std::string>{"wcsph", "projection-density"}));
  EXPECT_THROW(parse_scheme_list("wcsph,sph", "--schemes"), std::invalid_argument);
  EXPECT_THROW(parse_scheme_list("projection,projection", "--schemes"), std::invalid_argument);
}

SweepCaseInfo cavity() {
  SweepCaseInfo c;
  c.scheme = "projection-density";
  c.spacing = 0.0125;
  c.extent = 1.0;
  return c;  // default coefficients 0.25, 0.125, 0.25, 0.25
}

TEST(SweepExpansion, EveryCombinationInNestingOrder) {
  SweepOptions o;
  o.schemes = {"wcsph", "projection"};
  o.resolutions = {20, 40};
  o.dt_factors = {0.5, 4};
  o.overrides = {"time.end=2"};
  const auto pts = expand_sweep(o, cavity());
  ASSERT_EQ(pts.size(), 8u);
  const char* names[] = {"wcsph_n20_dt0.5",      "wcsph_n20_dt4",        "wcsph_n40_dt0.5",
                         "wcsph_n40_dt4",        "projection_n20_dt0.5", "projection_n20_dt4",
                         "projection_n40_dt0.5", "projection_n40_dt4"};
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts[i].name, names[i]);
  const auto& p = pts[1];  // wcsph, 20, factor 4
  EXPECT_EQ(p.scheme, "wcsph");
  EXPECT_EQ(p.resolution, 20);
  EXPECT_DOUBLE_EQ(p.spacing, 0.05);
  ASSERT_TRUE(p.dt_factor);
  EXPECT_EQ(*p.dt_factor, 4);
  // The sweep's own overrides come after the user's, so they win; output.vtu=false comes first, so
  // that --set output.vtu=true wins over it.
  EXPECT_EQ(p.overrides.front(), "output.vtu=false");
  EXPECT_EQ(p.overrides[1], "time.end=2");
  for (const char* s : {"scheme.name=wcsph", "particles.spacing=0.05", "time.dt=0", "time.cfl=1",
                        "time.viscous=0.5", "time.sound=1", "time.body_force=1"})
    EXPECT_TRUE(has(p.overrides, s)) << s;
}

TEST(SweepExpansion, FactorsScaleTheCasesOwnCoefficients) {
  SweepCaseInfo c = cavity();
  c.cfl = 0.1;
  c.viscous = 0.05;
  SweepOptions o;
  o.dt_factors = {2};
  const auto pts = expand_sweep(o, c);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].scheme, "projection-density");  // the case's scheme
  EXPECT_EQ(pts[0].name, "projection-density_n80_dt2");
  EXPECT_TRUE(has(pts[0].overrides, "time.cfl=0.2"));
  EXPECT_TRUE(has(pts[0].overrides, "time.viscous=0.1"));
  // No spacing asked for: the case's spacing is not overridden.
  for (const auto& s : pts[0].overrides) EXPECT_EQ(s.find("particles.spacing"), std::string::npos);
}

TEST(SweepExpansion, WithoutFactorsTheCasesStepIsKept) {
  SweepOptions o;
  o.spacings = {0.05, 0.03};
  const auto pts = expand_sweep(o, cavity());
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].name, "projection-density_n20_dtcase");
  EXPECT_EQ(pts[1].name, "projection-density_dx0.03_dtcase");  // 1 / 0.03 is not whole
  EXPECT_FALSE(pts[0].dt_factor);
  for (const auto& s : pts[0].overrides) EXPECT_NE(s.rfind("time.", 0), 0u) << s;
}

TEST(SweepExpansion, RefusesSpacingsAndResolutionsTogether) {
  SweepOptions o;
  o.spacings = {0.05};
  o.resolutions = {20};
  EXPECT_THROW(expand_sweep(o, cavity()), std::invalid_argument);
  SweepOptions same;  // 0.05 and 1/20 name the same folder
  same.spacings = {0.05, 0.0500000001};
  EXPECT_THROW(expand_sweep(same, cavity()), std::invalid_argument);
}

TEST(SweepExpansion, VaryGivesEveryCombinationOfTheKeysValuesInnermost) {
  SweepOptions o;
  o.dt_factors = {1, 2};
  o.vary = {parse_vary("time.integrator=euler,midpoint"), parse_vary("scheme.eta2_factor = 0.01")};
  const auto pts = expand_sweep(o, cavity());
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_EQ(pts[0].name, "projection-density_n80_dt1_integrator-euler_eta2-factor-0.01");
  EXPECT_EQ(pts[1].name, "projection-density_n80_dt1_integrator-midpoint_eta2-factor-0.01");
  EXPECT_EQ(pts[3].name, "projection-density_n80_dt2_integrator-midpoint_eta2-factor-0.01");
  // The varied keys come last, after the dt factor's coefficients: a varied time.cfl wins.
  EXPECT_EQ(pts[1].overrides[pts[1].overrides.size() - 2], "time.integrator=midpoint");
  EXPECT_EQ(pts[1].overrides.back(), "scheme.eta2_factor=0.01");
  EXPECT_EQ(varied_text(pts[1]), "time.integrator=midpoint scheme.eta2_factor=0.01");
  SweepOptions cfl;
  cfl.dt_factors = {2};
  cfl.vary = {parse_vary("time.cfl=0.5")};
  const auto c = expand_sweep(cfl, cavity());
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].overrides.back(), "time.cfl=0.5");
  EXPECT_EQ(c[0].name, "projection-density_n80_dt2_cfl-0.5");
}

TEST(SweepExpansion, VaryRefusesWhatMakesNoList) {
  for (const char* bad :
       {"time.integrator", "=euler", "time.integrator=", "time.cfl=0.5,,1", "time.cfl=0.5,0.5"})
    EXPECT_THROW(parse_vary(bad), std::invalid_argument) << bad;
  SweepOptions o;
  o.vary = {parse_vary("time.cfl=0.5"), parse_vary("time.cfl=0.25")};
  EXPECT_THROW(expand_sweep(o, cavity()), std::invalid_argument);
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

TEST(SweepTable, OneRowPerRunWithTheUnionOfFigures) {
  SweepOptions o;
  o.schemes = {"wcsph"};
  o.dt_factors = {1, 8};
  const auto pts = expand_sweep(o, cavity());
  std::vector<SweepRow> rows(2);
  rows[0].point = pts[0];
  rows[0].particles = 6400;
  rows[0].steps = 100;
  rows[0].particle_steps = 640000;
  rows[0].dt = 0.0005;
  rows[0].wall_seconds = 1.5;
  rows[0].status = "ok";
  rows[0].exit_code = 0;
  rows[0].end_time = 1;
  rows[0].time_reached = 1;
  rows[0].figures = {{"u_rms_error", 0.0017}, {"v_rms_error", 0.0061}};
  rows[1].point = pts[1];
  rows[1].particles = 6400;
  rows[1].steps = 7;
  rows[1].status = "blow-up";
  rows[1].exit_code = 3;
  rows[1].blowup_step = 7;
  rows[1].blowup_time = 0.028;
  rows[1].figures = {{"wall_reflections", 2}};

  const auto t = parse_csv(sweep_csv(rows));
  ASSERT_EQ(t.size(), 3u);
  const auto& h = t[0];
  auto col = [&](const std::string& name) {
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return static_cast<std::size_t>(it - h.begin());
  };
  for (const auto& r : t) ASSERT_EQ(r.size(), h.size());
  EXPECT_EQ(h.size(), sweep_columns(rows).size());
  EXPECT_EQ(t[1][col("run")], "wcsph_n80_dt1");
  EXPECT_EQ(t[1][col("scheme")], "wcsph");
  EXPECT_EQ(t[1][col("dt_factor")], "1");
  EXPECT_EQ(t[1][col("particle_steps")], "640000");
  EXPECT_EQ(t[1][col("status")], "ok");
  EXPECT_EQ(t[1][col("stable")], "1");
  EXPECT_EQ(t[2][col("stable")], "0");
  EXPECT_EQ(t[1][col("u_rms_error")], "0.0017");
  EXPECT_EQ(t[1][col("wall_reflections")], "");  // figures the run does not have stay empty
  EXPECT_EQ(t[1][col("blowup_step")], "");
  EXPECT_EQ(t[2][col("status")], "blow-up");
  EXPECT_EQ(t[2][col("exit_code")], "3");
  EXPECT_EQ(t[2][col("blowup_step")], "7");
  EXPECT_EQ(t[2][col("blowup_time")], "0.028");
  EXPECT_EQ(t[2][col("dt_factor")], "8");
  EXPECT_EQ(t[2][col("wall_seconds")], "");  // NaN: not measured
  EXPECT_EQ(t[2][col("u_rms_error")], "");
  EXPECT_EQ(t[1][col("varied")], "");  // no --vary
  EXPECT_EQ(default_sweep_figures(rows), (std::vector<std::string>{"u_rms_error", "v_rms_error"}));
  rows[1].figures["v_rms_error_reference"] = 0.002;  // the cavity's error against Marchi et al.
  EXPECT_EQ(default_sweep_figures(rows),
            (std::vector<std::string>{"u_rms_error", "v_rms_error", "v_rms_error_reference"}));
}

TEST(SweepTable, ARunThatEndsWithHugeErrorsIsNotStable) {
  SweepRow r;
  r.status = "ok";
  r.figures = {{"max_rel_error", 0.0047}, {"density_rms_final", 3.0}};
  EXPECT_TRUE(sweep_row_stable(r));   // only error figures count
  r.figures["max_rel_error"] = 26.6;  // measured: wcsph on Poiseuille at 4 x the limit
  EXPECT_FALSE(sweep_row_stable(r));
  r.figures["max_rel_error"] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(sweep_row_stable(r));
  r.figures.clear();
  r.status = "blow-up";
  EXPECT_FALSE(sweep_row_stable(r));
}

// sph sweep --jobs N: N runs x their threads never exceed the cores (one thread each at least).
TEST(SweepJobs, ThreadsPerRunShareTheCores) {
  EXPECT_EQ(sweep_threads_per_run(1, 2, 2), 2);
  EXPECT_EQ(sweep_threads_per_run(2, 2, 2), 1);
  EXPECT_EQ(sweep_threads_per_run(3, 2, 2), 1);  // more jobs than cores: one thread each
  EXPECT_EQ(sweep_threads_per_run(2, 8, 8), 4);
  EXPECT_EQ(sweep_threads_per_run(3, 8, 8), 2);
  EXPECT_EQ(sweep_threads_per_run(2, 8, 2), 1);  // OMP_NUM_THREADS above the cores
  EXPECT_EQ(sweep_threads_per_run(2, 1, 8), 1);  // OMP_NUM_THREADS=1 stays one
}

}  // namespace
}  // namespace sph::app
