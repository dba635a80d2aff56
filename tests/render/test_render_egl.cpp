// The EGL (Mesa surfaceless) route, in an executable linked with sph_render_egl (no libOSMesa).
#include <gtest/gtest.h>

#include <filesystem>

#include "fixtures.hpp"
#include "render/image.hpp"
#include "render/render.hpp"
#include "render_test_support.hpp"

namespace sph::render {
namespace {

using namespace sph::render::testing;
namespace fs = std::filesystem;

TEST(RenderEgl, VortexFrameMatchesTheOSMesaBaseline) {
  if (refreshing()) GTEST_SKIP() << "baselines come from the OSMesa route";
  FrameOptions o;
  o.backend = Backend::EGL;
  o.width = o.height = 512;
  o.color_by = "pressure";
  o.title = "vortex";
  const Particles<2> ps = vortex();
  const fs::path png = output_dir() / "egl_vortex_pressure.png";
  FrameRenderer renderer(o);
  renderer.render(make_view(ps, 0.125, 250, Box<2>{}), png);
  const Image image = read_png(png);
  expect_not_blank(image, png.string());
  const Difference d = compare(image, read_png(baseline_dir() / "vortex_pressure.png"));
  EXPECT_TRUE(within(d)) << describe(d);
  std::cout << "EGL vs OSMesa baseline: " << describe(d) << "\ncontext: " << renderer.context_info()
            << "\n";
}

TEST(RenderEgl, ChartAndRefusesOSMesa) {
  ChartSpec spec;
  spec.title = "EGL chart";
  spec.x_label = "position x";
  spec.y_label = "value y";
  Series s;
  s.label = "x^2";
  for (int k = 0; k <= 20; ++k) s.x.push_back(k / 20.0), s.y.push_back(k * k / 400.0);
  spec.series.push_back(s);
  const fs::path png = output_dir() / "egl_chart.png";
  write_chart(spec, png, Backend::EGL);
  expect_not_blank(read_png(png), png.string());
  FrameOptions o;
  o.backend = Backend::OSMesa;
  EXPECT_THROW(FrameRenderer{o}, RenderError);
}

}  // namespace
}  // namespace sph::render

int main(int argc, char** argv) { return sph::render::testing::run_all_tests(argc, argv); }
