// Rendering regression tests (OSMesa route): frames and charts against PNG baselines.
#include <dlfcn.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <numbers>
#include <sstream>

#include "fixtures.hpp"
#include "render/colormap.hpp"
#include "render/field.hpp"
#include "render/image.hpp"
#include "render/render.hpp"
#include "render_test_support.hpp"

namespace sph::render {
namespace {

using namespace sph::render::testing;
namespace fs = std::filesystem;

constexpr int kSize = 512;  // test frames are 512 x 512

ParticleView<2> view_of(const Particles<2>& ps, double time, long step) {
  return make_view(ps, time, step, Box<2>{});
}

FrameOptions base_options(const std::string& color_by, const std::string& title) {
  FrameOptions o;
  o.width = kSize;
  o.height = kSize;
  o.color_by = color_by;
  o.title = title;
  return o;
}

fs::path render_to(const FrameOptions& o, const Particles<2>& ps, const std::string& name,
                   double time = 0.125, long step = 250) {
  const fs::path png = output_dir() / (name + ".png");
  FrameRenderer renderer(o);
  renderer.render(view_of(ps, time, step), png);
  EXPECT_TRUE(fs::exists(png));
  return png;
}

FrameOptions vortex_options() {
  FrameOptions o = base_options("pressure", "vortex");
  o.glyphs = true;
  o.streamlines = true;
  return o;
}

TEST(RenderEnvironment, NoDisplayAndShimsInThisExecutable) {
  EXPECT_EQ(std::getenv("DISPLAY"), nullptr);
  // This executable links only sph_render: the shims must have come with it.
  Dl_info glew{}, self{};
  ASSERT_NE(dladdr(dlsym(RTLD_DEFAULT, "glewInit"), &glew), 0);
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&view_of), &self), 0);
  EXPECT_STREQ(glew.dli_fname, self.dli_fname) << "glewInit must resolve to the executable";
  Dl_info gl{};
  ASSERT_NE(dladdr(dlsym(RTLD_DEFAULT, "glGetString"), &gl), 0);
  EXPECT_NE(std::string(gl.dli_fname).find("libOSMesa"), std::string::npos)
      << "gl* symbols resolve to " << gl.dli_fname << ", not libOSMesa (link order)";
}

TEST(RenderFrame, ShearFlowBySpeed) {
  FrameOptions o = base_options("speed", "shear flow");
  const fs::path png = render_to(o, shear_flow(), "shear_speed");
  check_baseline(png, "shear_speed");
}

TEST(RenderFrame, VortexByPressureWithGlyphsAndStreamlines) {
  const fs::path png = render_to(vortex_options(), vortex(), "vortex_pressure");
  check_baseline(png, "vortex_pressure");
}

TEST(RenderFrame, TwoPhasesByPhase) {
  FrameOptions o = base_options("phase", "two phases");
  o.streamlines = false;
  const fs::path png = render_to(o, two_phases(), "two_phases");
  check_baseline(png, "two_phases");
}

TEST(RenderFrame, CavityStreamFunctionByDensity) {
  FrameOptions o = base_options("speed", "cavity-like");
  o.stream_function = true;
  o.streamlines = false;
  o.glyphs = false;
  o.velocity_scale = 1.0;
  const fs::path png = render_to(o, cavity_like(), "cavity_psi");
  check_baseline(png, "cavity_psi");
}

// A 4 x 1 channel with inlet and outlet zones: the image keeps the requested width and is as high
// as the domain needs (no blank half), the y axis left of the inlet zone's particles.
TEST(RenderFrame, ChannelFitsTheDomainsAspectRatio) {
  FrameOptions o = base_options("speed", "channel");
  const fs::path png = output_dir() / "channel_speed.png";
  FrameRenderer renderer(o);
  renderer.render(make_view(channel(), 1.0, 500, Box<2>{Vec<2>(0.0, 0.0), Vec<2>(4.0, 1.0)}), png);
  const Image image = read_png(png);
  EXPECT_EQ(image.width, kSize);
  EXPECT_LT(image.height, kSize / 2);
  check_baseline(png, "channel_speed");
}

// A title longer than the image is wide (a case's description with the time and step) is set
// smaller so that it fits: the title band's first and last columns stay white.
TEST(RenderFrame, LongTitleFitsTheWidth) {
  FrameOptions o = base_options("speed", "channel");
  o.title = "Schaefer-Turek 2D-2: vortex shedding behind a cylinder in a channel, Re = 100";
  const fs::path png = output_dir() / "channel_long_title.png";
  FrameRenderer(o).render(
      make_view(channel(), 1.0, 500, Box<2>{Vec<2>(0.0, 0.0), Vec<2>(4.0, 1.0)}), png);
  const Image image = read_png(png);
  int dark = 0, band_dark = 0;
  const int band = static_cast<int>(0.065 * o.height);
  for (int y = 0; y < band; ++y) {
    for (int x = 0; x < image.width; ++x) band_dark += image.at(x, y)[0] < 128 ? 1 : 0;
    for (int x : {0, 1, 2, image.width - 3, image.width - 2, image.width - 1})
      dark += image.at(x, y)[0] < 128 ? 1 : 0;
  }
  EXPECT_GT(band_dark, 100);  // the title is drawn
  EXPECT_EQ(dark, 0);         // and does not reach the edges
}

// A renderer reused for a later frame draws what a fresh one draws (the channel's frames of one
// run: zone particles must not keep an earlier frame's look).
TEST(RenderFrame, ReusedRendererDrawsLikeAFreshOne) {
  const Box<2> box{Vec<2>(0.0, 0.0), Vec<2>(4.0, 1.0)};
  Particles<2> first = channel();
  for (auto& u : first.u) u = Vec<2>::Zero();
  const Particles<2> later = channel();
  const fs::path dir = output_dir() / "reuse";
  fs::create_directories(dir);
  const FrameOptions o = base_options("speed", "channel");
  FrameRenderer reused(o);
  reused.render(make_view(first, 0.0, 0, box), dir / "first.png");
  reused.render(make_view(later, 1.0, 500, box), dir / "reused.png");
  FrameRenderer(o).render(make_view(later, 1.0, 500, box), dir / "fresh.png");
  const Difference d = compare(read_png(dir / "reused.png"), read_png(dir / "fresh.png"));
  EXPECT_EQ(d.max_channel, 0) << describe(d);
}

// A tall domain keeps the requested height and gets a narrower image.
TEST(RenderFrame, TallDomainKeepsTheHeight) {
  Particles<2> ps = shear_flow(30);
  for (auto& r : ps.r) r.y() *= 2.0;
  FrameOptions o = base_options("speed", "tall");
  o.width = o.height = 256;
  const fs::path png = output_dir() / "tall_speed.png";
  FrameRenderer(o).render(make_view(ps, 0.0, 0, Box<2>{Vec<2>(0.0, 0.0), Vec<2>(1.0, 2.0)}), png);
  const Image image = read_png(png);
  EXPECT_EQ(image.height, 256);
  EXPECT_LT(image.width, 220);
  expect_not_blank(image, png.string());
}

// Vorticity on the interpolation grid, symmetric about 0 in a diverging map: the Gaussian vortex's
// positive core inside its negative ring.
TEST(RenderFrame, VortexByVorticity) {
  FrameOptions o = base_options("vorticity", "vortex");
  o.streamlines = false;
  const fs::path png = render_to(o, vortex(), "vortex_vorticity");
  check_baseline(png, "vortex_vorticity");
}

// A fluid at rest (t = 0): pressure zero everywhere gets a bar of -1 .. 1, not -1e-12 .. 1e-12.
TEST(RenderFrame, UniformFieldAtRest) {
  Particles<2> ps = lattice(30);
  FrameOptions o = base_options("pressure", "at rest");
  o.width = o.height = 256;
  const fs::path png = render_to(o, ps, "rest_pressure", 0.0, 0);
  check_baseline(png, "rest_pressure");
  o.color_by = "vorticity";
  FrameRenderer(o).render(view_of(ps, 0.0, 0), output_dir() / "rest_vorticity.png");
  expect_not_blank(read_png(output_dir() / "rest_vorticity.png"), "rest_vorticity.png");
}

TEST(RenderRange, UniformFieldsGetTheirNaturalScale) {
  using detail::uniform_field_range;
  using Range = std::pair<double, double>;
  EXPECT_EQ(uniform_field_range("speed", 0.0, 0.0, 0.0, 1.0, 1.0), Range(0.0, 1.0));
  EXPECT_EQ(uniform_field_range("speed", 0.0, 1e-15, 2.0, 1.0, 1.0), Range(0.0, 2.0));
  EXPECT_EQ(uniform_field_range("pressure", -1e-13, 1e-13, 0.0, 1.0, 1.0), Range(-1.0, 1.0));
  EXPECT_EQ(uniform_field_range("pressure", 0.0, 0.0, 2.0, 1000.0, 1.0), Range(-4000.0, 4000.0));
  const Range rho = uniform_field_range("density", 1.0, 1.0, 0.0, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(rho.first, 0.99);
  EXPECT_DOUBLE_EQ(rho.second, 1.01);
  EXPECT_EQ(uniform_field_range("vorticity", 0.0, 0.0, 1.0, 1.0, 4.0), Range(-0.25, 0.25));
  // A lattice (disorder 0 to round-off): the run's warning threshold each side of 0.
  EXPECT_EQ(uniform_field_range("disorder", -1e-16, 1e-16, 1.0, 1.0, 1.0), Range(-0.05, 0.05));
  // Ranges that are not uniform stay as they are.
  EXPECT_EQ(uniform_field_range("pressure", -0.5, 0.25, 0.0, 1.0, 1.0), Range(-0.5, 0.25));
  EXPECT_EQ(uniform_field_range("speed", 0.0, 1e-6, 0.0, 1.0, 1.0), Range(0.0, 1e-6));
}

// A wide two-phase frame: the phase legend fits the low scalar-bar pane.
TEST(RenderFrame, WideTwoPhasesKeepTheirLegend) {
  Particles<2> ps = two_phases(30);
  for (auto& r : ps.r) r.x() *= 3.0;
  FrameOptions o = base_options("phase", "wide two phases");
  o.phase_names = {"rho 1", "rho 2"};
  const fs::path png = output_dir() / "wide_phases.png";
  FrameRenderer(o).render(make_view(ps, 0.0, 0, Box<2>{Vec<2>(0.0, 0.0), Vec<2>(3.0, 1.0)}), png);
  const Image image = read_png(png);
  EXPECT_EQ(image.width, kSize);
  EXPECT_LT(image.height, kSize / 2);
  expect_not_blank(image, png.string());
}

// The metric must catch real changes: another colour map, and a missing glyph layer.
TEST(RenderCompare, DifferentColourMapFails) {
  if (refreshing()) GTEST_SKIP() << "baselines are being refreshed";
  FrameOptions o = vortex_options();
  o.colormap = "jet";
  const fs::path png = render_to(o, vortex(), "vortex_pressure_jet");
  const Image image = read_png(png);
  expect_not_blank(image, png.string());
  const Difference d = compare(image, read_png(baseline_dir() / "vortex_pressure.png"));
  EXPECT_FALSE(within(d)) << "a different colour map passed the comparison: " << describe(d);
  std::cout << "colour map change: " << describe(d) << "\n";
}

TEST(RenderCompare, MissingGlyphLayerFails) {
  if (refreshing()) GTEST_SKIP() << "baselines are being refreshed";
  FrameOptions o = vortex_options();
  o.glyphs = false;
  const fs::path png = render_to(o, vortex(), "vortex_pressure_noglyphs");
  const Image image = read_png(png);
  expect_not_blank(image, png.string());
  const Difference d = compare(image, read_png(baseline_dir() / "vortex_pressure.png"));
  EXPECT_FALSE(within(d)) << "a missing glyph layer passed the comparison: " << describe(d);
  std::cout << "missing glyphs: " << describe(d) << "\n";
}

TEST(RenderCompare, IdenticalImagesMatchAndTinyNoiseIsTolerated) {
  Image a;
  a.width = a.height = 100;
  a.rgb.assign(100 * 100 * 3, 200);
  Image b = a;
  EXPECT_TRUE(within(compare(a, b)));
  for (int k = 0; k < 20; ++k) b.rgb[3 * (k * 37)] = 0;  // 20 edge-like pixels: 0.2 %
  EXPECT_TRUE(within(compare(a, b))) << describe(compare(a, b));
  for (int k = 0; k < 100; ++k) b.rgb[3 * (k * 91)] = 0;  // 1 %
  EXPECT_FALSE(within(compare(a, b)));
  Image c = a;
  c.width = 50;
  EXPECT_FALSE(compare(a, c).same_size);
}

TEST(RenderFrame, DeterministicAndReusable) {
  FrameRenderer renderer(base_options("density", "determinism"));
  const Particles<2> ps = shear_flow(30);
  // A folder of its own: other render tests write into output_dir() concurrently under ctest -j.
  const fs::path dir = output_dir() / "determinism";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path a = dir / "det_a.png", b = dir / "det_b.png";
  renderer.render(view_of(ps, 1.0, 10), a);
  renderer.render(view_of(ps, 1.0, 10), b);
  const Difference d = compare(read_png(a), read_png(b));
  EXPECT_EQ(d.max_channel, 0) << describe(d);
  // Atomic write: nothing but the final files in the folder.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 2);
  EXPECT_FALSE(renderer.context_info().empty());
  EXPECT_GT(renderer.last_timings().total, 0.0);
  std::cout << "context: " << renderer.context_info() << "\n";
}

TEST(RenderFrame, ColourByEveryKey) {
  const Particles<2> ps = two_phases(30);
  for (const char* key : {"speed", "pressure", "density", "vorticity", "phase"}) {
    FrameOptions o = base_options(key, key);
    o.width = o.height = 256;
    const fs::path png = output_dir() / (std::string("key_") + key + ".png");
    FrameRenderer(o).render(view_of(ps, 0.0, 0), png);
    expect_not_blank(read_png(png), png.string());
  }
}

TEST(RenderErrors, ClearErrorsNotBlackImages) {
  FrameOptions bad = base_options("curl", "");
  EXPECT_THROW(FrameRenderer{bad}, RenderError);
  FrameOptions map = base_options("speed", "");
  map.colormap = "rainbow-unicorn";
  EXPECT_THROW(FrameRenderer{map}, RenderError);
  // This executable is linked for OSMesa: EGL must refuse clearly instead of drawing black.
  FrameOptions egl = base_options("speed", "");
  egl.backend = Backend::EGL;
  try {
    FrameRenderer r(egl);
    FAIL() << "EGL in an OSMesa-linked executable should throw";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("sph_render_egl"), std::string::npos) << e.what();
  }
  // An empty domain cannot be framed.
  FrameRenderer r(base_options("speed", ""));
  const Particles<2> ps = shear_flow(10);
  ParticleView<2> v = view_of(ps, 0, 0);
  v.domain.hi = v.domain.lo;
  EXPECT_THROW(r.render(v, output_dir() / "never.png"), RenderError);
  EXPECT_FALSE(fs::exists(output_dir() / "never.png"));
}

TEST(RenderChart, ProfilesWithPointsAndLogChart) {
  ChartSpec spec;
  spec.title = "Couette profiles";
  spec.x_label = "u / U";
  spec.y_label = "y / L";
  int colour = 0;
  for (double t : {0.25, 0.5, 1.0}) {
    Series s;
    s.color_index = colour;
    s.label = "analytic, 4(nu t)^1/2 / L = " + std::to_string(t).substr(0, 4);
    Series p;
    p.label = "SPH, " + std::to_string(t).substr(0, 4);
    p.style = Series::Style::Points;
    p.color_index = colour++;
    for (int k = 0; k <= 40; ++k) {
      const double y = k / 40.0;
      s.x.push_back(std::erfc((1.0 - y) / t));
      s.y.push_back(y);
      if (k % 4 == 0) {
        p.x.push_back(std::erfc((1.0 - y) / t) * (1.0 + 0.02 * std::sin(7.0 * y)));
        p.y.push_back(y);
      }
    }
    spec.series.push_back(s);
    spec.series.push_back(p);
  }
  spec.legend_position = "bottom-right";
  spec.x_range = std::make_pair(0.0, 1.0);
  spec.y_range = std::make_pair(0.0, 1.0);
  const fs::path png = output_dir() / "chart_profiles.png";
  write_chart(spec, png);
  check_baseline(png, "chart_profiles");

  ChartSpec log;
  log.title = "density rms";
  log.x_label = "t";
  log.y_label = "rms(rho / rho0 - 1)";
  log.log_y = true;
  Series decay;
  decay.label = "decay";
  decay.style = Series::Style::LinePoints;
  for (int k = 0; k < 50; ++k) {
    decay.x.push_back(0.1 * k);
    decay.y.push_back(0.1 * std::exp(-0.8 * k * 0.1) + 1e-4);
  }
  log.series.push_back(decay);
  const fs::path log_png = output_dir() / "chart_log.png";
  write_chart(log, log_png);
  expect_not_blank(read_png(log_png), log_png.string());
  log.series[0].y[3] = -1.0;
  EXPECT_THROW(write_chart(log, output_dir() / "bad.png"), RenderError);
}

// Runs f with file descriptor 2 sent to a file of its own; returns what was written to it.
std::string stderr_of(const std::string& name, const std::function<void()>& f) {
  const fs::path file = output_dir() / (name + ".stderr.txt");
  std::fflush(stderr);
  std::cerr.flush();
  const int saved = ::dup(2);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  EXPECT_GE(fd, 0);
  ::dup2(fd, 2);
  ::close(fd);
  std::string failure;
  try {
    f();
  } catch (const std::exception& e) {
    failure = e.what();
  }
  std::fflush(stderr);
  std::cerr.flush();
  ::dup2(saved, 2);
  ::close(saved);
  EXPECT_EQ(failure, "") << name;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// VTK reports an error for a line of fewer than 2 points and prints it with colour codes: a
// one-point series is drawn as a marker, an empty one not at all, and nothing reaches stderr.
TEST(RenderChart, OnePointSeriesWritesNothingToStderr) {
  ChartSpec spec;
  spec.title = "one point";
  spec.x_label = "t";
  spec.y_label = "y";
  Series one;
  one.label = "one point";
  one.x = {0.5};
  one.y = {2.0};
  Series none;
  none.label = "no point";
  Series nan_line;
  nan_line.label = "NaN but one";
  nan_line.x = {0.0, 1.0, 2.0};
  nan_line.y = {NAN, 1.0, NAN};
  Series line;
  line.label = "line";
  line.x = {0.0, 1.0};
  line.y = {1.0, 3.0};
  spec.series = {one, none, nan_line, line};
  const fs::path png = output_dir() / "chart_one_point.png";
  const std::string err = stderr_of("chart_one_point", [&] { write_chart(spec, png); });
  EXPECT_EQ(err, "") << "VTK printed to stderr";
  expect_not_blank(read_png(png), png.string());
  // One-point series alone, in a log chart.
  spec.series = {one};
  spec.log_y = true;
  const std::string err_log = stderr_of("chart_one_point_log", [&] { write_chart(spec, png); });
  EXPECT_EQ(err_log, "");
  // No point at all (a run restarted past its end): a clear error, still nothing on stderr.
  spec.series = {none};
  spec.log_y = false;
  std::string message;
  const std::string err_none = stderr_of("chart_no_point", [&] {
    try {
      write_chart(spec, output_dir() / "chart_no_point.png");
    } catch (const RenderError& e) {
      message = e.what();
    }
  });
  EXPECT_EQ(err_none, "");
  EXPECT_EQ(message, "sph::render: chart 'one point' has no data point to draw");
}

// Layout: the title in a band of its own (clear of the top tick label and the legend); a log axis
// ends on labelled 1-2-5 values; a curve beyond a given axis range is clipped at the frame.
TEST(RenderChart, TitleClearOfPlotAndLogRangeOnLabelledValues) {
  ChartSpec spec;
  spec.title = "Rayleigh-Taylor: interface amplitude";
  spec.x_label = "time";
  spec.y_label = "amplitude";
  spec.log_y = true;
  Series theory, sph;
  theory.label = "linear theory";
  sph.label = "SPH amplitude";
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.1 * k;
    sph.x.push_back(t);
    sph.y.push_back(0.05 + 0.3 * std::tanh(0.3 * t * t));
    if (0.05 * std::cosh(1.26 * t) < 0.5) {
      theory.x.push_back(t);
      theory.y.push_back(0.05 * std::cosh(1.26 * t));
    }
  }
  spec.series = {theory, sph};
  spec.legend_position = "bottom-right";
  const fs::path png = output_dir() / "chart_log_amplitude.png";
  write_chart(spec, png);
  check_baseline(png, "chart_log_amplitude");

  // The range chosen from the measured series: the theory line is clipped at the top.
  spec.y_range = std::make_pair(0.04, 0.5);
  spec.series[0].x.push_back(3.0);
  spec.series[0].y.push_back(2.0);
  spec.title = "clipped at a given range";
  const fs::path clipped = output_dir() / "chart_log_clipped.png";
  write_chart(spec, clipped);
  check_baseline(clipped, "chart_log_clipped");

  ChartSpec mix;
  mix.title = "Rayleigh-Taylor: particles surrounded by the other fluid";
  mix.x_label = "time";
  mix.y_label = "fraction of particles";
  Series m;
  m.label = "mixing fraction";
  for (int k = 0; k <= 50; ++k) {
    m.x.push_back(0.1 * k);
    m.y.push_back(k < 15 ? 0.0 : 0.0125 * std::floor(0.8 * (k - 15) / 2.0) / 8.0);
  }
  mix.series = {m};
  const fs::path mix_png = output_dir() / "chart_mixing.png";
  write_chart(mix, mix_png);
  check_baseline(mix_png, "chart_mixing");
}

// What a channel's mass-balance chart needs: the flux rates in and out (noisy, crossing) against
// the expected rho0 Q (a two-point line), and the mass held in the channel (in - out) on its own.
TEST(RenderChart, MassFluxRatesAndBalance) {
  ChartSpec spec;
  spec.title = "Mass flux through the inlet and the outlet";
  spec.x_label = "time";
  spec.y_label = "mass flux rate";
  Series in, out, expected;
  in.label = "in";
  out.label = "out";
  expected.label = "rho0 Q (expected)";
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.25 * k;
    in.x.push_back(t);
    in.y.push_back(1.0 + 0.01 * jitter(static_cast<std::uint64_t>(k)));
    out.x.push_back(t);
    out.y.push_back(1.0 - std::exp(-t) + 0.03 * jitter(static_cast<std::uint64_t>(100 + k)));
  }
  expected.x = {0.0, 10.0};
  expected.y = {1.0, 1.0};
  expected.color_index = 7;           // grey
  spec.series = {expected, in, out};  // the reference under the data
  spec.legend_position = "bottom-right";
  const fs::path png = output_dir() / "chart_flux_rate.png";
  write_chart(spec, png);
  check_baseline(png, "chart_flux_rate");
}

// The grid fields behind glyphs, streamlines and psi.
TEST(RenderField, InterpolationReproducesLinearFieldInside) {
  Particles<2> ps = lattice(40);
  for (std::size_t a = 0; a < ps.size(); ++a) ps.u[a] = Vec<2>(ps.r[a].y(), 2.0 - ps.r[a].x());
  const ParticleView<2> v = view_of(ps, 0, 0);
  const ParticleInterpolator interp(v, smoothing_length(v, 0.0));
  EXPECT_NEAR(smoothing_length(v, 0.0), 1.3 / 40.0, 1e-12);
  for (double x : {0.3, 0.5, 0.71}) {
    for (double y : {0.25, 0.6}) {
      const Vec<2> u = interp.velocity(Vec<2>(x, y));
      EXPECT_NEAR(u.x(), y, 5e-3);
      EXPECT_NEAR(u.y(), 2.0 - x, 5e-3);
    }
  }
  double w = 1.0;
  EXPECT_EQ(interp.velocity(Vec<2>(3.0, 3.0), &w), Vec<2>::Zero());
  EXPECT_EQ(w, 0.0);
}

TEST(RenderField, StreamFunctionOfAnalyticCavityFlow) {
  const Grid2 g = make_grid(Box<2>{}, 81);
  ASSERT_EQ(g.nx, 81);
  ASSERT_EQ(g.ny, 81);
  std::vector<Vec<2>> vel(g.size());
  const double h = 1e-6;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const Vec<2> x = g.node(i, j);
      vel[i + g.nx * j] =
          Vec<2>((cavity_psi(x.x(), x.y() + h) - cavity_psi(x.x(), x.y() - h)) / (2 * h),
                 -(cavity_psi(x.x() + h, x.y()) - cavity_psi(x.x() - h, x.y())) / (2 * h));
    }
  }
  StreamFunctionSolver solver;
  const std::vector<double> psi = solver.solve(g, vel);
  double err = 0.0;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const Vec<2> x = g.node(i, j);
      err = std::max(err, std::abs(psi[i + g.nx * j] - cavity_psi(x.x(), x.y())));
    }
  }
  EXPECT_LT(err, 2e-3);  // of psi_min = -0.1
  EXPECT_NEAR(psi[40 + 81 * 40], -0.1, 2e-3);
  const std::vector<double> again = solver.solve(g, vel);  // cached factorisation
  EXPECT_EQ(psi, again);
}

TEST(RenderField, VorticityOfALinearFieldIsExact) {
  const Grid2 g = make_grid(Box<2>{Vec<2>(0.0, 0.0), Vec<2>(2.0, 1.0)}, 21);
  std::vector<Vec<2>> vel(g.size());
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const Vec<2> x = g.node(i, j);
      vel[i + g.nx * j] = Vec<2>(3.0 * x.y() + x.x(), -0.5 * x.x() + 2.0 * x.y());
    }
  }
  const std::vector<double> w = vorticity(g, vel);
  ASSERT_EQ(w.size(), g.size());
  for (double v : w) EXPECT_NEAR(v, -0.5 - 3.0, 1e-12);  // corners and edges included
}

TEST(RenderField, GhiaLevels) {
  const PsiLevels l = stream_function_levels(-0.1034, 1.25e-5, 1.0);
  ASSERT_FALSE(l.main.empty());
  EXPECT_DOUBLE_EQ(l.main.front(), -1e-10);
  EXPECT_DOUBLE_EQ(l.main.back(), -0.1);
  ASSERT_EQ(l.secondary.size(), 4u);  // 1e-8, 1e-7, 1e-6, 1e-5
  EXPECT_DOUBLE_EQ(l.secondary.back(), 1e-5);
  const PsiLevels flipped = stream_function_levels(-1e-6, 0.05, 1.0);
  EXPECT_GT(flipped.main.front(), 0.0);
  EXPECT_LT(flipped.secondary.front(), 0.0);
}

}  // namespace
}  // namespace sph::render

int main(int argc, char** argv) { return sph::render::testing::run_all_tests(argc, argv); }
