#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "render/context.hpp"
#include "render/field.hpp"
#include "render/image.hpp"
#include "render/render.hpp"

namespace sph::render {

namespace {

void style(vtkTextProperty* p, int size, bool bold) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetColor(0.0, 0.0, 0.0);
  p->SetBold(bold);
  p->SetShadow(false);
}

struct Range {
  double lo = 0.0, hi = 1.0;
};

// Data range of x (axis 0) or y (axis 1) over all series, finite values only (positive ones for a
// log axis), in log10 for a log axis.
Range data_range(const ChartSpec& spec, int axis, bool log) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : spec.series) {
    for (double v : axis == 0 ? s.x : s.y) {
      if (!std::isfinite(v) || (log && !(v > 0.0))) continue;
      const double t = log ? std::log10(v) : v;
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  if (!(lo <= hi)) return {};
  if (!(hi > lo)) {
    const double pad = std::max(std::abs(lo) * 0.05, 1e-12);
    return {lo - pad, hi + pad};
  }
  return {lo, hi};
}

// The range widened to whole steps of about `count` intervals.
Range widened(Range r, int count) {
  const double step = nice_step(r.hi - r.lo, count);
  return {std::floor(r.lo / step + 1e-9) * step, std::ceil(r.hi / step - 1e-9) * step};
}

// A linear axis over r with round ticks, about `count` intervals, labels with just the decimals
// the step needs.
void nice_linear_axis(vtkAxis* a, Range r, int count) {
  const double step = nice_step(r.hi - r.lo, count);
  a->SetBehavior(vtkAxis::FIXED);
  a->SetRange(r.lo, r.hi);
  vtkNew<vtkDoubleArray> ticks;
  for (double t = std::ceil(r.lo / step - 1e-9) * step; t <= r.hi + 1e-9 * step; t += step) {
    ticks->InsertNextValue(std::abs(t) < 1e-9 * step ? 0.0 : t);
  }
  a->SetCustomTickPositions(ticks);
  a->SetNotation(vtkAxis::FIXED_NOTATION);
  a->SetPrecision(tick_decimals(step));
}

// The log10 range r widened to the 1, 2, 5 x 10^k values around it (whole decades over more than
// three decades), so that both ends carry a label and no curve runs into the frame.
Range widened_log(Range r) {
  const bool decades_only = r.hi - r.lo > 3.0;
  auto marks = [&](int k) {
    std::vector<double> out;
    for (double m : {1.0, 2.0, 5.0}) {
      if (!decades_only || m == 1.0) out.push_back(k + std::log10(m));
    }
    return out;
  };
  double lo = std::floor(r.lo), hi = std::ceil(r.hi);
  for (double t : marks(static_cast<int>(std::floor(r.lo)))) {
    if (t <= r.lo + 1e-9) lo = t;
  }
  for (int k = static_cast<int>(std::floor(r.hi)), found = 0; !found && k <= std::ceil(r.hi); ++k) {
    for (double t : marks(k)) {
      if (t >= r.hi - 1e-9) {
        hi = t;
        found = 1;
        break;
      }
    }
  }
  return {lo, hi};
}

// A log axis drawn as a linear one over log10 of the data (the series are transformed when the
// table is filled): VTK 9.1's own log scale (vtkAxis::SetLogScale) misplaces the points of a chart
// whose axis range is fixed before it draws. Ticks at 1, 2, 5 x 10^k (decades only over more than
// three decades), labelled with the values themselves.
void log_axis(vtkAxis* a, Range r) {
  const double pad = 0.02 * (r.hi - r.lo);
  r = {r.lo - pad, r.hi + pad};
  a->SetBehavior(vtkAxis::FIXED);
  a->SetRange(r.lo, r.hi);
  vtkNew<vtkDoubleArray> ticks;
  vtkNew<vtkStringArray> labels;
  const bool decades_only = r.hi - r.lo > 3.0;
  for (int k = static_cast<int>(std::floor(r.lo)); k <= static_cast<int>(std::ceil(r.hi)); ++k)
    for (double m : {1.0, 2.0, 5.0}) {
      if (decades_only && m != 1.0) continue;
      const double t = k + std::log10(m);
      if (t < r.lo || t > r.hi) continue;
      ticks->InsertNextValue(t);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", m * std::pow(10.0, k));
      labels->InsertNextValue(buf);
    }
  a->SetCustomTickPositions(ticks, labels);
}

// The legend's corner: the requested one if no data run under it, else the one with the least
// data under it. The legend box is estimated from its labels, as fractions of the plot area.
std::string legend_corner(const ChartSpec& spec, Range xr, Range yr) {
  const int fs = std::max(10, spec.height / 45);
  std::size_t longest = 0;
  for (const Series& s : spec.series) longest = std::max(longest, s.label.size());
  const double wf =
      std::min(0.6, (0.55 * fs * static_cast<double>(longest) + 50.0) / (0.85 * spec.width));
  const double hf = std::min(
      0.6, (1.4 * fs * static_cast<double>(spec.series.size()) + 16.0) / (0.80 * spec.height));
  auto frac = [](double v, Range r, bool log) {
    const double t = log ? std::log10(v) : v;
    return (t - r.lo) / (r.hi - r.lo);
  };
  auto under = [&](const std::string& corner) {
    const bool right = corner.ends_with("right"), top = corner.starts_with("top");
    std::size_t n = 0;
    auto count = [&](double x, double y) {
      const double fx = frac(x, xr, spec.log_x), fy = frac(y, yr, spec.log_y);
      if (!std::isfinite(fx) || !std::isfinite(fy)) return;
      const bool in_x = right ? fx >= 1.0 - wf : fx <= wf;
      const bool in_y = top ? fy >= 1.0 - hf : fy <= hf;
      n += in_x && in_y;
    };
    for (const Series& s : spec.series) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        count(s.x[i], s.y[i]);
        if (s.style != Series::Style::Points && i + 1 < s.x.size()) {
          for (int k = 1; k < 8; ++k) {  // along the segment to the next point
            const double t = k / 8.0;
            count(s.x[i] + t * (s.x[i + 1] - s.x[i]), s.y[i] + t * (s.y[i + 1] - s.y[i]));
          }
        }
      }
    }
    return n;
  };
  std::vector<std::string> order{spec.legend_position};
  for (const char* c : {"top-right", "top-left", "bottom-right", "bottom-left"}) {
    if (c != spec.legend_position) order.emplace_back(c);
  }
  std::string best = order.front();
  std::size_t least = under(best);
  for (const std::string& c : order) {
    if (least == 0) break;
    const std::size_t n = under(c);
    if (n < least) least = n, best = c;
  }
  return best;
}

}  // namespace

void write_chart(const ChartSpec& spec, const std::filesystem::path& png, Backend backend) {
  if (spec.series.empty())
    throw RenderError("sph::render: chart '" + spec.title + "' has no series");
  bool any_point = false;
  for (const Series& s : spec.series) {
    if (s.x.size() != s.y.size()) {
      throw RenderError("sph::render: series '" + s.label + "' has x and y of different lengths");
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      any_point = any_point || (std::isfinite(s.x[i]) && std::isfinite(s.y[i]));
    }
  }
  if (!any_point) {
    throw RenderError("sph::render: chart '" + spec.title + "' has no data point to draw");
  }
  detail::OffscreenContext ctx(backend, spec.width, spec.height);
  detail::clear_vtk_errors();  // what VTK reports from here on fails this chart
  {
    vtkNew<vtkContextView> view;
    view->SetRenderWindow(ctx.window());  // before anything else touches the view's window
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    vtkNew<vtkChartXY> chart;
    view->GetScene()->AddItem(chart);

    const int fs = std::max(10, spec.height / 45);
    // The title in a band of its own above the chart: VTK's chart title sits a few pixels above
    // the plot, touching the top tick label and the legend.
    const float title_band = 2.6f * static_cast<float>(fs + 4);
    vtkNew<vtkTextActor> title;
    title->SetInput(spec.title.c_str());
    style(title->GetTextProperty(), fs + 4, true);
    title->GetTextProperty()->SetJustificationToCentered();
    title->GetTextProperty()->SetVerticalJustificationToCentered();
    title->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
    title->SetPosition(0.5 * spec.width, spec.height - 0.5 * title_band);
    if (!spec.title.empty()) view->GetRenderer()->AddActor2D(title);
    // Room right of the last x label.
    chart->SetAutoSize(false);
    chart->SetSize(vtkRectf(0.0f, 0.0f, static_cast<float>(spec.width) * 0.975f,
                            static_cast<float>(spec.height) - title_band));
    chart->SetShowLegend(true);
    if (spec.legend_position != "top-right" && spec.legend_position != "top-left" &&
        spec.legend_position != "bottom-right" && spec.legend_position != "bottom-left") {
      throw RenderError(
          "sph::render: legend_position must be top-left, top-right, bottom-left or "
          "bottom-right, not '" +
          spec.legend_position + "'");
    }
    // Final axis ranges (log axes in log10, as VTK picks them: the data range).
    Range xr = data_range(spec, 0, spec.log_x), yr = data_range(spec, 1, spec.log_y);
    if (!spec.log_x)
      xr = spec.x_range ? Range{spec.x_range->first, spec.x_range->second} : widened(xr, 8);
    if (!spec.log_y)
      yr = spec.y_range ? Range{spec.y_range->first, spec.y_range->second} : widened(yr, 6);
    if (spec.log_x && !spec.x_range) xr = widened_log(xr);
    if (spec.log_y && !spec.y_range) yr = widened_log(yr);
    const std::string where = legend_corner(spec, xr, yr);
    chart->GetLegend()->SetHorizontalAlignment(where.ends_with("left") ? vtkChartLegend::LEFT
                                                                       : vtkChartLegend::RIGHT);
    chart->GetLegend()->SetVerticalAlignment(where.starts_with("top") ? vtkChartLegend::TOP
                                                                      : vtkChartLegend::BOTTOM);
    chart->GetLegend()->SetLabelSize(fs);
    chart->GetLegend()->GetBrush()->SetColor(255, 255, 255, 230);

    vtkAxis* xa = chart->GetAxis(vtkAxis::BOTTOM);
    vtkAxis* ya = chart->GetAxis(vtkAxis::LEFT);
    xa->SetTitle(spec.x_label);
    ya->SetTitle(spec.y_label);
    for (vtkAxis* a : {xa, ya}) {
      style(a->GetTitleProperties(), fs + 2, true);
      style(a->GetLabelProperties(), fs, false);
      a->GetGridPen()->SetColor(215, 215, 215, 255);
    }

    bool positive = true, positive_x = true;  // a log axis needs positive values
    for (const Series& s : spec.series) {
      for (double y : s.y) positive = positive && (y > 0.0 || !std::isfinite(y));
      for (double x : s.x) positive_x = positive_x && (x > 0.0 || !std::isfinite(x));
    }
    if (spec.log_x) {
      if (!positive_x) {
        throw RenderError("sph::render: chart '" + spec.title +
                          "' asks for a log x axis but has "
                          "values <= 0");
      }
    }
    if (spec.log_y) {
      if (!positive) {
        throw RenderError("sph::render: chart '" + spec.title +
                          "' asks for a log y axis but has "
                          "values <= 0");
      }
    }
    auto log10_range = [](const std::optional<std::pair<double, double>>& given, Range data) {
      return given ? Range{std::log10(given->first), std::log10(given->second)} : data;
    };
    if (spec.log_x)
      log_axis(xa, log10_range(spec.x_range, xr));
    else
      nice_linear_axis(xa, xr, 8);
    if (spec.log_y)
      log_axis(ya, log10_range(spec.y_range, yr));
    else
      nice_linear_axis(ya, yr, 6);
    auto on_axis = [](double v, bool log) {
      if (!log) return v;
      return v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
    };

    // A palette that prints well and stays apart in grey scale (Tableau 10).
    static const unsigned char palette[][3] = {
        {31, 119, 180}, {214, 39, 40},   {44, 160, 44},   {255, 127, 14}, {148, 103, 189},
        {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
    static const int markers[] = {vtkPlotPoints::CIRCLE, vtkPlotPoints::SQUARE,
                                  vtkPlotPoints::DIAMOND, vtkPlotPoints::CROSS,
                                  vtkPlotPoints::PLUS};
    std::vector<vtkSmartPointer<vtkTable>> tables;
    int k = 0;
    for (const Series& s : spec.series) {
      auto table = vtkSmartPointer<vtkTable>::New();
      vtkNew<vtkDoubleArray> xs, ys;
      xs->SetName("x");
      ys->SetName(s.label.empty() ? ("series " + std::to_string(k)).c_str() : s.label.c_str());
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        xs->InsertNextValue(on_axis(s.x[i], spec.log_x));
        ys->InsertNextValue(on_axis(s.y[i], spec.log_y));
      }
      table->AddColumn(xs);
      table->AddColumn(ys);
      tables.push_back(table);
      // A line needs two points (VTK reports an error for less): a series with fewer finite
      // points is drawn as markers, one with none not at all.
      std::size_t finite = 0;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        finite += std::isfinite(xs->GetValue(static_cast<vtkIdType>(i))) &&
                  std::isfinite(ys->GetValue(static_cast<vtkIdType>(i)));
      }
      if (finite == 0) {
        ++k;
        continue;
      }
      const Series::Style style = finite < 2 ? Series::Style::Points : s.style;
      const bool points_only = style == Series::Style::Points;
      vtkPlot* plot = chart->AddPlot(points_only ? vtkChart::POINTS : vtkChart::LINE);
      plot->SetInputData(table, 0, 1);
      plot->SetLabel(s.label);
      const int colour = s.color_index >= 0 ? s.color_index : k;
      const unsigned char* c = palette[colour % 10];
      plot->SetColor(c[0], c[1], c[2], 255);
      plot->SetWidth(points_only ? 1.5f : 2.5f);
      if (auto* pp = vtkPlotPoints::SafeDownCast(plot)) {
        if (style == Series::Style::Line) {
          pp->SetMarkerStyle(vtkPlotPoints::NONE);
        } else {
          pp->SetMarkerStyle(markers[(colour / 10 + colour) % 5]);
          pp->SetMarkerSize(std::max(6.0f, spec.height / 90.0f));
        }
      }
      ++k;
    }

    ctx.make_current();
    view->GetRenderWindow()->Render();
    detail::throw_on_vtk_error("chart '" + spec.title + "'");
    const Image image = capture(ctx.window());
    const PixelStats stats = pixel_stats(image);
    if (stats.all_black || is_blank(stats, 0.01)) {
      throw RenderError("sph::render: chart '" + spec.title + "' rendered blank (" +
                        detail::to_string(backend) + " context)");
    }
    write_png_atomic(image, png);
    view->GetScene()->ClearItems();
  }
}

}  // namespace sph::render
