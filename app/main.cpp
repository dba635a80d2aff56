// sph: SPH computation of incompressible viscous flows (Pozorski & Wawrenczuk 2002).
#include "paper.hpp"
#include "render_command.hpp"
#include "run.hpp"
#include "sim/scheme.hpp"
#include "sweep.hpp"
#include "version.hpp"

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace sph::app;

// --NAME and --no-NAME for a render.* switch, each saying what it draws and that without either the
// saved case decides (CLI11's "--x,!--no-x" help reads "--no-x{false}", as if false were the
// default).
void switches(CLI::App* cmd, const std::string& name, const std::string& key, bool& on, bool& off,
              const std::string& what) {
  cmd->add_flag("--" + name, on,
                fmt::format("Draw {} (default: as {} in the run's case.toml)", what, key));
  cmd->add_flag("--no-" + name, off, fmt::format("Draw no {}", what));
}

// Each subcommand: its options on the command line, then what it does once they are parsed.
struct RunCommand {
  CLI::App* cmd = nullptr;
  RunOptions opt;
  std::string out, restart;
  bool no_render = false;

  void add(CLI::App& cli) {
    cmd = cli.add_subcommand("run", "Run a case file: .vtu/.pvd, diagnostics.csv, frames, charts");
    cmd->add_option("case", opt.case_file, "Case file (TOML)")->required();
    cmd->add_option("--out", out, "Output folder (default: output/<case name>/)");
    cmd->add_flag("--overwrite", opt.overwrite,
                  "Replace the output of an earlier run in the folder (removes the files sph "
                  "writes, no others); without it such a folder is refused");
    cmd->add_option("--set", opt.overrides,
                    "Override a case key: --set fluid.viscosity=0.01 (repeatable)")
        ->take_all();
    cmd->add_flag("--quiet,-q", opt.quiet, "Print only warnings, errors and the final summary");
    auto* restart_option = cmd->add_option(
        "--restart", restart, "Continue the run saved in this checkpoint (checkpoint.h5)");
    cmd->add_flag("--force-restart", opt.force_restart,
                  "With --restart: continue even with a case that changes the run (physics, "
                  "resolution, scheme, ...), not only its end, output or pictures")
        ->needs(restart_option);
    cmd->add_flag("--no-render", no_render, "Write no PNG frames or charts");
  }
  int execute() {
    if (!out.empty()) opt.out_dir = out;
    if (!restart.empty()) opt.restart = restart;
    opt.render = !no_render;
    return run(opt);
  }
};

struct CheckCommand {
  CLI::App* cmd = nullptr;
  RunOptions opt;

  void add(CLI::App& cli) {
    cmd = cli.add_subcommand("check",
                             "Validate a case file and report stability limits and neighbours");
    cmd->add_option("case", opt.case_file, "Case file (TOML)")->required();
    cmd->add_option("--set", opt.overrides, "Override a case key (repeatable)")->take_all();
  }
  int execute() { return check(opt); }
};

struct RenderCommand {
  CLI::App* cmd = nullptr;
  RenderCommandOptions opt;
  std::string frames_dir, color_by, backend;
  // --x and --no-x of the render.* switches; neither: as the run's case.toml says.
  bool stream_function = false, no_stream_function = false, glyphs = false, no_glyphs = false,
       streamlines = false, no_streamlines = false;
  int width = 0, height = 0;

  void add(CLI::App& cli) {
    cmd = cli.add_subcommand("render",
                             "Re-render the saved .vtu output of a run as PNG frames (2-D)");
    cmd->add_option("out_dir", opt.out_dir,
                    "A run's output folder (case.toml, particles.pvd, *.vtu)")
        ->required();
    cmd->add_option("--out", frames_dir,
                    "Folder for the frames (default: OUT_DIR/rendered, beside the run's own "
                    "OUT_DIR/frames); its earlier frame_*.png are replaced");
    cmd->add_option("--every", opt.every, "Render every Nth saved output (the last one always)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--color-by", color_by, "Particle colouring")
        ->check(CLI::IsMember({"speed", "pressure", "density", "vorticity", "phase", "disorder"}));
    switches(cmd, "stream-function", "render.stream_function", stream_function, no_stream_function,
             "stream-function contours at Ghia's levels");
    switches(cmd, "glyphs", "render.glyphs", glyphs, no_glyphs, "velocity arrows");
    switches(cmd, "streamlines", "render.streamlines", streamlines, no_streamlines, "streamlines");
    cmd->add_option("--width", width, "Frame width in pixels")->check(CLI::Range(64, 8192));
    cmd->add_option("--height", height, "Frame height in pixels")->check(CLI::Range(64, 8192));
    cmd->add_option("--backend", backend, "Off-screen OpenGL context")
        ->check(CLI::IsMember({"osmesa", "egl"}));
    cmd->add_option("--set", opt.overrides,
                    "Override a render.* key of the saved case (repeatable)")
        ->take_all();
    cmd->add_flag("--quiet,-q", opt.quiet, "Print only errors and the final summary");
  }
  int execute() {
    if (!frames_dir.empty()) opt.frames_dir = frames_dir;
    bool both = false;
    auto flag = [&](const char* key, bool on, bool off) {
      both = both || (on && off);
      if (on || off) opt.overrides.push_back(fmt::format("{}={}", key, on ? "true" : "false"));
    };
    flag("render.stream_function", stream_function, no_stream_function);
    flag("render.glyphs", glyphs, no_glyphs);
    flag("render.streamlines", streamlines, no_streamlines);
    if (both) {
      sph::app::error("sph render: a switch and its --no- form given together");
      return kBadInput;
    }
    if (!color_by.empty()) opt.overrides.push_back("render.color_by=" + color_by);
    if (!backend.empty()) opt.overrides.push_back("render.backend=" + backend);
    if (width > 0) opt.overrides.push_back(fmt::format("render.width={}", width));
    if (height > 0) opt.overrides.push_back(fmt::format("render.height={}", height));
    return render_output(opt);
  }
};

struct SweepCommand {
  CLI::App* cmd = nullptr;
  SweepOptions opt;
  std::string schemes, spacings, resolutions, factors, out;
  std::vector<std::string> vary;
  bool no_charts = false;

  void add(CLI::App& cli) {
    cmd = cli.add_subcommand(
        "sweep", "Run a case over schemes, resolutions and time steps: sweep.csv and charts");
    cmd->add_option("case", opt.case_file, "Case file (TOML)")->required();
    cmd->add_option("--schemes", schemes,
                    "Comma-separated schemes: wcsph,projection,projection-density (default: the "
                    "case's)");
    cmd->add_option("--spacings", spacings, "Comma-separated particle spacings");
    cmd->add_option("--resolutions", resolutions,
                    "Comma-separated particle counts along x (spacing = domain width / N)")
        ->excludes(cmd->get_option("--spacings"));
    cmd->add_option("--dt-factors", factors,
                    "Comma-separated multiples of the stability limit (each time.* coefficient "
                    "scaled, time.dt = 0); default: the case's time step");
    cmd->add_option("--set", opt.overrides, "Override a case key in every run (repeatable)")
        ->take_all();
    cmd->add_option("--vary", vary,
                    "KEY=V1,V2,...: one run per value of a case key (repeatable: every "
                    "combination), e.g. --vary time.integrator=euler,midpoint")
        ->take_all();
    cmd->add_option("--out", out, "Output folder (default: output/sweep/<case name>/)");
    cmd->add_option("--jobs,-j", opt.jobs,
                    "Runs at the same time (wall times then share the cores)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--figure", opt.figures,
                    "Figure of merit of summary.csv to chart (repeatable; default: the scene's "
                    "errors)");
    cmd->add_flag("--no-charts", no_charts, "Write the tables only");
    cmd->add_flag("--quiet,-q", opt.quiet, "No line per finished run");
    cmd->add_flag("--resume", opt.resume,
                  "Keep the runs of an earlier sweep into the same folder that finished with the "
                  "same case (their own wall time is kept)");
  }
  int execute() {
    try {
      if (!schemes.empty()) opt.schemes = parse_scheme_list(schemes, "--schemes");
      if (!spacings.empty()) opt.spacings = parse_number_list(spacings, "--spacings");
      if (!resolutions.empty()) opt.resolutions = parse_count_list(resolutions, "--resolutions");
      if (!factors.empty()) opt.dt_factors = parse_number_list(factors, "--dt-factors");
      for (const auto& v : vary) opt.vary.push_back(parse_vary(v));
    } catch (const std::invalid_argument& e) {
      sph::app::error(std::string("sweep ") + e.what());
      return kBadInput;
    }
    if (!out.empty()) opt.out_dir = out;
    opt.charts = !no_charts;
    return sweep(opt);
  }
};

struct PaperCommand {
  CLI::App* cmd = nullptr;
  PaperOptions opt;
  std::string out, cases, only, skip;

  void add(CLI::App& cli) {
    cmd = cli.add_subcommand("paper",
                             "Regenerate the paper's figures 2 to 8 (fig2.png ... and report.md)");
    cmd->add_option("--out", out, "Output folder (default: output/paper)");
    cmd->add_flag("--quick", opt.quick, "Coarse resolutions and short runs (a few minutes)");
    cmd->add_option("--only", only, "Comma-separated figures to make: fig2,...,fig8");
    cmd->add_option("--skip", skip, "Comma-separated figures or runs to leave out: re1000, fig8");
    cmd->add_option("--re1000-resolution", opt.re1000_resolution,
                    "Particles across the Re = 1000 cavity (default: the case's 240)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--cases", cases, "Folder of the case files (default: ./cases)");
    cmd->add_flag("--rerun", opt.rerun, "Run again where a finished run of the same case exists");
    cmd->add_option("--shifting", opt.shifting,
                    "Particle regulariser of every run (scheme.shifting; default none: the "
                    "paper's method as published)")
        ->check(CLI::IsMember(sph::names_of(sph::kShiftingNames)));
  }
  int execute() {
    try {
      if (!only.empty()) opt.only = parse_list(only, "--only");
      if (!skip.empty()) opt.skip = parse_list(skip, "--skip");
    } catch (const std::invalid_argument& e) {
      sph::app::error(std::string("paper ") + e.what());
      return kBadInput;
    }
    if (!out.empty()) opt.out = out;
    if (!cases.empty()) opt.cases_dir = cases;
    return paper(opt);
  }
};

// An unknown option: CLI11's message with the nearest option of the subcommand given (or of sph
// itself) as a "did you mean"; CLI11's own message when nothing is near. Exit kBadInput.
int unknown_argument(CLI::App& cli, const CLI::ExtrasError& e) {
  const auto parsed = cli.get_subcommands();
  const CLI::App* app = parsed.empty() ? &cli : parsed.back();
  std::vector<std::string> names;
  for (const CLI::Option* o : app->get_options()) {
    for (const auto& n : o->get_lnames()) names.push_back("--" + n);
    for (const auto& n : o->get_snames()) names.push_back("-" + n);
  }
  const std::string what = e.what();
  std::istringstream words(
      what.substr(what.find(": ") == std::string::npos ? what.size() : what.find(": ") + 2));
  std::string word, near;
  while (near.empty() && words >> word)
    if (word.starts_with("-")) near = sph::app::nearest_name(word.substr(0, word.find('=')), names);
  if (near.empty()) return cli.exit(e) == 0 ? 0 : kBadInput;
  const std::string command = app == &cli ? "sph" : "sph " + app->get_name();
  sph::app::error(
      fmt::format("{}: {} (did you mean '{}'?); see {} --help", command, what, near, command));
  return kBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"sph: SPH computation of incompressible viscous flows, rendered as it runs"};
  cli.require_subcommand(1);
  std::string version = version_text();
  cli.set_version_flag("--version", version.substr(0, version.find_last_not_of('\n') + 1),
                       "Print the version and the build's compiler, VTK and SuiteSparse, and exit");
  RunCommand run;
  CheckCommand chk;
  RenderCommand rnd;
  run.add(cli);
  chk.add(cli);
  rnd.add(cli);
  auto* docs = cli.add_subcommand(
      "docs", "Print the case-file format (Markdown, generated from the schema)");
  SweepCommand swp;
  PaperCommand ppr;
  swp.add(cli);
  ppr.add(cli);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ExtrasError& e) {
    return unknown_argument(cli, e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() != 0 && cli.get_subcommands().empty() && argc > 1 &&
        std::string(argv[1]).starts_with("-"))
      return unknown_argument(cli, CLI::ExtrasError({argv[1]}));
    const int code = cli.exit(e);
    return code == 0 ? 0 : kBadInput;
  }
  if (*run.cmd) return run.execute();
  if (*chk.cmd) return chk.execute();
  if (*rnd.cmd) return rnd.execute();
  if (*swp.cmd) return swp.execute();
  if (*ppr.cmd) return ppr.execute();
  if (*docs) {
    std::cout << case_format_markdown();
    return 0;
  }
  return kBadInput;
}
