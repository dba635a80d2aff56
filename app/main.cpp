// sph: SPH computation of incompressible viscous flows (Pozorski & Wawrenczuk 2002).
#include "paper.hpp"
#include "render_command.hpp"
#include "run.hpp"
#include "sweep.hpp"

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App cli{"sph: SPH computation of incompressible viscous flows, rendered as it runs"};
  cli.require_subcommand(1);
  sph::app::RunOptions opt;
  std::string out;

  auto* run =
      cli.add_subcommand("run", "Run a case file: .vtu/.pvd, diagnostics.csv, frames, charts");
  run->add_option("case", opt.case_file, "Case file (TOML)")->required();
  run->add_option("--out", out, "Output folder (default: output/<case name>/)");
  run->add_option("--set", opt.overrides,
                  "Override a case key: --set fluid.viscosity=0.01 (repeatable)")
      ->take_all();
  run->add_flag("--quiet,-q", opt.quiet, "Print only warnings, errors and the final summary");
  std::string restart;
  run->add_option("--restart", restart,
                  "Continue the run saved in this checkpoint (checkpoint.h5)");
  bool no_render = false;
  run->add_flag("--no-render", no_render, "Write no PNG frames or charts");

  auto* chk = cli.add_subcommand("check",
                                 "Validate a case file and report stability limits and neighbours");
  chk->add_option("case", opt.case_file, "Case file (TOML)")->required();
  chk->add_option("--set", opt.overrides, "Override a case key (repeatable)")->take_all();

  sph::app::RenderCommandOptions ropt;
  auto* rnd =
      cli.add_subcommand("render", "Re-render the saved .vtu output of a run as PNG frames (2-D)");
  rnd->add_option("out_dir", ropt.out_dir,
                  "A run's output folder (case.toml, particles.pvd, *.vtu)")
      ->required();
  std::string frames_dir;
  rnd->add_option("--out", frames_dir, "Folder for the frames (default: OUT_DIR/frames)");
  rnd->add_option("--every", ropt.every, "Render every Nth saved output (the last one always)")
      ->check(CLI::PositiveNumber);
  std::string color_by, backend;
  rnd->add_option("--color-by", color_by, "Particle colouring")
      ->check(CLI::IsMember({"speed", "pressure", "density", "phase"}));
  int stream_function = 0, glyphs = 0, streamlines = 0;  // +1 --x, -1 --no-x, 0 as saved
  rnd->add_flag("--stream-function,!--no-stream-function", stream_function,
                "Draw (or not) stream-function contours at Ghia's levels");
  rnd->add_flag("--glyphs,!--no-glyphs", glyphs, "Draw (or not) velocity arrows");
  rnd->add_flag("--streamlines,!--no-streamlines", streamlines, "Draw (or not) streamlines");
  int width = 0, height = 0;
  rnd->add_option("--width", width, "Frame width in pixels")->check(CLI::Range(64, 8192));
  rnd->add_option("--height", height, "Frame height in pixels")->check(CLI::Range(64, 8192));
  rnd->add_option("--backend", backend, "Off-screen OpenGL context")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  rnd->add_option("--set", ropt.overrides, "Override a render.* key of the saved case (repeatable)")
      ->take_all();
  rnd->add_flag("--quiet,-q", ropt.quiet, "Print only errors and the final summary");

  auto* docs = cli.add_subcommand(
      "docs", "Print the case-file format (Markdown, generated from the schema)");

  sph::app::SweepOptions sw;
  std::string sw_schemes, sw_spacings, sw_resolutions, sw_factors, sw_out;
  auto* swp = cli.add_subcommand(
      "sweep", "Run a case over schemes, resolutions and time steps: sweep.csv and charts");
  swp->add_option("case", sw.case_file, "Case file (TOML)")->required();
  swp->add_option("--schemes", sw_schemes,
                  "Comma-separated schemes: wcsph,projection,projection-density (default: the "
                  "case's)");
  swp->add_option("--spacings", sw_spacings, "Comma-separated particle spacings");
  swp->add_option("--resolutions", sw_resolutions,
                  "Comma-separated particle counts along x (spacing = domain width / N)")
      ->excludes(swp->get_option("--spacings"));
  swp->add_option("--dt-factors", sw_factors,
                  "Comma-separated multiples of the stability limit (each time.* coefficient "
                  "scaled, time.dt = 0); default: the case's time step");
  swp->add_option("--set", sw.overrides, "Override a case key in every run (repeatable)")
      ->take_all();
  swp->add_option("--out", sw_out, "Output folder (default: output/sweep/<case name>/)");
  swp->add_option("--jobs,-j", sw.jobs, "Runs at the same time (wall times then share the cores)")
      ->check(CLI::PositiveNumber);
  swp->add_option("--figure", sw.figures,
                  "Figure of merit of summary.csv to chart (repeatable; default: the scene's "
                  "errors)");
  bool sw_no_charts = false;
  swp->add_flag("--no-charts", sw_no_charts, "Write the tables only");
  swp->add_flag("--quiet,-q", sw.quiet, "No line per finished run");
  swp->add_flag("--resume", sw.resume,
                "Keep the runs of an earlier sweep into the same folder that finished with the "
                "same case (their own wall time is kept)");

  sph::app::PaperOptions pap;
  std::string pap_out, pap_cases, pap_only, pap_skip;
  auto* ppr = cli.add_subcommand(
      "paper", "Regenerate the paper's figures 2 to 8 (fig2.png ... and report.md)");
  ppr->add_option("--out", pap_out, "Output folder (default: output/paper)");
  ppr->add_flag("--quick", pap.quick, "Coarse resolutions and short runs (a few minutes)");
  ppr->add_option("--only", pap_only, "Comma-separated figures to make: fig2,...,fig8");
  ppr->add_option("--skip", pap_skip, "Comma-separated figures or runs to leave out: re1000, fig8");
  ppr->add_option("--re1000-resolution", pap.re1000_resolution,
                  "Particles across the Re = 1000 cavity (default: the case's 240)")
      ->check(CLI::PositiveNumber);
  ppr->add_option("--cases", pap_cases, "Folder of the case files (default: ./cases)");
  ppr->add_flag("--rerun", pap.rerun, "Run again where a finished run of the same case exists");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : sph::app::kBadInput;
  }
  if (!out.empty()) opt.out_dir = out;
  if (!restart.empty()) opt.restart = restart;
  opt.render = !no_render;
  if (*run) return sph::app::run(opt);
  if (*chk) return sph::app::check(opt);
  if (*rnd) {
    if (!frames_dir.empty()) ropt.frames_dir = frames_dir;
    auto flag = [&](const char* key, int v) {
      if (v != 0) ropt.overrides.push_back(fmt::format("{}={}", key, v > 0 ? "true" : "false"));
    };
    flag("render.stream_function", stream_function);
    flag("render.glyphs", glyphs);
    flag("render.streamlines", streamlines);
    if (!color_by.empty()) ropt.overrides.push_back("render.color_by=" + color_by);
    if (!backend.empty()) ropt.overrides.push_back("render.backend=" + backend);
    if (width > 0) ropt.overrides.push_back(fmt::format("render.width={}", width));
    if (height > 0) ropt.overrides.push_back(fmt::format("render.height={}", height));
    return sph::app::render_output(ropt);
  }
  if (*swp) {
    try {
      if (!sw_schemes.empty()) sw.schemes = sph::app::parse_scheme_list(sw_schemes, "--schemes");
      if (!sw_spacings.empty())
        sw.spacings = sph::app::parse_number_list(sw_spacings, "--spacings");
      if (!sw_resolutions.empty())
        sw.resolutions = sph::app::parse_count_list(sw_resolutions, "--resolutions");
      if (!sw_factors.empty())
        sw.dt_factors = sph::app::parse_number_list(sw_factors, "--dt-factors");
    } catch (const std::invalid_argument& e) {
      sph::app::error(std::string("sweep ") + e.what());
      return sph::app::kBadInput;
    }
    if (!sw_out.empty()) sw.out_dir = sw_out;
    sw.charts = !sw_no_charts;
    return sph::app::sweep(sw);
  }
  if (*ppr) {
    try {
      if (!pap_only.empty()) pap.only = sph::app::parse_list(pap_only, "--only");
      if (!pap_skip.empty()) pap.skip = sph::app::parse_list(pap_skip, "--skip");
    } catch (const std::invalid_argument& e) {
      sph::app::error(std::string("paper ") + e.what());
      return sph::app::kBadInput;
    }
    if (!pap_out.empty()) pap.out = pap_out;
    if (!pap_cases.empty()) pap.cases_dir = pap_cases;
    return sph::app::paper(pap);
  }
  if (*docs) {
    std::cout << sph::app::case_format_markdown();
    return 0;
  }
  return sph::app::kBadInput;
}
