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
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "render/context.hpp"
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

}  // namespace

void write_chart(const ChartSpec& spec, const std::filesystem::path& png, Backend backend) {
  if (spec.series.empty())
    throw RenderError("sph::render: chart '" + spec.title + "' has no series");
  for (const Series& s : spec.series) {
    if (s.x.size() != s.y.size()) {
      throw RenderError("sph::render: series '" + s.label + "' has x and y of different lengths");
    }
  }
  detail::OffscreenContext ctx(backend, spec.width, spec.height);
  {
    vtkNew<vtkContextView> view;
    view->SetRenderWindow(ctx.window());  // before anything else touches the view's window
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    vtkNew<vtkChartXY> chart;
    view->GetScene()->AddItem(chart);

    const int fs = std::max(10, spec.height / 45);
    chart->SetTitle(spec.title);
    style(chart->GetTitleProperties(), fs + 4, true);
    chart->SetShowLegend(true);
    const std::string& where = spec.legend_position;
    if (where != "top-right" && where != "top-left" && where != "bottom-right" &&
        where != "bottom-left") {
      throw RenderError(
          "sph::render: legend_position must be top-left, top-right, bottom-left or "
          "bottom-right, not '" +
          where + "'");
    }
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
      xa->SetLogScale(true);
    }
    if (spec.log_y) {
      if (!positive) {
        throw RenderError("sph::render: chart '" + spec.title +
                          "' asks for a log y axis but has "
                          "values <= 0");
      }
      ya->SetLogScale(true);
    }
    if (spec.x_range) {
      xa->SetBehavior(vtkAxis::FIXED);
      if (spec.log_x) {
        xa->SetUnscaledRange(spec.x_range->first, spec.x_range->second);
      } else {
        xa->SetRange(spec.x_range->first, spec.x_range->second);
      }
    }
    if (spec.y_range) {
      ya->SetBehavior(vtkAxis::FIXED);
      if (spec.log_y) {
        ya->SetUnscaledRange(spec.y_range->first, spec.y_range->second);
      } else {
        ya->SetRange(spec.y_range->first, spec.y_range->second);
      }
    }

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
        xs->InsertNextValue(s.x[i]);
        ys->InsertNextValue(s.y[i]);
      }
      table->AddColumn(xs);
      table->AddColumn(ys);
      tables.push_back(table);
      const bool points_only = s.style == Series::Style::Points;
      vtkPlot* plot = chart->AddPlot(points_only ? vtkChart::POINTS : vtkChart::LINE);
      plot->SetInputData(table, 0, 1);
      plot->SetLabel(s.label);
      const int colour = s.color_index >= 0 ? s.color_index : k;
      const unsigned char* c = palette[colour % 10];
      plot->SetColor(c[0], c[1], c[2], 255);
      plot->SetWidth(points_only ? 1.5f : 2.5f);
      if (auto* pp = vtkPlotPoints::SafeDownCast(plot)) {
        if (s.style == Series::Style::Line) {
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
