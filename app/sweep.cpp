#include "sweep.hpp"

#include "cli.hpp"
#include "interrupt.hpp"
#include "run.hpp"

#include "cases/scene.hpp"
#include "cases/schema.hpp"
#include "io/config.hpp"
#include "io/output.hpp"
#include "render/render.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

namespace sph::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SceneFacts {
  double spacing = 0, end_time = 0;
  long particles = 0;
};

template <int D>
SceneFacts facts_dim(const io::Config& cfg) {
  const auto sc = cases::build_scene<D>(cfg);
  return {sc.spacing, sc.end_time, static_cast<long>(sc.particles.size())};
}

SceneFacts scene_facts(const io::Config& cfg) {
  return with_dimension(static_cast<int>(cfg.get_int("case.dimension")),
                        [&](auto d) { return facts_dim<decltype(d)::value>(cfg); });
}

}  // namespace

long case_particle_count(const io::Config& cfg) { return scene_facts(cfg).particles; }

namespace {

// Fills status, steps, dt, figures ... of a finished run from what it wrote.
void collect(SweepRow& r, const fs::path& dir, int code) {
  r.exit_code = code;
  r.status = code == kOk            ? "ok"
             : code == kBlowUp      ? "blow-up"
             : code == kInterrupted ? "interrupted"
                                    : "error";
  try {
    const auto d = io::read_csv(dir / "diagnostics.csv");
    const int c_step = d.column("step"), c_time = d.column("time"), c_dt = d.column("dt");
    if (!d.rows.empty() && c_step >= 0 && c_time >= 0 && c_dt >= 0) {
      double dt = 0;
      for (const auto& row : d.rows) dt = std::max(dt, row[c_dt]);
      if (dt > 0) r.dt = dt;
      r.steps = static_cast<long>(d.rows.back()[c_step]);
      r.time_reached = d.rows.back()[c_time];
      if (code == kBlowUp) {
        r.blowup_step = r.steps;
        r.blowup_time = r.time_reached;
      }
    }
  } catch (const std::exception&) {
    // no diagnostics (refused before the first step): leave the defaults
  }
  if (code == kOk) {
    auto s = io::read_summary(dir / "summary.csv");
    if (s.count("steps")) r.steps = static_cast<long>(s["steps"]);
    if (s.count("simulated_time")) r.time_reached = s["simulated_time"];
    if (s.count("particles")) r.particles = static_cast<long>(s["particles"]);
    for (const char* k : {"steps", "simulated_time", "wall_seconds", "render_seconds", "particles"})
      s.erase(k);
    r.figures = std::move(s);
  }
  r.particle_steps = static_cast<double>(r.particles) * static_cast<double>(r.steps);
}

std::string fmt_num(double v, int digits = 4) {
  if (std::isnan(v)) return "";
  return fmt::format("{:.{}g}", v, digits);
}

// The series label of a row in the charts: the scheme, plus what else varies.
std::string group_of(const SweepRow& r, bool by_factor, bool by_resolution) {
  std::string g = r.point.scheme;
  if (by_resolution) g += fmt::format(" n={}", r.point.resolution);
  if (by_factor && r.point.dt_factor) g += fmt::format(" dt x{}", sweep_number(*r.point.dt_factor));
  for (const auto& [key, value] : r.point.varied) g += " " + vary_name(key, value);
  return g;
}

// A plain-text or Markdown table.
std::string table(const std::vector<std::string>& head,
                  const std::vector<std::vector<std::string>>& body, bool markdown) {
  std::vector<std::size_t> w(head.size(), 0);
  for (std::size_t i = 0; i < head.size(); ++i) w[i] = head[i].size();
  for (const auto& row : body)
    for (std::size_t i = 0; i < row.size() && i < w.size(); ++i)
      w[i] = std::max(w[i], row[i].size());
  std::string s;
  auto line = [&](const std::vector<std::string>& cells) {
    if (markdown) s += "| ";
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::string c = i < cells.size() ? cells[i] : "";
      s += c + std::string(w[i] - c.size(), ' ');
      s += markdown ? " | " : "  ";
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    s += "\n";
  };
  line(head);
  if (markdown) {
    s += "|";
    for (std::size_t i = 0; i < w.size(); ++i) s += std::string(w[i] + 2, '-') + "|";
    s += "\n";
  }
  for (const auto& row : body) line(row);
  return s;
}

std::string result_table(const std::vector<SweepRow>& rows, const std::vector<std::string>& figs,
                         bool markdown) {
  std::vector<std::string> head{"run",   "particles", "dt factor", "dt",
                                "steps", "wall (s)",  "CPU (s)",   "status"};
  for (const auto& f : figs) head.push_back(f);
  std::vector<std::vector<std::string>> body;
  for (const auto& r : rows) {
    std::vector<std::string> c{
        r.point.name,
        std::to_string(r.particles),
        r.point.dt_factor ? sweep_number(*r.point.dt_factor) : "case",
        fmt_num(r.dt, 3),
        std::to_string(r.steps),
        fmt_num(r.wall_seconds, 3),
        fmt_num(r.cpu_seconds, 3),
        r.status == "blow-up"
            ? fmt::format("blow-up at step {} (t = {})", r.blowup_step, fmt_num(r.blowup_time, 4))
            : r.status};
    for (const auto& f : figs) {
      const auto it = r.figures.find(f);
      c.push_back(it == r.figures.end() ? "" : fmt_num(it->second, 3));
    }
    body.push_back(std::move(c));
  }
  return table(head, body, markdown);
}

// dt factor down, scheme (and resolution) across: "ok" with the first figure, or the blow-up.
std::string stability_table(const std::vector<SweepRow>& rows, const std::vector<double>& factors,
                            const std::string& fig, bool by_resolution, bool markdown) {
  std::vector<std::string> groups;
  for (const auto& r : rows) {
    const auto g = group_of(r, false, by_resolution);
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  std::vector<std::string> head{"dt factor"};
  head.insert(head.end(), groups.begin(), groups.end());
  std::vector<std::vector<std::string>> body;
  for (double f : factors) {
    std::vector<std::string> c{sweep_number(f)};
    for (const auto& g : groups) {
      std::string cell;
      for (const auto& r : rows) {
        if (group_of(r, false, by_resolution) != g || !r.point.dt_factor || *r.point.dt_factor != f)
          continue;
        const auto it = r.figures.find(fig);
        const std::string value =
            it == r.figures.end() ? "" : fmt::format(" ({} {})", fig, fmt_num(it->second, 3));
        if (sweep_row_stable(r)) {
          cell = "stable" + value;
        } else if (r.status == "ok") {
          cell = "DIVERGED, no blow-up caught" + value;
        } else if (r.status == "blow-up") {
          cell = fmt::format("BLOW-UP step {}, t = {}", r.blowup_step, fmt_num(r.blowup_time, 3));
        } else {
          cell = r.status;
        }
      }
      c.push_back(cell);
    }
    body.push_back(std::move(c));
  }
  return table(head, body, markdown);
}

void draw(const render::ChartSpec& spec, const fs::path& png, render::Backend backend,
          std::vector<fs::path>& written) {
  try {
    render::write_chart(spec, png, backend);
    written.push_back(png);
  } catch (const std::exception& e) {
    warn(fmt::format("chart {} not drawn: {}", png.string(), e.what()));
  }
}

// Adds the points (x, y) of the rows of each group as one series, sorted by x.
template <class FX, class FY>
std::vector<render::Series> series_by_group(const std::vector<const SweepRow*>& rows,
                                            bool by_factor, bool by_resolution, FX fx, FY fy) {
  std::vector<std::string> groups;
  for (const auto* r : rows) {
    const auto g = group_of(*r, by_factor, by_resolution);
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  std::vector<render::Series> out;
  for (const auto& g : groups) {
    std::vector<std::pair<double, double>> pts;
    for (const auto* r : rows)
      if (group_of(*r, by_factor, by_resolution) == g) {
        const double x = fx(*r), y = fy(*r);
        if (std::isfinite(x) && std::isfinite(y)) pts.emplace_back(x, y);
      }
    if (pts.empty()) continue;
    std::sort(pts.begin(), pts.end());
    render::Series s;
    s.label = g;
    s.style = render::Series::Style::LinePoints;
    for (const auto& [x, y] : pts) {
      s.x.push_back(x);
      s.y.push_back(y);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// The case as the sweep's --set leave it, and the runs, each of whose case must load before
// anything runs.
struct SweepPlan {
  io::Config base;
  std::vector<SweepRow> rows;
  std::vector<std::string> resolved;  // each run's case.toml
};

// Throws io::CaseError or std::invalid_argument for a case or options that do not make a sweep.
SweepPlan plan_sweep(const SweepOptions& o) {
  if (!fs::exists(o.case_file))
    throw io::CaseError(fmt::format("{}: no such case file", o.case_file.string()));
  SweepPlan plan{io::Config::load(o.case_file, cases::case_schema(), o.overrides), {}, {}};
  const io::Config& base = plan.base;
  SweepCaseInfo info;
  info.scheme = base.get_string("scheme.name");
  info.spacing = scene_facts(base).spacing;
  info.extent = base.get_array("domain.hi")[0] - base.get_array("domain.lo")[0];
  info.cfl = base.get_float("time.cfl");
  info.viscous = base.get_float("time.viscous");
  info.sound = base.get_float("time.sound");
  info.body_force = base.get_float("time.body_force");
  info.dt = base.get_float("time.dt");
  const auto points = expand_sweep(o, info);
  if (info.dt > 0 && o.dt_factors.empty() && (!o.spacings.empty() || !o.resolutions.empty()))
    warn(fmt::format(
        "the case's fixed time.dt = {} is kept at every spacing (--dt-factors 1 takes each run's "
        "step from its stability limits)",
        sweep_number(info.dt)));
  for (const auto& p : points) {
    SweepRow r;
    r.point = p;
    const auto cfg = io::Config::load(o.case_file, cases::case_schema(), p.overrides);
    plan.resolved.push_back(cfg.to_toml());
    const auto f = scene_facts(cfg);
    r.particles = f.particles;
    r.end_time = f.end_time;
    plan.rows.push_back(std::move(r));
  }
  return plan;
}

// Whether the run in `dir` finished earlier with the same case (with --resume).
bool finished_earlier(const SweepOptions& o, const fs::path& dir, const std::string& resolved) {
  return o.resume && fs::exists(dir / "summary.csv") && fs::exists(dir / "case.toml") &&
         io::read_text(dir / "case.toml") == resolved;
}

// One run of the sweep through the ordinary run loop, quiet and without rendering; its exit
// status.
int run_point(const SweepOptions& o, const SweepRow& r, const fs::path& dir) {
  for (const char* f : {"summary.csv", "diagnostics.csv", "blowup_particles.csv", "checkpoint.h5"})
    fs::remove(dir / f);  // a stale file of an earlier sweep must not pass for this run's
  RunOptions ro;
  ro.case_file = o.case_file;
  ro.out_dir = dir;
  ro.overwrite = true;  // the point's folder is the sweep's own: a re-run replaces it
  ro.overrides = r.point.overrides;
  ro.quiet = true;
  ro.render = false;
  return run(ro);
}

// The line of a finished run.
void print_finished(const SweepRow& r, std::size_t done, std::size_t runs, double wall) {
  std::string figs;
  for (const auto& k : default_sweep_figures({r}))
    figs += fmt::format(", {} {:.4g}", k, r.figures.at(k));
  fmt::print(
      "sph sweep: [{}/{}] {}: {}{}, {} steps, {:.3g} s{}\n", done, runs, r.point.name, r.status,
      r.status == "blow-up" ? fmt::format(" at step {} (t = {:.4g})", r.blowup_step, r.blowup_time)
                            : "",
      r.steps, wall, figs);
  std::fflush(stdout);
}

// User + system CPU seconds of the process so far (all threads).
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

// Makes the runs, `jobs` at a time with `threads` OpenMP threads each, rewriting sweep.csv after
// each; true when interrupted (by the signals that the caller's InterruptHandlers catch).
bool make_runs(const SweepOptions& o, const fs::path& out, int jobs, int threads, SweepPlan& plan) {
  auto& rows = plan.rows;
  std::mutex mu;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::size_t done = 0;
  auto write_table = [&]() { io::write_text_atomic(out / "sweep.csv", sweep_csv(rows)); };
  auto worker = [&]() {
    if (jobs > 1) omp_set_num_threads(threads);  // this worker's runs only (a per-thread setting)
    for (;;) {
      const std::size_t i = next++;
      if (i >= rows.size() || stop) return;
      if (interrupt_signal() != 0) {
        stop = true;
        return;
      }
      SweepRow& r = rows[i];
      const fs::path dir = out / r.point.name;
      if (finished_earlier(o, dir, plan.resolved[i])) {
        // Finished earlier with the same case: its own wall time (summary.csv) stands.
        std::lock_guard<std::mutex> lock(mu);
        r.wall_seconds = io::read_summary(dir / "summary.csv")["wall_seconds"];
        collect(r, dir, kOk);
        ++done;
        write_table();
        if (!o.quiet)
          fmt::print("sph sweep: [{}/{}] {}: finished earlier, kept ({} s)\n", done, rows.size(),
                     r.point.name, fmt_num(r.wall_seconds, 3));
        continue;
      }
      const auto t0 = Clock::now();
      const double cpu0 = process_cpu_seconds();
      const int code = run_point(o, r, dir);
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      const double cpu = process_cpu_seconds() - cpu0;
      std::lock_guard<std::mutex> lock(mu);
      r.wall_seconds = wall;
      if (jobs == 1) r.cpu_seconds = cpu;  // with several runs at once the process time mixes them
      collect(r, dir, code);
      if (code == kInterrupted) stop = true;
      ++done;
      write_table();
      if (!o.quiet) print_finished(r, done, rows.size(), wall);
    }
  };
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  write_table();
  return stop;
}

// The charts of the runs that ended well: each figure against wall time and (with several dt
// factors) against the factor, and the stability chart; the files written.
std::vector<fs::path> sweep_charts(const SweepOptions& o, const std::vector<SweepRow>& rows,
                                   const std::vector<std::string>& figs,
                                   const std::string& case_name, const fs::path& out,
                                   render::Backend backend) {
  const bool by_factor = o.dt_factors.size() > 1;
  const bool by_resolution = o.spacings.size() + o.resolutions.size() > 1;
  std::vector<const SweepRow*> ok;
  for (const auto& r : rows)
    if (r.status == "ok") ok.push_back(&r);
  std::vector<fs::path> charts;
  // render::write_chart's log axes (ChartSpec::log_x / log_y) place the points wrongly (VTK draws
  // the raw values on the log10 scale), so the charts plot log10 (errors, wall time) and log2
  // (dt factors) on linear axes.
  auto lg10 = [](double v) {
    return v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
  };
  auto lg2_factor = [](const SweepRow& r) {
    return r.point.dt_factor ? std::log2(*r.point.dt_factor)
                             : std::numeric_limits<double>::quiet_NaN();
  };
  for (const auto& f : figs) {
    auto fy = [&](const SweepRow& r) {
      const auto it = r.figures.find(f);
      return it == r.figures.end() ? std::numeric_limits<double>::quiet_NaN() : lg10(it->second);
    };
    render::ChartSpec c;
    c.title = fmt::format("{}: {} against wall time", case_name, f);
    c.x_label = "log10(wall time / s)";
    c.y_label = fmt::format("log10({})", f);
    c.series = series_by_group(
        ok, by_factor && by_resolution, false,
        [&](const SweepRow& r) { return lg10(r.wall_seconds); }, fy);
    if (!c.series.empty()) draw(c, out / fmt::format("error_vs_wall_{}.png", f), backend, charts);
    render::ChartSpec cpu = c;
    cpu.title = fmt::format("{}: {} against CPU time", case_name, f);
    cpu.x_label = "log10(CPU time / s)";
    cpu.series = series_by_group(
        ok, by_factor && by_resolution, false,
        [&](const SweepRow& r) { return lg10(r.cpu_seconds); }, fy);
    if (!cpu.series.empty())
      draw(cpu, out / fmt::format("error_vs_cpu_{}.png", f), backend, charts);
    if (by_factor) {
      render::ChartSpec d;
      d.title = fmt::format("{}: {} of the stable runs against the dt factor", case_name, f);
      d.x_label = "log2(dt / stability limit)";
      d.y_label = fmt::format("log10({})", f);
      d.series = series_by_group(ok, false, by_resolution, lg2_factor, fy);
      if (!d.series.empty()) draw(d, out / fmt::format("error_vs_dt_{}.png", f), backend, charts);
    }
  }
  if (by_factor) {
    std::vector<const SweepRow*> all;
    for (const auto& r : rows)
      if (r.status == "ok" || r.status == "blow-up") all.push_back(&r);
    render::ChartSpec s;
    s.title = fmt::format("{}: stability (1 = ran to the end; below: blew up there)", case_name);
    s.x_label = "log2(dt / stability limit)";
    s.y_label = "fraction of time.end reached";
    s.y_range = std::make_pair(0.0, 1.1);
    s.legend_position = "bottom-left";
    s.series = series_by_group(all, false, by_resolution, lg2_factor, [](const SweepRow& r) {
      return r.status == "ok" ? 1.0 : r.time_reached / r.end_time;
    });
    // Runs that ended without a blow-up but with errors above 1 (sweep_row_stable).
    std::vector<const SweepRow*> diverged;
    for (const auto* r : all)
      if (r->status == "ok" && !sweep_row_stable(*r)) diverged.push_back(r);
    if (!diverged.empty()) {
      render::Series d;
      d.label = "ran to the end but diverged (error > 1)";
      d.style = render::Series::Style::Points;
      d.color_index = 3;
      for (const auto* r : diverged) {
        d.x.push_back(lg2_factor(*r));
        d.y.push_back(1.0);
      }
      s.series.push_back(std::move(d));
    }
    if (!s.series.empty()) draw(s, out / "stability.png", backend, charts);
  }
  return charts;
}

// sweep.md and the same tables on stdout.
void write_tables(const SweepOptions& o, const std::vector<SweepRow>& rows,
                  const std::vector<std::string>& figs, const std::string& case_name,
                  const fs::path& out, const std::vector<fs::path>& charts) {
  const bool by_factor = o.dt_factors.size() > 1;
  const bool by_resolution = o.spacings.size() + o.resolutions.size() > 1;
  std::string md = fmt::format("# Sweep of `{}` ({})\n\n", case_name, o.case_file.string());
  md += result_table(rows, figs, true);
  const std::string txt = result_table(rows, figs, false);
  std::string stab_md, stab_txt;
  if (by_factor) {
    const std::string fig = figs.empty() ? std::string() : figs.front();
    stab_md = stability_table(rows, o.dt_factors, fig, by_resolution, true);
    stab_txt = stability_table(rows, o.dt_factors, fig, by_resolution, false);
    md += "\n## Stability against the time-step factor\n\n" + stab_md;
  }
  io::write_text_atomic(out / "sweep.md", md);
  fmt::print("\n{}", txt);
  if (by_factor)
    fmt::print("\nstability (dt factor = multiple of the stability limits):\n{}", stab_txt);
  fmt::print("\nsph sweep: written {}, {}", (out / "sweep.csv").string(),
             (out / "sweep.md").string());
  for (const auto& c : charts) fmt::print(", {}", c.filename().string());
  fmt::print("\n");
  std::fflush(stdout);
}

}  // namespace

int sweep(const SweepOptions& o) {
  std::optional<SweepPlan> plan;
  try {
    plan = plan_sweep(o);
  } catch (const io::CaseError& e) {
    error(e.what());
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    error(e.what());
    return kBadInput;
  }
  const std::string case_name = plan->base.get_string("case.name");
  const fs::path out = o.out_dir ? *o.out_dir : fs::path("output") / "sweep" / case_name;
  try {
    io::ensure_writable_dir(out);
  } catch (const io::IoError& e) {
    error(e.what());
    return kBadInput;
  }
  const std::size_t runs = plan->rows.size();
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(runs)));
  const int cores = omp_get_num_procs();
  const int threads =
      jobs > 1 ? sweep_threads_per_run(jobs, omp_get_max_threads(), cores) : omp_get_max_threads();
  fmt::print("sph sweep: case '{}', {} runs ({} at a time, {} thread{} each) -> {}\n", case_name,
             runs, jobs, threads, threads == 1 ? "" : "s", out.string());
  if (jobs > cores)
    warn(fmt::format("--jobs {} is more than the {} cores: the runs share them, one thread each",
                     jobs, cores));
  std::fflush(stdout);
  // SIGINT / SIGTERM stop the run in progress (it keeps its output and checkpoint) and the sweep.
  InterruptHandlers interrupt_guard;
  const bool stop = make_runs(o, out, jobs, threads, *plan);

  const auto& rows = plan->rows;
  const std::vector<std::string> figs = o.figures.empty() ? default_sweep_figures(rows) : o.figures;
  const auto backend = plan->base.get_string("render.backend") == "egl" ? render::Backend::EGL
                                                                        : render::Backend::OSMesa;
  const std::vector<fs::path> charts =
      o.charts ? sweep_charts(o, rows, figs, case_name, out, backend) : std::vector<fs::path>{};
  write_tables(o, rows, figs, case_name, out, charts);
  return stop ? kInterrupted : kOk;
}

}  // namespace sph::app
