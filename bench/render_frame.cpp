// Cost of one rendered frame (1024 x 1024 PNG, OSMesa llvmpipe) at 80 x 80 and 240 x 240 particles,
// the cavity resolutions of the paper. Median of several frames per configuration.
//
//   ninja -C build/release sph_render_frame_bench
//   build/release/render/sph_render_frame_bench [OUT_DIR] [FRAMES]
//
// OUT_DIR (default output/render-bench) receives the last frame of every configuration.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "render/render.hpp"
#include "tests/render/fixtures.hpp"

namespace {

struct Config {
  const char* name;
  bool glyphs, streamlines, psi;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  ::unsetenv("DISPLAY");
  const std::filesystem::path out = argc > 1 ? argv[1] : "output/render-bench";
  const int frames = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  std::filesystem::create_directories(out);
  const Config configs[] = {
      {"particles", false, false, false},        {"+glyphs", true, false, false},
      {"+streamlines", false, true, false},      {"+psi contours", false, false, true},
      {"glyphs+streamlines", true, true, false}, {"all", true, true, true}};
  std::printf("%-10s %-20s %8s %8s %8s %8s %8s %8s %8s\n", "particles", "layers", "total", "interp",
              "psi", "pipeline", "render", "png", "first");
  for (int n : {80, 240}) {
    const sph::Particles<2> ps = sph::render::testing::cavity_like(n);
    const auto view = sph::make_view(ps, 1.0, 1000, sph::Box<2>{});
    for (const Config& c : configs) {
      sph::render::FrameOptions o;
      o.glyphs = c.glyphs;
      o.streamlines = c.streamlines;
      o.stream_function = c.psi;
      o.velocity_scale = 1.0;
      o.title = "cavity-like " + std::to_string(n) + "x" + std::to_string(n);
      const auto t0 = std::chrono::steady_clock::now();
      sph::render::FrameRenderer renderer(o);
      const std::string file =
          std::to_string(n) + "_" + std::string(c.name).substr(c.name[0] == '+') + ".png";
      std::vector<double> total, interp, psi, pipeline, render, png;
      double first = 0.0;
      for (int f = 0; f < frames + 1; ++f) {
        renderer.render(view, out / file);
        const auto& t = renderer.last_timings();
        if (f == 0) {  // context creation, shader compilation
          first = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          continue;
        }
        total.push_back(t.total), interp.push_back(t.interpolate), psi.push_back(t.stream_function);
        pipeline.push_back(t.pipeline), render.push_back(t.render), png.push_back(t.write);
      }
      std::printf("%-10s %-20s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n",
                  (std::to_string(n) + "^2").c_str(), c.name, median(total), median(interp),
                  median(psi), median(pipeline), median(render), median(png), first);
    }
  }
  std::printf("seconds, median of %d frames at 1024x1024 (\"first\": constructor + first frame)\n",
              frames);
  return 0;
}
