// The observers of `sph run` (observers.hpp), in the order the run lists them: the progress line,
// diagnostics.csv, the .vtu/.pvd series, checkpoint.h5, the frames, the scene's analysis, and the
// report (summary.csv, the closing lines, the blow-up hint).
#pragma once

#include "cli.hpp"
#include "interrupt.hpp"
#include "observers.hpp"
#include "progress.hpp"
#include "render_command.hpp"
#include "run_loop.hpp"

#include "cases/analysis.hpp"
#include "io/checkpoint.hpp"
#include "io/checkpoint_state.hpp"
#include "io/output.hpp"
#include "render/render.hpp"
#include "sim/disorder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace sph::app {

// The progress line on stdout (progress.hpp), from the state the run starts from.
template <int D>
class ProgressObserver final : public RunObserver<D> {
 public:
  explicit ProgressObserver(const RunContext<D>& ctx) : ctx_(ctx) {}
  void on_start(const Solver<D>& s) override {
    progress_.emplace(Progress::choose(ctx_.options.quiet), ctx_.scene.end_time, s.step_count(),
                      s.time());
  }
  void on_step(const Solver<D>& s, double dt) override {
    progress_->update(s.step_count(), s.time(), dt);
  }
  void on_finish(const Solver<D>&, const RunEnd&) override { progress_->finish(); }
  void on_blow_up(const Solver<D>&, const BlowUp&) override { progress_->finish(); }

 private:
  const RunContext<D>& ctx_;
  std::optional<Progress> progress_;
};

// The file (diagnostics.csv) with its header and the rows up to `step` only: a restart from that
// step keeps what the run it continues computed before it and computes the rest again.
std::filesystem::path keep_rows_up_to(const std::filesystem::path& file, long step);

// diagnostics.csv: a row every output.diagnostics_every steps, at the start of a fresh run, at the
// end and after a blow-up (the state the failed step started from). A restart appends only the
// states it computed, from its first one on without the earlier run's rows after its checkpoint.
template <int D>
class DiagnosticsObserver final : public RunObserver<D> {
 public:
  DiagnosticsObserver(const RunContext<D>& ctx, const Solver<D>& s)
      : ctx_(ctx),
        every_(static_cast<long>(ctx.cfg.get_int("output.diagnostics_every"))),
        start_step_(s.step_count()) {}
  void on_start(const Solver<D>& s) override {
    if (!ctx_.restarted) row(s);
  }
  void on_step(const Solver<D>& s, double) override {
    if (s.step_count() % every_ == 0) row(s);
  }
  void on_finish(const Solver<D>& s, const RunEnd&) override {
    if (s.step_count() % every_ != 0 && computed(s)) row(s);
  }
  void on_blow_up(const Solver<D>& s, const BlowUp&) override {
    if (computed(s)) row(s);
  }

 private:
  void row(const Solver<D>& s) {
    // Opened at the first row, so that a restart that computes nothing leaves the file as it was.
    if (!log_) {
      const auto file = ctx_.out / "diagnostics.csv";
      log_.emplace(ctx_.restarted ? keep_rows_up_to(file, start_step_) : file,
                   std::vector<std::string>{"step", "time", "dt", "kinetic_energy", "density_rms",
                                            "divergence_rms", "wall_seconds", "mesh_density_rms",
                                            "max_speed", "disorder_rms"},
                   /*append=*/ctx_.restarted);
    }
    const auto& d = s.diagnostics();
    const double disorder = s.disorder_rms();
    log_->row({static_cast<double>(s.step_count()), s.time(), s.last_dt(), d.kinetic_energy,
               d.density_rms, s.divergence_rms(), ctx_.seconds(), s.mesh_density_rms(), d.max_speed,
               disorder});
    warn_disorder(s, disorder);
  }
  // Whether this run computed the state (a restart did not compute the one it starts from).
  bool computed(const Solver<D>& s) const {
    return !ctx_.restarted || s.step_count() != start_step_;
  }
  // Once per run, at the first row whose particle disorder exceeds that of the run's first row
  // (a scene may start disordered on purpose) by kDisorderWarning.
  void warn_disorder(const Solver<D>& s, double disorder) {
    if (!disorder_start_) disorder_start_ = disorder;
    if (disorder_warned_ || !(disorder > *disorder_start_ + kDisorderWarning)) return;
    disorder_warned_ = true;
    warn(fmt::format(
        "the particles cluster or open holes: disorder rms {:.3g} (at the start {:.3g}) "
        "since t = {:.6g} (step {}); see the .vtu array 'disorder', or try "
        "scheme.shifting = \"fickian\"",
        disorder, *disorder_start_, s.time(), s.step_count()));
  }
  const RunContext<D>& ctx_;
  long every_;
  long start_step_;
  std::optional<io::CsvLog> log_;
  std::optional<double> disorder_start_;
  bool disorder_warned_ = false;
};

// The .vtu files that out/particles.pvd lists after `time`, removed: a restart from `time`
// computes those states again (or states off its steps), once it has computed its first step.
void remove_vtus_after(const std::filesystem::path& out, double time);
// The same for the frames (out/frames/frame_<step>.png) after `step`.
void remove_frames_after(const std::filesystem::path& out, long step);

// particles_<step>.vtu at every output instant, listed in particles.pvd (output.vtu = false: none);
// a restart keeps the entries of the .pvd up to its time and, after its first step, removes the
// later files.
template <int D>
class SeriesObserver final : public RunObserver<D> {
 public:
  SeriesObserver(const RunContext<D>& ctx, const Solver<D>& s)
      : ctx_(ctx),
        vtu_(ctx.cfg.get_bool("output.vtu")),
        pvd_(ctx.out / "particles.pvd"),
        start_time_(s.time()),
        superseded_(ctx.restarted) {
    if (ctx.restarted) pvd_.keep_existing_up_to(s.time());
  }
  void on_step(const Solver<D>&, double) override {
    if (superseded_) remove_vtus_after(ctx_.out, start_time_);
    superseded_ = false;
  }
  void on_output(const Solver<D>& s) override {
    if (!vtu_) return;
    const std::string name = fmt::format("particles_{:06d}.vtu", s.step_count());
    io::write_vtu<D>(ctx_.out / name, s.view());
    pvd_.add(s.time(), name);
  }

 private:
  const RunContext<D>& ctx_;
  bool vtu_;
  io::PvdSeries pvd_;
  double start_time_;
  bool superseded_;  // a restart's later files, not yet removed
};

// checkpoint.h5 every output.checkpoint_every steps and at the end (also of an interrupted run).
// A run whose last step was shortened only to land on time.end saves at the end the state before
// that step, the last of its natural step sequence, so that a restart with a later time.end takes
// the steps a run straight to it takes, bit for bit.
template <int D>
class CheckpointObserver final : public RunObserver<D> {
 public:
  explicit CheckpointObserver(const RunContext<D>& ctx)
      : ctx_(ctx), every_(static_cast<long>(ctx.cfg.get_int("output.checkpoint_every"))) {}
  void on_step(const Solver<D>& s, double) override {
    if (every_ > 0 && s.step_count() % every_ == 0) io::write_checkpoint(file(), of(s));
  }
  void on_end_step(const Solver<D>& s) override {
    before_end_step_ = of(s);
    end_step_ = s.step_count() + 1;
  }
  void on_finish(const Solver<D>& s, const RunEnd&) override {
    io::write_checkpoint(
        file(), before_end_step_ && s.step_count() == end_step_ ? *before_end_step_ : of(s));
  }

 private:
  std::filesystem::path file() const { return ctx_.out / "checkpoint.h5"; }
  io::Checkpoint of(const Solver<D>& s) const {
    return io::to_checkpoint(s.state(), ctx_.cfg.get_string("case.name"), ctx_.cfg.to_toml());
  }
  const RunContext<D>& ctx_;
  long every_;
  std::optional<io::Checkpoint> before_end_step_;  // the state before the shortened last step
  long end_step_ = -1;                             // the step count after it
};

// frames/frame_<step>.png (2-D, unless --no-render): every render.every steps and render.interval
// of time from the start of a fresh run, and at the end (render.final) unless interrupted.
template <int D>
class FrameObserver final : public RunObserver<D> {
 public:
  explicit FrameObserver(const RunContext<D>& ctx)
      : ctx_(ctx),
        schedule_{ctx.cfg.get_float("render.interval"),
                  static_cast<long>(ctx.cfg.get_int("render.every"))},
        wanted_(
            ctx.options.render && D == 2 &&
            (schedule_.every > 0 || schedule_.interval > 0 || ctx.cfg.get_bool("render.final"))) {}
  void on_start(const Solver<D>& s) override {
    schedule_.start(s.time());
    if (!ctx_.restarted && scheduled()) render(s);
    start_step_ = s.step_count();
  }
  void on_step(const Solver<D>& s, double dt) override {
    if (ctx_.restarted && s.step_count() == start_step_ + 1)
      remove_frames_after(ctx_.out, start_step_);
    if (schedule_.due(s.time(), s.step_count(), dt)) render(s);
  }
  void on_finish(const Solver<D>& s, const RunEnd& end) override {
    if (!end.interrupted() && (ctx_.cfg.get_bool("render.final") || scheduled())) render(s);
  }
  double render_seconds() const { return seconds_; }

 private:
  bool scheduled() const { return schedule_.every > 0 || schedule_.interval > 0; }
  void render(const Solver<D>& s) {
    if constexpr (D == 2) {
      if (!wanted_ || s.step_count() == last_step_) return;
      last_step_ = s.step_count();
      const auto t0 = std::chrono::steady_clock::now();
      if (!renderer_)
        renderer_ = std::make_unique<render::FrameRenderer>(
            frame_options_from_case(ctx_.cfg, ctx_.scene.params.h));
      std::filesystem::create_directories(ctx_.out / "frames");
      if (!s.params().bodies.empty())
        renderer_->set_solids(
            frame_solids(s.params().bodies, [&](std::size_t b) { return s.bodies().pose(b); }));
      renderer_->render(s.view(),
                        ctx_.out / "frames" / fmt::format("frame_{:06d}.png", s.step_count()));
      seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  const RunContext<D>& ctx_;
  Schedule schedule_;
  bool wanted_;
  std::unique_ptr<render::FrameRenderer> renderer_;
  long last_step_ = -1;
  long start_step_ = 0;
  double seconds_ = 0;
};

// The scene's analysis (cases/analysis.hpp): its hooks at every step and output, its comparison
// files and charts at the end of a run that was not interrupted. A restarted run's analysis sees
// the state it starts from as its first output.
template <int D>
class AnalysisObserver final : public RunObserver<D> {
 public:
  AnalysisObserver(const RunContext<D>& ctx, cases::Analysis<D>& analysis)
      : ctx_(ctx), analysis_(analysis) {}
  void on_start(const Solver<D>& s) override {
    if (ctx_.restarted) analysis_.on_output(s);
  }
  void on_step(const Solver<D>& s, double) override { analysis_.on_step(s); }
  void on_output(const Solver<D>& s) override { analysis_.on_output(s); }
  void on_finish(const Solver<D>& s, const RunEnd& end) override {
    if (end.interrupted()) return;
    result_ = analysis_.finish(s, ctx_.out);
    if (!ctx_.options.render || !ctx_.cfg.get_bool("analysis.charts")) return;
    const auto t0 = std::chrono::steady_clock::now();
    const auto backend = ctx_.cfg.get_string("render.backend") == "egl" ? render::Backend::EGL
                                                                        : render::Backend::OSMesa;
    for (const auto& [file, spec] : result_.charts) render::write_chart(spec, file, backend);
    chart_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const cases::AnalysisResult& result() const { return result_; }
  double chart_seconds() const { return chart_seconds_; }

 private:
  const RunContext<D>& ctx_;
  cases::Analysis<D>& analysis_;
  cases::AnalysisResult result_;
  double chart_seconds_ = 0;
};

// The command that continues an interrupted run: the same case, --out and --set, from its
// checkpoint.
std::string restart_command(const RunOptions& o, const std::filesystem::path& checkpoint);
// "  wall time by part (...)": the parts of the steps that took any time, largest first.
std::string time_breakdown(const StepTimings& t, double wall);
// The hint after a blow-up: what to change for the check that failed.
std::string blow_up_remedy(const BlowUp& b, Scheme scheme);

// blowup_particles.csv: id, position, velocity, density and pressure of (at most 10000 of) the
// particles that failed the check.
template <int D>
void write_offenders(const std::filesystem::path& file, const Solver<D>& s, const BlowUp& b) {
  std::vector<std::vector<double>> rows;
  const auto& ps = s.particles();
  for (std::size_t a : b.particles) {
    std::vector<double> r{static_cast<double>(ps.id[a])};
    for (int k = 0; k < D; ++k) r.push_back(ps.r[a][k]);
    for (int k = 0; k < D; ++k) r.push_back(ps.u[a][k]);
    r.push_back(ps.rho[a]);
    r.push_back(ps.p[a]);
    rows.push_back(std::move(r));
    if (rows.size() >= 10000) break;
  }
  std::vector<std::string> header{"id"};
  const char* axes[] = {"x", "y", "z"};
  for (int k = 0; k < D; ++k) header.push_back(axes[k]);
  for (int k = 0; k < D; ++k) header.push_back(std::string("u") + axes[k]);
  header.push_back("density");
  header.push_back("pressure");
  io::write_csv(file, header, rows);
}

// summary.csv and the closing lines: the stop reason, the wall time by part and the analysis'
// lines; for an interrupted run the exit status and signal in summary.csv and the command that
// continues it; after a blow-up the error, a hint and blowup_particles.csv.
template <int D>
class ReportObserver final : public RunObserver<D> {
 public:
  ReportObserver(const RunContext<D>& ctx, const FrameObserver<D>& frames,
                 const AnalysisObserver<D>& analysis)
      : ctx_(ctx), frames_(frames), analysis_(analysis) {}

  void on_finish(const Solver<D>& s, const RunEnd& end) override {
    if (end.interrupted()) {
      // No final frame, comparison or charts: the run is to be continued. The stop reason goes
      // into summary.csv as numbers, like every value there: the exit status and the signal (-1
      // for request_interrupt()).
      write_summary(s, ctx_.seconds(),
                    {{"exit_status", static_cast<double>(kInterrupted)},
                     {"stop_signal", static_cast<double>(end.interrupted_by)}});
      const auto checkpoint = ctx_.out / "checkpoint.h5";
      std::fflush(stdout);
      fmt::print(stderr,
                 "sph: interrupted by {} at step {}, t = {:.6g}; checkpoint written to {} "
                 "(continue with: {})\n",
                 interrupt_source(end.interrupted_by), s.step_count(), s.time(),
                 checkpoint.string(), restart_command(ctx_.options, checkpoint));
      return;
    }
    const double wall = ctx_.seconds();
    const auto& res = analysis_.result();
    write_summary(s, wall, res.figures);
    fmt::print("sph: {} after {} steps, t = {:.6g}, wall {:.2f} s (render {:.2f} s)\n", end.reason,
               s.step_count(), s.time(), wall, render_seconds());
    fmt::print("{}\n", time_breakdown(s.timings(), wall));
    fmt::print("particle disorder rms at the end: {:.3g}\n", s.disorder_rms());
    for (const auto& line : res.summary) fmt::print("{}\n", line);
  }

  void on_blow_up(const Solver<D>& s, const BlowUp& b) override {
    error(b.what());
    hint(fmt::format("the step failed the '{}' check; {}. The last good output is kept in {}",
                     b.check, blow_up_remedy(b, ctx_.scene.params.scheme), ctx_.out.string()));
    write_offenders(ctx_.out / "blowup_particles.csv", s, b);
  }

 private:
  double render_seconds() const { return frames_.render_seconds() + analysis_.chart_seconds(); }
  void write_summary(const Solver<D>& s, double wall,
                     const std::map<std::string, double>& figures) const {
    std::ostringstream summary;
    summary << "key,value\n";
    summary << fmt::format(
        "steps,{}\nsimulated_time,{:.17g}\nwall_seconds,{:.6g}\nrender_seconds,{:.6g}\n"
        "particles,{}\n",
        s.step_count(), s.time(), wall, render_seconds(), s.particles().size());
    summary << fmt::format("bytes_per_particle,{:.6g}\nmemory_estimate_bytes,{:.6g}\n",
                           ctx_.scene.memory.bytes_per_particle, ctx_.scene.memory.bytes);
    summary << fmt::format("wall_reflections,{}\n", s.wall_reflections());
    summary << fmt::format("poisson_cg_iterations,{}\n", s.poisson_cg_iterations());
    summary << fmt::format("disorder_rms,{:.6g}\n", s.disorder_rms());
    const auto& timing = s.timings();
    for (int part = 0; part < static_cast<int>(StepPart::Count); ++part)
      summary << fmt::format("seconds_{},{:.6g}\n", StepTimings::name(static_cast<StepPart>(part)),
                             timing.seconds[static_cast<std::size_t>(part)]);
    for (const auto& [k, v] : figures) summary << fmt::format("{},{:.17g}\n", k, v);
    io::write_text_atomic(ctx_.out / "summary.csv", summary.str());
  }
  const RunContext<D>& ctx_;
  const FrameObserver<D>& frames_;
  const AnalysisObserver<D>& analysis_;
};

}  // namespace sph::app
