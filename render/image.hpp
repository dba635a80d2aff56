// RGB images: capture from a render window, PNG input/output, pixel statistics and comparison.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

class vtkRenderWindow;

namespace sph::render {

// 8-bit RGB, rows from the top of the picture down.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                           static_cast<std::size_t>(x)) *
                          3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

struct PixelStats {
  double mean = 0.0;         // over all channels, 0..255
  double stddev = 0.0;       // over all channels
  double foreground = 0.0;   // fraction of pixels that differ from the corner (background) colour
  std::size_t distinct = 0;  // number of distinct colours (capped at 4096)
  bool all_black = false;
};

PixelStats pixel_stats(const Image& image);

// A frame is blank if it is one colour, all black, or has (almost) nothing but background.
bool is_blank(const PixelStats& stats, double min_foreground = 0.002);

// Tolerant comparison for regression tests. For every pixel d = max over R, G, B of |a - b|.
//   bad_fraction = fraction of pixels with d > channel_threshold
//   mean_abs     = mean of |a - b| over all pixels and channels (0..255)
// Images of different sizes never match.
struct Difference {
  bool same_size = false;
  double bad_fraction = 1.0;
  double mean_abs = 255.0;
  int max_channel = 255;
};

struct Tolerance {
  int channel_threshold = 40;  // a pixel is "different" when a channel differs by more than this
  double max_bad_fraction = 0.004;  // at most 0.4 % of the pixels may differ
  double max_mean_abs = 1.5;        // and the mean absolute difference stays below 1.5 / 255
};

Difference compare(const Image& a, const Image& b,
                   int channel_threshold = Tolerance{}.channel_threshold);
bool within(const Difference& d, const Tolerance& tol = {});
// For looking at a failed comparison: `a` washed out to light grey, differing pixels in red.
Image difference_image(const Image& a, const Image& b,
                       int channel_threshold = Tolerance{}.channel_threshold);
std::string describe(const Difference& d);

// Reads the back buffer of a rendered window (RGB).
Image capture(vtkRenderWindow* window);

Image read_png(const std::filesystem::path& png);

// Writes to "<png>.tmp-<pid>" in the same folder, then renames: never a truncated file under `png`.
void write_png_atomic(const Image& image, const std::filesystem::path& png);

}  // namespace sph::render
