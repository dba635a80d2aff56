// In-situ off-screen rendering with VTK (no X server): particle frames and XY charts to PNG.
#pragma once

#include "sim/particles.hpp"

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph::render {

// Thrown when no off-screen context can be made or a frame comes out blank; never a black PNG.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Backend { OSMesa, EGL };

struct FrameOptions {
  Backend backend = Backend::OSMesa;
  int width = 1024;
  int height = 1024;
  std::string color_by = "speed";  // speed | pressure | density | phase
  bool particles = true;
  bool glyphs = true;              // velocity arrows on a regular grid of interpolated velocity
  bool streamlines = true;         // vtkStreamTracer on the velocity interpolated to a grid
  bool stream_function = false;    // psi contours at non-equidistant levels (cavity, paper Fig. 6)
  double smoothing_length = 0.0;   // h of the solver's kernel for grid interpolation (0: from spacing)
  std::string title;               // e.g. scene name; time and step are appended
};

// Renders frames of a 2-D particle view. Creates its off-screen context once and reuses it.
class FrameRenderer {
 public:
  explicit FrameRenderer(const FrameOptions& options);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;
  // Writes one PNG (atomically). Throws RenderError if the frame is blank or the context failed.
  void render(const ParticleView<2>& view, const std::filesystem::path& png);

 private:
  struct Impl;
  Impl* impl_;
};

struct Series {
  std::string label;
  std::vector<double> x, y;
  enum class Style { Line, Points, LinePoints } style = Style::Line;
};

struct ChartSpec {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 900, height = 700;
  bool log_y = false;
  std::optional<std::pair<double, double>> x_range, y_range;
};

// One XY chart (vtkChartXY in an off-screen vtkContextView) to PNG, atomically.
void write_chart(const ChartSpec& spec, const std::filesystem::path& png,
                 Backend backend = Backend::OSMesa);

}  // namespace sph::render
