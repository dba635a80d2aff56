#include "render_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <system_error>

#include "cases/scene.hpp"
#include "cases/schema.hpp"
#include "cli.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"

namespace sph::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The .vtu files of a run, in output order: from particles.pvd if there is one, else every
// particles_*.vtu by name (the step is zero-padded, so names sort by step).
std::vector<fs::path> list_outputs(const fs::path& dir) {
  std::vector<fs::path> files;
  const fs::path pvd = dir / "particles.pvd";
  std::error_code ec;
  if (fs::exists(pvd, ec)) {
    for (const auto& [time, name] : io::read_pvd(pvd)) {
      const fs::path f = dir / name;
      if (!fs::exists(f, ec)) {
        throw CommandError(fmt::format("{} lists '{}', which does not exist", pvd.string(), name));
      }
      files.push_back(f);
    }
    if (files.empty()) throw CommandError(fmt::format("{} lists no .vtu files", pvd.string()));
    return files;
  }
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.starts_with("particles_") && name.ends_with(".vtu")) {
      files.push_back(entry.path());
    }
  }
  if (ec) throw CommandError(fmt::format("cannot list '{}': {}", dir.string(), ec.message()));
  if (files.empty()) {
    throw CommandError(
        fmt::format("no particles.pvd and no particles_*.vtu files in '{}' (was it written with "
                    "output.vtu = false?)",
                    dir.string()));
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A 2-D particle view over arrays read back from a .vtu file.
struct ViewData {
  std::vector<Vec<2>> r, u;
  std::vector<double> rho, p, disorder;
  std::vector<std::int32_t> phase;
  std::vector<std::int64_t> id;
  std::vector<std::int32_t> free_surface;
  double time = 0.0;
  long step = 0;

  ParticleView<2> view(const Box<2>& domain) const {
    return ParticleView<2>{r, u, {}, rho, p, phase, id, disorder, free_surface, time, step, domain};
  }
};

ViewData to_view_data(const io::VtuData& d, const fs::path& file) {
  const std::size_t n = d.x.size();
  if (d.y.size() != n || d.ux.size() != n || d.uy.size() != n) {
    throw CommandError(
        fmt::format("cannot read '{}': positions and velocities differ in length", file.string()));
  }
  ViewData v;
  v.r.resize(n);
  v.u.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    v.r[a] = Vec<2>(d.x[a], d.y[a]);
    v.u[a] = Vec<2>(d.ux[a], d.uy[a]);
  }
  // Optional arrays: the renderer uses them only when their length matches.
  if (d.free_surface.size() == n) v.free_surface = d.free_surface;
  if (d.density.size() == n) v.rho = d.density;
  if (d.pressure.size() == n) v.p = d.pressure;
  if (d.disorder.size() == n) v.disorder = d.disorder;
  if (d.phase.size() == n) v.phase = d.phase;
  if (d.id.size() == n) v.id = d.id;
  v.time = d.time;
  v.step = d.step;
  return v;
}

// The frame_<step>.png already in `frames` (an earlier rendering, or the run's own frames when
// --out names OUT_DIR/frames) are removed, saying so, so that the folder holds this rendering only.
void replace_earlier_frames(const fs::path& frames, bool quiet) {
  std::vector<fs::path> earlier;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames, ec))
    if (io::is_run_output(fs::path("frames") / e.path().filename()) && !e.is_directory(ec))
      earlier.push_back(e.path());
  for (const auto& f : earlier) {
    fs::remove(f, ec);
    if (ec) throw CommandError(fmt::format("cannot remove '{}': {}", f.string(), ec.message()));
  }
  if (!earlier.empty() && !quiet)
    fmt::print("sph: replacing the {} earlier frame{} in {}\n", earlier.size(),
               earlier.size() == 1 ? "" : "s", frames.string());
}

int render_impl(const RenderCommandOptions& o) {
  const auto t_start = Clock::now();
  std::error_code ec;
  const fs::path& dir = o.out_dir;
  if (!fs::exists(dir, ec)) throw CommandError(fmt::format("'{}': no such folder", dir.string()));
  if (!fs::is_directory(dir, ec))
    throw CommandError(fmt::format("'{}' is not a folder", dir.string()));
  const fs::path case_file = dir / "case.toml";
  if (!fs::exists(case_file, ec)) {
    throw CommandError(fmt::format(
        "'{}' has no case.toml (every `sph run` writes one): is it a run's output folder?",
        dir.string()));
  }
  const io::Config cfg = io::Config::load(case_file, cases::case_schema(), o.overrides);
  const auto dimension = cfg.get_int("case.dimension");
  if (dimension != 2) {
    throw CommandError(fmt::format("'{}' holds a {}-D run; frames are rendered for 2-D scenes only",
                                   dir.string(), dimension));
  }
  if (o.every < 1) throw CommandError(fmt::format("--every must be >= 1, got {}", o.every));

  const auto& lo = cfg.get_array("domain.lo");
  const auto& hi = cfg.get_array("domain.hi");
  if (lo.size() != 2 || hi.size() != 2) {
    throw CommandError(fmt::format("{}: domain.lo and domain.hi must have 2 values for a 2-D run",
                                   case_file.string()));
  }
  Box<2> domain;
  domain.lo = Vec<2>(lo[0], lo[1]);
  domain.hi = Vec<2>(hi[0], hi[1]);
  const double h = cfg.get_float("particles.h_factor") * cfg.get_float("particles.spacing");

  // The bodies, drawn at each output's time as the run's own frames draw them.
  std::vector<BodyParams<2>> bodies;
  if (!cfg.table_names("body").empty()) bodies = cases::build_scene<2>(cfg).params.bodies;

  const std::vector<fs::path> all = list_outputs(dir);
  std::vector<fs::path> chosen;
  for (std::size_t k = 0; k < all.size(); k += static_cast<std::size_t>(o.every)) {
    chosen.push_back(all[k]);
  }
  if (chosen.back() != all.back()) chosen.push_back(all.back());

  const fs::path frames = o.frames_dir ? *o.frames_dir : dir / "rendered";
  io::ensure_writable_dir(frames);
  replace_earlier_frames(frames, o.quiet);
  std::unique_ptr<render::FrameRenderer> renderer;
  double render_seconds = 0.0;
  for (const fs::path& file : chosen) {
    const io::VtuData data = io::read_vtu(file);
    if (data.dimension != 2) {
      throw CommandError(fmt::format("'{}' holds {}-D particles; frames are rendered for 2-D only",
                                     file.string(), data.dimension));
    }
    const ViewData v = to_view_data(data, file);
    const fs::path png = frames / fmt::format("frame_{:06d}.png", v.step);
    const auto t0 = Clock::now();
    if (!renderer)
      renderer = std::make_unique<render::FrameRenderer>(frame_options_from_case(cfg, h));
    if (!bodies.empty())
      renderer->set_solids(
          frame_solids(bodies, [&](std::size_t b) { return body_pose(bodies[b], v.time); }));
    renderer->render(v.view(domain), png);
    render_seconds += seconds_since(t0);
    if (!o.quiet) {
      fmt::print("sph: {} -> {} ({:.2f} s)\n", file.filename().string(), png.string(),
                 renderer->last_timings().total);
      std::fflush(stdout);
    }
  }
  fmt::print("sph: rendered {} frame{} of '{}' into {} in {:.2f} s ({:.2f} s a frame)\n",
             chosen.size(), chosen.size() == 1 ? "" : "s", cfg.get_string("case.name"),
             frames.string(), seconds_since(t_start),
             render_seconds / static_cast<double>(chosen.size()));
  return kOk;
}

}  // namespace

render::FrameOptions frame_options_from_case(const io::Config& cfg, double h) {
  render::FrameOptions f;
  f.backend =
      cfg.get_string("render.backend") == "egl" ? render::Backend::EGL : render::Backend::OSMesa;
  f.width = static_cast<int>(cfg.get_int("render.width"));
  f.height = static_cast<int>(cfg.get_int("render.height"));
  f.color_by = cfg.get_string("render.color_by");
  f.glyphs = cfg.get_bool("render.glyphs");
  f.streamlines = cfg.get_bool("render.streamlines");
  f.stream_function = cfg.get_bool("render.stream_function");
  f.smoothing_length = h;
  // Phase legend: each fluid's density, e.g. "rho 2" (the pane is narrow).
  if (cfg.has_table("fluid2") || cfg.has_table("fluid3") || cfg.has_table("fluid4")) {
    f.phase_names.push_back(fmt::format("rho {:g}", cfg.get_float("fluid.density")));
    for (int k = 2; k <= 4; ++k) {
      const std::string t = "fluid" + std::to_string(k);
      if (!cfg.has_table(t)) break;
      f.phase_names.push_back(fmt::format("rho {:g}", cfg.get_float(t + ".density")));
    }
  }
  // The description reads better in a figure than the file name; fall back to the name.
  f.title = cfg.get_string("case.description").empty() ? cfg.get_string("case.name")
                                                       : cfg.get_string("case.description");
  return f;
}

int render_output(const RenderCommandOptions& o) {
  return guarded([&] { return render_impl(o); }, {.filesystem_is_input = true});
}

}  // namespace sph::app
