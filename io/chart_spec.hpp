// An XY chart described as data (title, axes, series), without VTK: the analyses of cases/ fill
// it, render::write_chart draws it.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sph::io {

struct Series {
  std::string label;
  std::vector<double> x, y;
  enum class Style { Line, Points, LinePoints } style = Style::Line;
  int color_index = -1;  // addition: index into the chart palette (-1: the series' position),
                         // e.g. to give a reference curve and its SPH points the same colour
};

struct ChartSpec {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 900, height = 700;
  bool log_y = false;
  std::optional<std::pair<double, double>> x_range, y_range;
  // Additions.
  std::string legend_position = "top-right";  // top-left | top-right | bottom-left | bottom-right
  bool log_x = false;
};

}  // namespace sph::io
