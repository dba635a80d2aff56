#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkArrowSource.h>
#include <vtkAxisActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkContourFilter.h>
#include <vtkCoordinate.h>
#include <vtkDataSetMapper.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGlyph3D.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointGaussianMapper.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkStreamTracer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <tuple>

#include "render/colormap.hpp"
#include "render/context.hpp"
#include "render/field.hpp"
#include "render/image.hpp"
#include "render/render.hpp"

namespace sph::render {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Layout of the frame, as fractions of the window.
constexpr double kTitleBand = 0.065;  // top band with the title
constexpr double kBarBand = 0.16;     // right band with the scalar bar
// Margins around the domain inside the scene viewport (room for the axis labels).
constexpr double kMarginLeft = 0.10, kMarginRight = 0.025, kMarginBottom = 0.085,
                 kMarginTop = 0.025;

const double kWhite[3] = {1.0, 1.0, 1.0};

// The title's font size for an image `height` pixels high.
int title_font_size(int height) { return std::max(10, static_cast<int>(0.027 * height)); }

// Sets the title's font to `size`, shrunk so that a long title (a case's description, the time
// and step) fits the image's width instead of running off both edges.
void fit_title(vtkTextActor* title, const std::string& text, int size, int width, int dpi) {
  vtkTextProperty* prop = title->GetTextProperty();
  prop->SetFontSize(size);
  int bbox[4] = {0, 0, 0, 0};
  vtkTextRenderer* tr = vtkTextRenderer::GetInstance();
  if (tr == nullptr || !tr->GetBoundingBox(prop, text, bbox, dpi)) return;
  const double w = bbox[1] - bbox[0] + 1, room = 0.96 * width;
  if (w > room) prop->SetFontSize(std::max(8, static_cast<int>(size * room / w)));
}

// The frame in pixels: the title band on top, the scalar-bar pane on the right, the scene on the
// left with margins (for the axes) around the area the shown box is fitted into. Bands and margins
// are those of the requested size; the image itself follows the shown box's aspect ratio: a box
// wider than the requested image (height / width below H / W) keeps the width and gets that
// fraction of the area's height (a 4 x 1 channel in a square request: a quarter), a taller one
// keeps the height and gets that fraction of the area's width. A square box in a square image
// keeps the requested size.
struct Layout {
  int width = 0, height = 0;                                // the image
  double title = 0.0, bar = 0.0;                            // title band height, bar pane width
  double left = 0.0, right = 0.0, bottom = 0.0, top = 0.0;  // margins around the area
  double scene_w() const { return width - bar; }
  double scene_h() const { return height - title; }
  double area_w() const { return scene_w() - left - right; }
  double area_h() const { return scene_h() - bottom - top; }
};

Layout fit_layout(int w, int h, const Vec<2>& shown) {
  Layout out;
  out.title = kTitleBand * h;
  out.bar = kBarBand * w;
  const double pw = w - out.bar, ph = h - out.title;
  out.left = kMarginLeft * pw, out.right = kMarginRight * pw;
  out.bottom = kMarginBottom * ph, out.top = kMarginTop * ph;
  const double aw = pw - out.left - out.right, ah = ph - out.bottom - out.top;
  const double aspect = shown.y() / shown.x();  // height over width
  double width = w, height = h;
  if (const double rh = aspect * w / h; rh < 1.0) {
    height = h - ah * (1.0 - rh);
  } else if (const double rw = 1.0 / rh; rw < 1.0) {
    width = w - aw * (1.0 - rw);
  }
  out.width = std::max(16, static_cast<int>(std::lround(width)));
  out.height = std::max(16, static_cast<int>(std::lround(height)));
  return out;
}

// The box a frame shows: the domain and, beyond a face, the particles of an open boundary's zone
// (inlet or outlet) with half a spacing for their discs. Particles less than half a spacing
// outside do not count (round-off at a wall), nor beyond a tenth of the longest side (strays).
Box<2> shown_box(const ParticleView<2>& v, double spacing) {
  const Box<2>& d = v.domain;
  const double limit = 0.1 * d.extent().maxCoeff();
  Vec<2> below = Vec<2>::Zero(), above = Vec<2>::Zero();
  for (const Vec<2>& r : v.r) {
    for (int k = 0; k < 2; ++k) {
      if (!std::isfinite(r[k])) continue;
      if (d.lo[k] - r[k] <= limit) below[k] = std::max(below[k], d.lo[k] - r[k]);
      if (r[k] - d.hi[k] <= limit) above[k] = std::max(above[k], r[k] - d.hi[k]);
    }
  }
  Box<2> out = d;
  for (int k = 0; k < 2; ++k) {
    if (below[k] > 0.5 * spacing) out.lo[k] -= below[k] + 0.5 * spacing;
    if (above[k] > 0.5 * spacing) out.hi[k] += above[k] + 0.5 * spacing;
  }
  return out;
}

// Bilinear interpolation of a node field of the grid at x (clamped to the grid).
double sample(const Grid2& g, const std::vector<double>& f, const Vec<2>& x) {
  const double fx = std::clamp((x.x() - g.origin.x()) / g.dx, 0.0, g.nx - 1.0);
  const double fy = std::clamp((x.y() - g.origin.y()) / g.dy, 0.0, g.ny - 1.0);
  const int i = std::min(static_cast<int>(fx), g.nx - 2);
  const int j = std::min(static_cast<int>(fy), g.ny - 2);
  const double a = fx - i, b = fy - j;
  auto at = [&](int ii, int jj) { return f[ii + static_cast<std::size_t>(g.nx) * jj]; };
  return (1 - a) * (1 - b) * at(i, j) + a * (1 - b) * at(i + 1, j) + (1 - a) * b * at(i, j + 1) +
         a * b * at(i + 1, j + 1);
}

// Labels for an axis over [lo, hi]: at round steps when both ends are multiples of one (0 .. 4 by
// 1, 0 .. 1 by 0.2), else 6 labels.
int axis_labels(double lo, double hi) {
  const double step = nice_step(hi - lo, 5);
  const double a = lo / step, b = hi / step;
  const bool round = std::abs(a - std::round(a)) < 1e-6 && std::abs(b - std::round(b)) < 1e-6;
  const int n = static_cast<int>(std::lround(b - a)) + 1;
  return round && n >= 3 && n <= 11 ? n : 6;
}

// The axis's span and label count: [lo, hi] with axis_labels' count when its ends are round
// numbers; else the part of it between its first and last multiples of a round step (at least
// four of them).
struct AxisSpan {
  double lo, hi;
  int labels;
};
AxisSpan round_span(double lo, double hi) {
  const int n = axis_labels(lo, hi);
  const double coarse = nice_step(hi - lo, 5);
  if (std::abs(lo / coarse - std::round(lo / coarse)) < 1e-6 &&
      std::abs(hi / coarse - std::round(hi / coarse)) < 1e-6)
    return {lo, hi, n};
  for (int count : {5, 8}) {
    const double step = nice_step(hi - lo, count);
    const double a = std::ceil(lo / step - 1e-6) * step, b = std::floor(hi / step + 1e-6) * step;
    const long ticks = std::lround((b - a) / step) + 1;
    if (ticks >= 4 && ticks <= 11) return {a, b, static_cast<int>(ticks)};
  }
  return {lo, hi, n};
}

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void style_text(vtkTextProperty* p, int size, bool bold = false) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetColor(0.0, 0.0, 0.0);
  p->SetBold(bold);
  p->SetItalic(false);
  p->SetShadow(false);
}

vtkSmartPointer<vtkActor> line_actor(vtkAlgorithmOutput* port, const detail::Rgb& colour,
                                     double width) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(port);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->LightingOff();
  return actor;
}

// printf format with just enough decimals for multiples of `step`.
std::string tick_format(double step, double largest) {
  if (largest >= 1e5 || largest < 1e-3) return "%.3g";
  return "%." + std::to_string(tick_decimals(step)) + "f";
}

// A flat arrow pointing along +x, length 1, centred on the origin: one polygon that is
// star-shaped about its first vertex (the tip), so a triangle fan fills it correctly.
vtkSmartPointer<vtkPolyData> flat_arrow() {
  static const double kShape[7][2] = {{0.5, 0.0},     {0.12, 0.2},    {0.12, 0.065}, {-0.5, 0.065},
                                      {-0.5, -0.065}, {0.12, -0.065}, {0.12, -0.2}};
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> poly;
  vtkNew<vtkCellArray> outline;
  poly->InsertNextCell(7);
  outline->InsertNextCell(8);
  for (int k = 0; k < 7; ++k) {
    pts->InsertNextPoint(kShape[k][0], kShape[k][1], 0.0);
    poly->InsertCellPoint(k);
    outline->InsertCellPoint(k);
  }
  outline->InsertCellPoint(0);
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(pts);
  out->SetPolys(poly);
  out->SetLines(outline);
  return out;
}

}  // namespace

struct FrameRenderer::Impl {
  FrameOptions opt;
  std::unique_ptr<detail::OffscreenContext> ctx;
  Layout layout;                                   // fixed by the first frame
  std::optional<std::pair<Box<2>, Box<2>>> shown;  // a domain and the box shown for it
  vtkNew<vtkRenderer> scene, title_pane, bar_pane;
  vtkNew<vtkTextActor> title;
  vtkNew<vtkScalarBarActor> bar;
  vtkNew<vtkTextActor> bar_title;
  std::vector<vtkSmartPointer<vtkProp>> legend;  // phase swatches and labels
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkDoubleArray> ticks;  // scalar-bar labels
  StreamFunctionSolver psi_solver;
  FrameTimings timings;
  std::string info;

  explicit Impl(const FrameOptions& o) : opt(o) {
    if (opt.color_by != "speed" && opt.color_by != "pressure" && opt.color_by != "density" &&
        opt.color_by != "vorticity" && opt.color_by != "phase" && opt.color_by != "disorder") {
      throw RenderError(
          "sph::render: color_by must be speed, pressure, density, vorticity, phase or disorder, "
          "not '" +
          opt.color_by + "'");
    }
    if (!opt.colormap.empty() && opt.color_by != "phase") detail::sample(opt.colormap, 0.0);
    if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192) {
      throw RenderError("sph::render: image size " + std::to_string(opt.width) + "x" +
                        std::to_string(opt.height) + " is outside 16..8192");
    }
    // The context is made with the first frame, whose domain decides the image size; a wrong
    // link setup is reported here already.
    detail::check_link_setup(opt.backend);
    for (vtkRenderer* r : {scene.Get(), title_pane.Get(), bar_pane.Get()}) {
      r->SetBackground(kWhite[0], kWhite[1], kWhite[2]);
      r->UseFXAAOff();
    }
    scene->GetActiveCamera()->ParallelProjectionOn();

    const int h = opt.height;
    style_text(title->GetTextProperty(), title_font_size(h), true);
    title->GetTextProperty()->SetJustificationToCentered();
    title->GetTextProperty()->SetVerticalJustificationToCentered();
    title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    title->SetPosition(0.5, 0.45);
    title_pane->AddActor2D(title);

    bar->SetLookupTable(lut);
    bar->SetOrientationToVertical();
    bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    bar->SetPosition(0.10, 0.10);
    bar->SetPosition2(0.84, 0.76);  // width, height relative to the position
    bar->SetBarRatio(0.22);
    bar->SetNumberOfLabels(6);
    bar->SetLabelFormat("%-#6.3g");
    bar->UnconstrainedFontSizeOn();
    bar->SetTextPositionToSucceedScalarBar();
    bar->SetMaximumWidthInPixels(static_cast<int>(0.16 * opt.width));
    bar->SetTitle("");
    style_text(bar_title->GetTextProperty(), std::max(8, static_cast<int>(0.021 * h)), true);
    bar_title->GetTextProperty()->SetJustificationToCentered();
    bar_title->GetTextProperty()->SetVerticalJustificationToBottom();
    bar_title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    bar_title->SetPosition(0.45, 0.905);
    bar_pane->AddActor2D(bar_title);
    style_text(bar->GetLabelTextProperty(), std::max(8, static_cast<int>(0.018 * h)));
    style_text(bar->GetAnnotationTextProperty(), std::max(8, static_cast<int>(0.018 * h)));
    bar->GetFrameProperty()->SetColor(0.0, 0.0, 0.0);
    bar->DrawFrameOff();
    bar_pane->AddActor2D(bar);
  }

  // The context, sized by the layout of the first frame's shown box.
  void make_context(const Box<2>& box) {
    layout = fit_layout(opt.width, opt.height, box.extent());
    ctx = std::make_unique<detail::OffscreenContext>(opt.backend, layout.width, layout.height);
    const double sx = layout.scene_w() / layout.width, sy = layout.scene_h() / layout.height;
    scene->SetViewport(0.0, 0.0, sx, sy);
    title_pane->SetViewport(0.0, sy, 1.0, 1.0);
    bar_pane->SetViewport(sx, 0.0, 1.0, sy);
    for (vtkRenderer* r : {scene.Get(), title_pane.Get(), bar_pane.Get()}) {
      ctx->window()->AddRenderer(r);
    }
  }

  // Camera: the shown box fills the area inside the margins, square pixels.
  double place_camera(const Box<2>& domain) {
    const double pw = layout.scene_w(), ph = layout.scene_h();
    const double aw = layout.area_w(), ah = layout.area_h();
    const Vec<2> e = domain.extent();
    const double world_per_px = std::max(e.x() / aw, e.y() / ah);
    const Vec<2> centre = 0.5 * (domain.lo + domain.hi);
    const double cxp = layout.left + 0.5 * aw;
    const double cyp = layout.bottom + 0.5 * ah;
    const double fx = centre.x() - (cxp - 0.5 * pw) * world_per_px;
    const double fy = centre.y() - (cyp - 0.5 * ph) * world_per_px;
    const double l = std::max(e.x(), e.y());
    vtkCamera* cam = scene->GetActiveCamera();
    cam->SetFocalPoint(fx, fy, 0.0);
    cam->SetPosition(fx, fy, 10.0 * l);
    cam->SetViewUp(0.0, 1.0, 0.0);
    cam->SetParallelScale(0.5 * ph * world_per_px);
    cam->SetClippingRange(5.0 * l, 15.0 * l);
    return world_per_px;
  }

  // Axes over the domain's extent, along the shown box's lower and left sides (left of an inlet
  // zone's particles, not over them).
  void add_axes(const Box<2>& domain, const Box<2>& box) {
    const int fs = std::max(8, static_cast<int>(0.018 * opt.height));
    auto make = [&](double x1, double y1, double x2, double y2, double r1, double r2, int labels,
                    const char* name) {
      vtkNew<vtkAxisActor2D> axis;
      axis->GetPositionCoordinate()->SetCoordinateSystemToWorld();
      axis->GetPositionCoordinate()->SetValue(x1, y1, 0.0);
      axis->GetPosition2Coordinate()->SetCoordinateSystemToWorld();
      axis->GetPosition2Coordinate()->SetValue(x2, y2, 0.0);
      axis->SetRange(r1, r2);
      axis->SetNumberOfLabels(labels);
      axis->AdjustLabelsOff();
      axis->SetLabelFormat("%g");
      axis->SetTitle(name);
      axis->UseFontSizeFromPropertyOn();
      axis->SetTickLength(std::max(4, static_cast<int>(0.008 * opt.height)));
      axis->SetTickOffset(2);
      axis->SetTitlePosition(0.5);
      style_text(axis->GetLabelTextProperty(), fs);
      style_text(axis->GetTitleTextProperty(), static_cast<int>(1.3 * fs), true);
      axis->GetTitleTextProperty()->SetItalic(true);
      axis->GetProperty()->SetColor(0.0, 0.0, 0.0);
      axis->GetProperty()->SetLineWidth(1.0f);
      scene->AddActor2D(axis);
    };
    // The labels fall evenly over the axis's range: over a domain whose ends are not round
    // numbers (a dam break's 5a = 0.28575) the axis spans only the round ticks inside it, so that
    // the labels are round (the outline still shows the domain).
    const AxisSpan sx = round_span(domain.lo.x(), domain.hi.x());
    const AxisSpan sy = round_span(domain.lo.y(), domain.hi.y());
    make(sx.lo, box.lo.y(), sx.hi, box.lo.y(), sx.lo, sx.hi, sx.labels, "x");
    // Drawn top to bottom so that ticks and labels fall outside the domain, on the left.
    make(box.lo.x(), sy.hi, box.lo.x(), sy.lo, sy.hi, sy.lo, sy.labels, "y");
  }

  void add_outline(const Box<2>& d, double z) {
    vtkNew<vtkPoints> pts;
    pts->InsertNextPoint(d.lo.x(), d.lo.y(), z);
    pts->InsertNextPoint(d.hi.x(), d.lo.y(), z);
    pts->InsertNextPoint(d.hi.x(), d.hi.y(), z);
    pts->InsertNextPoint(d.lo.x(), d.hi.y(), z);
    vtkNew<vtkCellArray> lines;
    const vtkIdType ids[5] = {0, 1, 2, 3, 0};
    lines->InsertNextCell(5, ids);
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);
    poly->SetLines(lines);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0.0, 0.0, 0.0);
    actor->GetProperty()->SetLineWidth(1.5f);
    actor->GetProperty()->LightingOff();
    scene->AddActor(actor);
  }

  // The solid bodies: each outline filled light grey with a black edge, at height z.
  void add_solids(double z) {
    for (const auto& outline : opt.solids) {
      if (outline.size() < 3) continue;
      vtkNew<vtkPoints> pts;
      for (const auto& p : outline) pts->InsertNextPoint(p[0], p[1], z);
      std::vector<vtkIdType> ids(outline.size());
      for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<vtkIdType>(i);
      vtkNew<vtkCellArray> polys, lines;
      polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      ids.push_back(0);
      lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      for (int pass = 0; pass < 2; ++pass) {
        vtkNew<vtkPolyData> poly;
        poly->SetPoints(pts);
        if (pass == 0)
          poly->SetPolys(polys);
        else
          poly->SetLines(lines);
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputData(poly);
        vtkNew<vtkActor> actor;
        actor->SetMapper(mapper);
        if (pass == 0)
          actor->GetProperty()->SetColor(0.75, 0.75, 0.75);
        else
          actor->GetProperty()->SetColor(0.0, 0.0, 0.0);
        actor->GetProperty()->SetLineWidth(1.5f);
        actor->GetProperty()->LightingOff();
        scene->AddActor(actor);
      }
    }
  }

  // Four background-coloured rectangles of width w around the domain, at height z.
  void add_mask(const Box<2>& d, double w, double z) {
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> quads;
    auto rect = [&](double x0, double y0, double x1, double y1) {
      const vtkIdType base = pts->GetNumberOfPoints();
      pts->InsertNextPoint(x0, y0, z);
      pts->InsertNextPoint(x1, y0, z);
      pts->InsertNextPoint(x1, y1, z);
      pts->InsertNextPoint(x0, y1, z);
      const vtkIdType ids[4] = {base, base + 1, base + 2, base + 3};
      quads->InsertNextCell(4, ids);
    };
    rect(d.lo.x() - w, d.lo.y() - w, d.hi.x() + w, d.lo.y());  // below
    rect(d.lo.x() - w, d.hi.y(), d.hi.x() + w, d.hi.y() + w);  // above
    rect(d.lo.x() - w, d.lo.y(), d.lo.x(), d.hi.y());          // left
    rect(d.hi.x(), d.lo.y(), d.hi.x() + w, d.hi.y());          // right
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);
    poly->SetPolys(quads);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(kWhite[0], kWhite[1], kWhite[2]);
    actor->GetProperty()->LightingOff();
    scene->AddActor(actor);
  }

  // Particle splats coloured through the lookup table; sets up the scalar bar.
  // With `interp` (contours or streamlines drawn over the particles), the discs overlap and the
  // same quantity interpolated onto `grid` is laid under them, so that no white gaps between
  // particles compete with the lines.
  // `omega`: the vorticity on `grid` (color_by = vorticity).
  void add_particles(const ParticleView<2>& v, const Box<2>& box, double spacing,
                     double world_per_px, const ParticleInterpolator* interp, const Grid2& grid,
                     const std::vector<double>& omega) {
    const std::size_t n = v.size();
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(static_cast<vtkIdType>(n));
    for (std::size_t b = 0; b < n; ++b) {
      pts->SetPoint(static_cast<vtkIdType>(b), v.r[b].x(), v.r[b].y(), 0.0);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);

    const std::string& by = opt.color_by;
    vtkSmartPointer<vtkDataArray> scalars;
    double lo = 0.0, hi = 1.0;
    if (by == "phase") {
      auto a = vtkSmartPointer<vtkIntArray>::New();
      a->SetNumberOfValues(static_cast<vtkIdType>(n));
      int count = 2;
      for (std::size_t b = 0; b < n; ++b) {
        const int ph = v.phase.size() == n ? v.phase[b] : 0;
        a->SetValue(static_cast<vtkIdType>(b), ph);
        count = std::max(count, ph + 1);
      }
      scalars = a;
      detail::fill_phases(lut, count, opt.colormap);
      bar_title->SetInput("phase");
      show_phase_legend(count);
    } else {
      auto a = vtkSmartPointer<vtkDoubleArray>::New();
      a->SetNumberOfValues(static_cast<vtkIdType>(n));
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (std::size_t b = 0; b < n; ++b) {
        double s = 0.0;
        if (by == "speed") s = v.u[b].norm();
        if (by == "pressure") s = v.p.size() == n ? v.p[b] : 0.0;
        if (by == "density") s = v.rho.size() == n ? v.rho[b] : 0.0;
        if (by == "vorticity") s = sample(grid, omega, v.r[b]);
        if (by == "disorder") s = v.disorder.size() == n ? v.disorder[b] : 0.0;
        a->SetValue(static_cast<vtkIdType>(b), s);
        if (std::isfinite(s)) lo = std::min(lo, s), hi = std::max(hi, s);
      }
      if (by == "speed") lo = 0.0;
      if (!(lo <= hi)) lo = 0.0, hi = 1.0;
      // Vorticity and disorder: a range symmetric about 0 (a diverging map; disorder > 0 where
      // particles cluster, < 0 at holes), up to the 99th percentile of the magnitude so that the
      // singular corners of a lid-driven cavity do not wash the vortices out.
      if (by == "vorticity" || by == "disorder") {
        std::vector<double> mag;
        mag.reserve(n);
        for (vtkIdType b = 0; b < a->GetNumberOfValues(); ++b) {
          if (std::isfinite(a->GetValue(b))) mag.push_back(std::abs(a->GetValue(b)));
        }
        double m = 0.0;
        if (!mag.empty()) {
          const auto at = mag.begin() + static_cast<std::ptrdiff_t>(0.99 * (mag.size() - 1));
          std::nth_element(mag.begin(), at, mag.end());
          m = *at;
        }
        lo = -m, hi = m;
      }
      {
        double rho = 0.0;
        for (double r : v.rho) rho += r;
        rho = v.rho.empty() ? 1.0 : rho / static_cast<double>(v.rho.size());
        double umax = 0.0;
        for (const auto& u : v.u) umax = std::max(umax, u.norm());
        const double u = opt.velocity_scale > 0.0 ? opt.velocity_scale : umax;
        std::tie(lo, hi) =
            detail::uniform_field_range(by, lo, hi, u, rho, v.domain.extent().maxCoeff());
      }
      if (opt.color_range) lo = opt.color_range->first, hi = opt.color_range->second;
      if (!(hi > lo)) {
        const double pad = std::max(1e-12, 1e-6 * std::abs(lo));
        lo -= pad, hi += pad;
      }
      scalars = a;
      std::string map = opt.colormap;
      if (map.empty()) {
        map = by == "speed"                                               ? "viridis"
              : by == "pressure" || by == "vorticity" || by == "disorder" ? "coolwarm"
                                                                          : "plasma";
      }
      // Ends that are zero up to round-off are shown as 0 (not -1.7e-11).
      if (std::abs(lo) < 1e-9 * (hi - lo)) lo = 0.0;
      if (std::abs(hi) < 1e-9 * (hi - lo)) hi = 0.0;
      // Ticks at round numbers; a data range that ends just short of a tick is widened to it
      // (0 .. 0.991 shows as 0 .. 1 with ticks 0, 0.2, ..., 1).
      const double step = nice_step(hi - lo, 5);
      if (!opt.color_range) {
        const double up = std::ceil(hi / step - 1e-9) * step;
        const double down = std::floor(lo / step + 1e-9) * step;
        if (up - hi <= 0.1 * (hi - lo)) hi = up;
        if (lo - down <= 0.1 * (hi - lo)) lo = down;
      }
      ticks->Reset();
      for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) {
        ticks->InsertNextValue(std::abs(t) < 1e-9 * step ? 0.0 : t);
      }
      bar->SetCustomLabels(ticks);
      bar->SetUseCustomLabels(ticks->GetNumberOfTuples() >= 2);
      bar->SetLabelFormat(tick_format(step, std::max(std::abs(lo), std::abs(hi))).c_str());
      detail::fill_continuous(lut, map, lo, hi);
      bar_title->SetInput(by == "speed"       ? "speed |u|"
                          : by == "vorticity" ? "vorticity"
                                              : by.c_str());
      bar->SetVisibility(true);
    }
    scalars->SetName(by.c_str());
    poly->GetPointData()->SetScalars(scalars);

    vtkNew<vtkPointGaussianMapper> mapper;
    mapper->SetInputData(poly);
    mapper->SetLookupTable(lut);
    mapper->SetScalarRange(lut->GetTableRange());
    mapper->UseLookupTableScalarRangeOn();
    mapper->ScalarVisibilityOn();
    mapper->SetScalarModeToUsePointData();
    mapper->EmissiveOff();
    double scale = opt.point_scale;
    if (!(scale > 0.0)) scale = spacing / world_per_px >= 8.0 && interp == nullptr ? 0.95 : 1.5;
    if (interp != nullptr && by != "phase") {
      add_field_under(*interp, grid, scalars, v.domain, by == "vorticity" ? &omega : nullptr,
                      has_free_surface(v));
    }
    mapper->SetScaleFactor(0.5 * scale * spacing);
    mapper->SetSplatShaderCode(
        "//VTK::Color::Impl\n"
        "  if (dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy) > 1.0) { discard; }\n");
    mapper->SetTriangleScale(1.05f);
    // Splats larger than the spacing would spill over the walls: mask a band outside the box.
    if (scale > 1.0) add_mask(box, 0.5 * scale * spacing, 0.001 * v.domain.extent().maxCoeff());
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetAmbient(1.0);
    actor->GetProperty()->SetDiffuse(0.0);
    actor->GetProperty()->SetSpecular(0.0);
    scene->AddActor(actor);
  }

  // The particles' scalars interpolated onto the grid, as a smooth colour image below the discs.
  // `on_grid`: the field on the grid already (vorticity), drawn as it is.
  void add_field_under(const ParticleInterpolator& interp, const Grid2& g, vtkDataArray* scalars,
                       const Box<2>& d, const std::vector<double>* on_grid, bool surface) {
    std::vector<double> field;
    if (on_grid != nullptr) {
      field = *on_grid;
    } else {
      std::vector<double> values(static_cast<std::size_t>(scalars->GetNumberOfTuples()));
      for (std::size_t b = 0; b < values.size(); ++b) {
        values[b] = scalars->GetComponent(static_cast<vtkIdType>(b), 0);
      }
      // With a free surface the nodes outside the fluid are NaN, drawn in the background colour.
      field = interp.scalar(g, values, surface ? std::nan("") : lut->GetTableRange()[0]);
      if (surface) lut->SetNanColor(1.0, 1.0, 1.0, 1.0);
    }
    auto img = image_of(g, -0.002 * d.extent().maxCoeff());
    vtkNew<vtkDoubleArray> a;
    a->SetName("field");
    a->SetNumberOfValues(static_cast<vtkIdType>(field.size()));
    for (std::size_t k = 0; k < field.size(); ++k) a->SetValue(static_cast<vtkIdType>(k), field[k]);
    img->GetPointData()->SetScalars(a);
    vtkNew<vtkDataSetMapper> mapper;
    mapper->SetInputData(img);
    mapper->SetLookupTable(lut);
    mapper->UseLookupTableScalarRangeOn();
    mapper->ScalarVisibilityOn();
    mapper->InterpolateScalarsBeforeMappingOn();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->LightingOff();
    scene->AddActor(actor);
  }

  // Discrete legend for phases: a swatch and "phase k" per fluid, in the scalar-bar pane.
  void show_phase_legend(int count) {
    bar->SetVisibility(false);
    const int fs = std::max(8, static_cast<int>(0.019 * opt.height));
    // Rows and swatches as fractions of the pane, but no closer than the labels need in a low
    // pane (a wide domain).
    const double pane_h = layout.scene_h();
    const double row = std::max(0.075, 1.7 * fs / pane_h);
    const double swatch_h = std::max(0.045, 1.1 * fs / pane_h);
    const double first = std::min(0.86, 0.905 - 0.9 * fs / pane_h);  // below the pane's title
    for (int k = 0; k < count; ++k) {
      double rgb[3];
      lut->GetTableValue(k, rgb);
      const double top = first - row * k;
      vtkNew<vtkPoints> pts;
      pts->InsertNextPoint(0.10, top - swatch_h, 0.0);
      pts->InsertNextPoint(0.32, top - swatch_h, 0.0);
      pts->InsertNextPoint(0.32, top, 0.0);
      pts->InsertNextPoint(0.10, top, 0.0);
      vtkNew<vtkCellArray> quad;
      const vtkIdType ids[4] = {0, 1, 2, 3};
      quad->InsertNextCell(4, ids);
      vtkNew<vtkPolyData> poly;
      poly->SetPoints(pts);
      poly->SetPolys(quad);
      vtkNew<vtkCoordinate> normalized;
      normalized->SetCoordinateSystemToNormalizedViewport();
      vtkNew<vtkPolyDataMapper2D> mapper;
      mapper->SetInputData(poly);
      mapper->SetTransformCoordinate(normalized);
      auto swatch = vtkSmartPointer<vtkActor2D>::New();
      swatch->SetMapper(mapper);
      swatch->GetProperty()->SetColor(rgb);
      auto label = vtkSmartPointer<vtkTextActor>::New();
      const std::string name = static_cast<std::size_t>(k) < opt.phase_names.size()
                                   ? opt.phase_names[static_cast<std::size_t>(k)]
                                   : "phase " + std::to_string(k);
      label->SetInput(name.c_str());
      style_text(label->GetTextProperty(), fs);
      label->GetTextProperty()->SetVerticalJustificationToCentered();
      label->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
      label->SetPosition(0.38, top - 0.5 * swatch_h);
      for (vtkProp* p : {static_cast<vtkProp*>(swatch), static_cast<vtkProp*>(label)}) {
        bar_pane->AddViewProp(p);
        legend.emplace_back(p);
      }
    }
  }

  static vtkSmartPointer<vtkImageData> image_of(const Grid2& g, double z) {
    auto img = vtkSmartPointer<vtkImageData>::New();
    img->SetDimensions(g.nx, g.ny, 1);
    img->SetOrigin(g.origin.x(), g.origin.y(), z);
    img->SetSpacing(g.dx, g.dy, 1.0);
    return img;
  }

  void add_streamlines(const Grid2& g, const std::vector<Vec<2>>& vel, const Box<2>& d, double umax,
                       double z) {
    auto img = image_of(g, z);
    vtkNew<vtkDoubleArray> a;
    a->SetName("velocity");
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(static_cast<vtkIdType>(g.size()));
    for (std::size_t k = 0; k < g.size(); ++k) {
      a->SetTuple3(static_cast<vtkIdType>(k), vel[k].x(), vel[k].y(), 0.0);
    }
    img->GetPointData()->SetVectors(a);

    const Vec<2> e = d.extent();
    const double l = std::max(e.x(), e.y());
    const double s = l / std::max(1, opt.streamline_seeds);
    const int sx = std::max(1, static_cast<int>(std::lround(e.x() / s)));
    const int sy = std::max(1, static_cast<int>(std::lround(e.y() / s)));
    vtkNew<vtkPoints> seed_pts;
    for (int j = 0; j < sy; ++j) {
      for (int i = 0; i < sx; ++i) {
        seed_pts->InsertNextPoint(d.lo.x() + (i + 0.5) * e.x() / sx,
                                  d.lo.y() + (j + 0.5) * e.y() / sy, z);
      }
    }
    vtkNew<vtkPolyData> seeds;
    seeds->SetPoints(seed_pts);

    vtkNew<vtkStreamTracer> tracer;
    tracer->SetInputData(img);
    tracer->SetSourceData(seeds);
    tracer->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "velocity");
    tracer->SetIntegratorTypeToRungeKutta4();
    tracer->SetIntegrationDirectionToBoth();
    // Steps in length units (1/250 of the box) so that the cost does not grow with the grid.
    tracer->SetIntegrationStepUnit(vtkStreamTracer::LENGTH_UNIT);
    tracer->SetInitialIntegrationStep(0.004 * l);
    tracer->SetMaximumPropagation(e.x() + e.y());  // per direction: closes a loop along the walls
    tracer->SetMaximumNumberOfSteps(4000);
    tracer->SetTerminalSpeed(1e-4 * std::max(umax, 1e-300));
    tracer->SetComputeVorticity(false);
    tracer->Update();

    // Seeds on one streamline give the same curve many times over: keep a traced line only if
    // most of it runs through cells (of half the seed spacing) no kept line has visited yet.
    vtkPolyData* traced = tracer->GetOutput();
    const double cell = 0.5 * s;
    const int ox = static_cast<int>(std::ceil(e.x() / cell)) + 1;
    const int oy = static_cast<int>(std::ceil(e.y() / cell)) + 1;
    std::vector<char> visited(static_cast<std::size_t>(ox) * oy, 0);
    auto cell_of = [&](const double* x) {
      const int i = std::clamp(static_cast<int>((x[0] - d.lo.x()) / cell), 0, ox - 1);
      const int j = std::clamp(static_cast<int>((x[1] - d.lo.y()) / cell), 0, oy - 1);
      return static_cast<std::size_t>(i) + static_cast<std::size_t>(ox) * j;
    };
    vtkNew<vtkCellArray> kept;
    vtkCellArray* lines = traced->GetLines();
    vtkIdType npts = 0;
    const vtkIdType* ids = nullptr;
    std::vector<std::size_t> cells;
    for (lines->InitTraversal(); lines->GetNextCell(npts, ids);) {
      if (npts < 2) continue;
      cells.clear();
      std::size_t fresh = 0;
      for (vtkIdType k = 0; k < npts; ++k) {
        const std::size_t c = cell_of(traced->GetPoint(ids[k]));
        if (cells.empty() || cells.back() != c) {
          cells.push_back(c);
          fresh += visited[c] == 0;
        }
      }
      if (fresh < 0.5 * static_cast<double>(cells.size())) continue;
      for (std::size_t c : cells) visited[c] = 1;
      kept->InsertNextCell(npts, ids);
    }
    vtkNew<vtkPolyData> streamlines;
    streamlines->SetPoints(traced->GetPoints());
    streamlines->SetLines(kept);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(streamlines);
    mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0.12, 0.12, 0.12);
    actor->GetProperty()->SetLineWidth(
        static_cast<float>(std::max(1.0, 1.4 * opt.height / 1024.0)));
    actor->GetProperty()->LightingOff();
    scene->AddActor(actor);
  }

  void add_psi(const Grid2& g, const std::vector<double>& psi, double scale, double z) {
    auto img = image_of(g, z);
    vtkNew<vtkDoubleArray> a;
    a->SetName("psi");
    a->SetNumberOfValues(static_cast<vtkIdType>(g.size()));
    double lo = 0.0, hi = 0.0;
    for (std::size_t k = 0; k < g.size(); ++k) {
      a->SetValue(static_cast<vtkIdType>(k), psi[k]);
      lo = std::min(lo, psi[k]);
      hi = std::max(hi, psi[k]);
    }
    img->GetPointData()->SetScalars(a);
    const PsiLevels levels = stream_function_levels(lo, hi, scale);
    // Lines of 2 px (at 1024 px) on a white halo, legible over dark and light colours alike.
    const double width = std::max(1.0, 2.0 * opt.height / 1024.0);
    auto draw = [&](const std::vector<double>& values, const detail::Rgb& colour) {
      if (values.empty()) return;
      vtkNew<vtkContourFilter> contour;
      contour->SetInputData(img);
      contour->SetNumberOfContours(static_cast<int>(values.size()));
      for (std::size_t k = 0; k < values.size(); ++k) {
        contour->SetValue(static_cast<int>(k), values[k]);
      }
      contour->ComputeScalarsOff();
      contour->ComputeNormalsOff();
      contour->Update();
      auto halo = line_actor(contour->GetOutputPort(), {1.0, 1.0, 1.0}, width + 1.5);
      auto line = line_actor(contour->GetOutputPort(), colour, width);
      line->SetPosition(0.0, 0.0, 0.0005 * (g.dx * (g.nx - 1)));  // above its halo
      scene->AddActor(halo);
      scene->AddActor(line);
    };
    draw(levels.main, {0.0, 0.0, 0.0});
    // Counter-rotating corner vortices: Ghia's small levels of the other sign, in red.
    draw(levels.secondary, {0.85, 0.0, 0.0});
  }

  // Velocity arrows on a regular grid: flat, black on a white halo (legible on every colour of
  // the maps), length proportional to |u| (kArrowLength cells at the scale speed); arrows shorter
  // than a fifth of that or 9 pixels are left out (dots, not arrows). A reference arrow with its
  // speed goes under the scalar bar.
  static constexpr double kArrowLength = 0.85;
  void add_glyphs(const ParticleInterpolator& interp, const Box<2>& d, double umax, double z,
                  double world_per_px) {
    const Vec<2> e = d.extent();
    const double l = std::max(e.x(), e.y());
    const double s = l / std::max(1, opt.glyph_count);
    const int gx = std::max(1, static_cast<int>(std::lround(e.x() / s)));
    const int gy = std::max(1, static_cast<int>(std::lround(e.y() / s)));
    std::vector<std::pair<Vec<2>, Vec<2>>> samples;
    double vmax = 0.0;
    for (int j = 0; j < gy; ++j) {
      for (int i = 0; i < gx; ++i) {
        const Vec<2> x(d.lo.x() + (i + 0.5) * e.x() / gx, d.lo.y() + (j + 0.5) * e.y() / gy);
        double w = 0.0;
        const Vec<2> u = interp.velocity(x, &w);
        if (!(w > 0.0)) continue;
        samples.emplace_back(x, u);
        vmax = std::max(vmax, u.norm());
      }
    }
    const double scale_speed = opt.velocity_scale > 0.0 ? opt.velocity_scale : std::max(vmax, umax);
    if (samples.empty() || !(scale_speed > 0.0)) return;
    vtkNew<vtkPoints> pts;
    vtkNew<vtkDoubleArray> vec;
    vec->SetName("velocity");
    vec->SetNumberOfComponents(3);
    const double factor = kArrowLength * s / scale_speed;
    // Shortest arrow drawn: a fifth of the full length, and at least 9 pixels.
    const double shortest = std::max(0.2 * scale_speed, 9.0 * world_per_px / factor);
    for (const auto& [x, u] : samples) {
      if (u.norm() < shortest) continue;
      pts->InsertNextPoint(x.x(), x.y(), z);
      vec->InsertNextTuple3(u.x(), u.y(), 0.0);
    }
    if (pts->GetNumberOfPoints() > 0) {
      vtkNew<vtkPolyData> poly;
      poly->SetPoints(pts);
      poly->GetPointData()->SetVectors(vec);
      const auto shape = flat_arrow();
      for (bool fill : {true, false}) {
        vtkNew<vtkPolyData> source;
        source->SetPoints(shape->GetPoints());
        if (fill) source->SetPolys(shape->GetPolys());
        if (!fill) source->SetLines(shape->GetLines());
        vtkNew<vtkGlyph3D> glyph;
        glyph->SetInputData(poly);
        glyph->SetSourceData(source);
        glyph->SetVectorModeToUseVector();
        glyph->SetScaleModeToScaleByVector();
        glyph->OrientOn();
        glyph->SetScaleFactor(factor);
        glyph->Update();
        // A black arrow over a white outline (its halo), as the contour lines.
        auto actor = line_actor(glyph->GetOutputPort(),
                                fill ? detail::Rgb{0.0, 0.0, 0.0} : detail::Rgb{1.0, 1.0, 1.0},
                                std::max(1.0, 1.5 * opt.height / 1024.0));
        if (fill) actor->SetPosition(0.0, 0.0, 0.001 * l);
        scene->AddActor(actor);
      }
    }
    add_arrow_key(scale_speed, factor * scale_speed / world_per_px);
  }

  // The reference arrow (length_px pixels for |u| = speed) and its label, in the scalar-bar pane.
  void add_arrow_key(double speed, double length_px) {
    const double pane_w = layout.bar, pane_h = layout.scene_h();
    const double len = std::min(length_px, 0.8 * pane_w);
    const double fs = std::max(8, static_cast<int>(0.018 * opt.height));
    // In a low frame (a wide domain) the key and the bar keep the room their text needs.
    const double x0 = 0.10 * pane_w, y0 = std::max(0.105 * pane_h, 2.2 * fs + 0.2 * len);
    const double label_y = std::min(y0 - 0.025 * pane_h, y0 - 0.2 * len - 0.3 * fs);
    const double bar_bottom = std::max(0.17, (y0 + 0.2 * len + 0.8 * fs) / pane_h);
    const double bar_top = std::min(0.86, 0.905 - 1.1 * fs / pane_h);  // below the bar's title
    bar->SetPosition(0.10, bar_bottom);
    bar->SetPosition2(0.84, bar_top - bar_bottom);
    const auto shape = flat_arrow();
    for (bool fill : {false, true}) {
      vtkNew<vtkPoints> pts;
      for (vtkIdType k = 0; k < shape->GetNumberOfPoints(); ++k) {
        double p[3];
        shape->GetPoint(k, p);
        // Thickness as drawn in the frame (the arrow scales uniformly with its length).
        pts->InsertNextPoint(x0 + (p[0] + 0.5) * len, y0 + p[1] * len, 0.0);
      }
      vtkNew<vtkPolyData> poly;
      poly->SetPoints(pts);
      if (fill) poly->SetPolys(shape->GetPolys());
      if (!fill) poly->SetLines(shape->GetLines());
      vtkNew<vtkPolyDataMapper2D> mapper;
      mapper->SetInputData(poly);
      auto actor = vtkSmartPointer<vtkActor2D>::New();
      actor->SetMapper(mapper);
      actor->GetProperty()->SetColor(0.0, 0.0, 0.0);
      actor->GetProperty()->SetLineWidth(static_cast<float>(std::max(1.0, opt.height / 1024.0)));
      bar_pane->AddViewProp(actor);
      legend.emplace_back(actor);
    }
    auto label = vtkSmartPointer<vtkTextActor>::New();
    char text[64];
    std::snprintf(text, sizeof text, "|u| = %.3g", speed);
    label->SetInput(text);
    style_text(label->GetTextProperty(), std::max(8, static_cast<int>(0.018 * opt.height)));
    label->GetTextProperty()->SetVerticalJustificationToTop();
    label->GetPositionCoordinate()->SetCoordinateSystemToViewport();
    label->SetPosition(x0, label_y);
    bar_pane->AddViewProp(label);
    legend.emplace_back(label);
  }

  void render(const ParticleView<2>& v, const std::filesystem::path& png) {
    const auto t0 = Clock::now();
    timings = {};
    detail::clear_vtk_errors();  // what VTK reports from here on fails this frame
    const Box<2>& d = v.domain;
    const Vec<2> e = d.extent();
    if (!(e.x() > 0.0) || !(e.y() > 0.0) || !std::isfinite(e.x()) || !std::isfinite(e.y())) {
      throw RenderError("sph::render: the view's domain is empty or not finite");
    }
    if (v.u.size() != v.size()) throw RenderError("sph::render: velocity array has the wrong size");
    const double l = std::max(e.x(), e.y());
    const double spacing = mean_spacing(v);
    const double h = smoothing_length(v, opt.smoothing_length);
    double umax = 0.0;
    for (const auto& u : v.u) umax = std::max(umax, u.norm());

    scene->RemoveAllViewProps();
    for (auto& p : legend) bar_pane->RemoveViewProp(p);
    legend.clear();
    bar_title->SetInput("");
    // Room under the scalar bar for the reference arrow of the glyphs.
    const bool key = opt.glyphs && v.size() > 0;
    bar->SetPosition(0.10, key ? 0.17 : 0.10);
    bar->SetPosition2(0.84, key ? 0.69 : 0.76);
    if (!shown || shown->first.lo != d.lo || shown->first.hi != d.hi) {
      shown.emplace(d, shown_box(v, spacing));
    }
    const Box<2>& box = shown->second;
    if (!ctx) make_context(box);
    const double world_per_px = place_camera(box);

    const bool vorticity_wanted = opt.color_by == "vorticity" && opt.particles;
    const bool need_grid =
        (opt.streamlines || opt.stream_function || vorticity_wanted) && v.size() > 0;
    std::optional<ParticleInterpolator> interp;
    std::vector<Vec<2>> vel;
    Grid2 grid;
    if (need_grid || (opt.glyphs && v.size() > 0)) {
      const auto t1 = Clock::now();
      interp.emplace(v, h);
      if (need_grid) {
        const int nodes = opt.grid_nodes > 0
                              ? opt.grid_nodes
                              : std::clamp(static_cast<int>(std::lround(l / spacing)) + 1, 64, 201);
        grid = make_grid(d, nodes);
        vel = interp->velocity(grid);
      }
      timings.interpolate = seconds_since(t1);
    }

    if (opt.particles && v.size() > 0) {
      std::vector<double> omega;
      if (vorticity_wanted) omega = vorticity(grid, vel);
      add_particles(v, box, spacing, world_per_px, need_grid ? &*interp : nullptr, grid, omega);
    }
    if (opt.axes) add_axes(d, box);
    add_solids(0.015 * l);
    add_outline(d, 0.02 * l);
    if (!opt.particles || v.size() == 0) bar->SetVisibility(false);

    if (interp) {
      const double uscale = opt.velocity_scale > 0.0 ? opt.velocity_scale : umax;
      // psi contours are the streamlines of the 2-D flow: tracing both would draw every curve
      // twice, slightly apart, so the streamlines are left out when the contours are drawn.
      const bool psi_drawn = opt.stream_function && uscale > 0.0;
      if (psi_drawn) {
        const auto t1 = Clock::now();
        const std::vector<double> psi = psi_solver.solve(grid, vel);
        timings.stream_function = seconds_since(t1);
        add_psi(grid, psi, uscale * l, 0.004 * l);
      }
      const auto t1 = Clock::now();
      if (opt.streamlines && umax > 0.0 && !psi_drawn) {
        add_streamlines(grid, vel, d, umax, 0.006 * l);
      }
      if (opt.glyphs) add_glyphs(*interp, d, umax, 0.01 * l, world_per_px);
      timings.pipeline = seconds_since(t1);
    }

    std::string text = opt.title;
    if (!text.empty()) text += "    ";
    text += "t = " + format_number(v.time) + "    step " + std::to_string(v.step);
    title->SetInput(text.c_str());
    fit_title(title, text, title_font_size(opt.height), layout.width, ctx->window()->GetDPI());

    auto t2 = Clock::now();
    ctx->make_current();
    ctx->window()->Render();
    detail::throw_on_vtk_error("frame of step " + std::to_string(v.step));
    const Image image = capture(ctx->window());
    timings.render = seconds_since(t2);
    if (info.empty()) info = ctx->describe();
    check_not_blank(image, v.size() > 0 && opt.particles);

    t2 = Clock::now();
    write_png_atomic(image, png);
    timings.write = seconds_since(t2);
    timings.total = seconds_since(t0);
  }

  void check_not_blank(const Image& image, bool expect_scene) const {
    const PixelStats all = pixel_stats(image);
    if (all.all_black) {
      throw RenderError("sph::render: the " + std::string(detail::to_string(opt.backend)) +
                        " context produced an all-black frame (GL context not working)");
    }
    if (is_blank(all, 0.002)) {
      throw RenderError("sph::render: the frame is blank (" + std::to_string(all.distinct) +
                        " colours, " + format_number(100.0 * all.foreground) +
                        " % non-background pixels)");
    }
    if (expect_scene) {
      // The domain area alone (inside the margins of the scene viewport) must show particles.
      Image crop;
      const Layout& l = layout;
      const int x0 = static_cast<int>(l.left + 0.02 * l.scene_w());
      const int x1 = static_cast<int>(l.scene_w() - l.right - 0.02 * l.scene_w());
      const int y0 = static_cast<int>(l.title + l.top + 0.02 * l.scene_h());
      const int y1 = static_cast<int>(l.height - l.bottom - 0.02 * l.scene_h());
      crop.width = std::max(1, x1 - x0);
      crop.height = std::max(1, y1 - y0);
      crop.rgb.reserve(static_cast<std::size_t>(crop.width) * crop.height * 3);
      for (int y = y0; y < y0 + crop.height; ++y) {
        for (int x = x0; x < x0 + crop.width; ++x) {
          const auto p = image.at(x, y);
          crop.rgb.insert(crop.rgb.end(), p.begin(), p.end());
        }
      }
      const PixelStats inner = pixel_stats(crop);
      // Any particle colour differs from the white background; a frame of particles covers far
      // more than 0.5 % of the domain.
      std::size_t white = 0;
      for (std::size_t k = 0; k + 2 < crop.rgb.size(); k += 3) {
        if (crop.rgb[k] == 255 && crop.rgb[k + 1] == 255 && crop.rgb[k + 2] == 255) ++white;
      }
      const double covered = 1.0 - static_cast<double>(white) / (crop.rgb.size() / 3.0);
      if (covered < 0.005 || inner.distinct < 2) {
        throw RenderError("sph::render: no particles visible in the frame (" +
                          format_number(100.0 * covered) + " % of the domain drawn)");
      }
    }
  }
};

FrameRenderer::FrameRenderer(const FrameOptions& options) : impl_(new Impl(options)) {}

FrameRenderer::~FrameRenderer() { delete impl_; }

void FrameRenderer::set_solids(std::vector<std::vector<std::array<double, 2>>> solids) {
  impl_->opt.solids = std::move(solids);
}

void FrameRenderer::render(const ParticleView<2>& view, const std::filesystem::path& png) {
  impl_->render(view, png);
}

const FrameOptions& FrameRenderer::options() const { return impl_->opt; }

const FrameTimings& FrameRenderer::last_timings() const { return impl_->timings; }

std::string FrameRenderer::context_info() const { return impl_->info; }

}  // namespace sph::render
