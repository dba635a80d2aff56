// Baseline handling shared by the render test executables.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "render/image.hpp"

namespace sph::render::testing {

inline std::filesystem::path baseline_dir() {
  return std::filesystem::path(SPH_SOURCE_DIR) / "tests" / "render" / "baselines";
}

inline std::filesystem::path output_dir() {
  const std::filesystem::path dir = std::filesystem::path(SPH_RENDER_TEST_OUT);
  std::filesystem::create_directories(dir);
  return dir;
}

// SPH_REFRESH_BASELINES=1: the rendered images become the new baselines.
inline bool refreshing() {
  const char* v = std::getenv("SPH_REFRESH_BASELINES");
  return v != nullptr && std::string(v) == "1";
}

inline void expect_not_blank(const Image& image, const std::string& what) {
  const PixelStats s = pixel_stats(image);
  EXPECT_FALSE(s.all_black) << what << " is all black";
  EXPECT_FALSE(is_blank(s)) << what << " is blank: " << s.distinct << " colours, stddev "
                            << s.stddev << ", foreground " << s.foreground;
  EXPECT_GT(s.distinct, 8u) << what;
  EXPECT_GT(s.stddev, 5.0) << what;
}

// Non-blank, then compared with baselines/<name>.png under the documented tolerance.
inline void check_baseline(const std::filesystem::path& png, const std::string& name) {
  const Image image = read_png(png);
  expect_not_blank(image, png.string());
  const std::filesystem::path base = baseline_dir() / (name + ".png");
  if (refreshing()) {
    std::filesystem::create_directories(base.parent_path());
    std::filesystem::path tmp = base;
    tmp += ".tmp";
    std::filesystem::copy_file(png, tmp, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::rename(tmp, base);
    std::cout << "refreshed baseline " << base << "\n";
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(base))
      << "missing baseline " << base << "; create it with tests/render/refresh-baselines";
  const Image reference = read_png(base);
  const Difference d = compare(image, reference);
  EXPECT_TRUE(within(d)) << name << ": " << describe(d) << "\n  rendered: " << png
                         << "\n  baseline: " << base;
  if (!within(d) || d.max_channel > 0) {
    std::filesystem::path diff = png;
    diff.replace_extension(".diff.png");
    write_png_atomic(difference_image(image, reference), diff);
    std::cout << "  differences drawn in " << diff << "\n";
  }
  std::cout << name << " vs baseline: " << describe(d) << "\n";
}

// Unsets DISPLAY for the whole test program (the renderer must never need an X server).
inline int run_all_tests(int argc, char** argv) {
  ::unsetenv("DISPLAY");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

}  // namespace sph::render::testing
