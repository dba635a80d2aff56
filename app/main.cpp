// sph: SPH computation of incompressible viscous flows (Pozorski & Wawrenczuk 2002).
#include "run.hpp"

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App cli{"sph: SPH computation of incompressible viscous flows, rendered as it runs"};
  cli.require_subcommand(1);
  sph::app::RunOptions opt;
  std::string out;

  auto* run = cli.add_subcommand("run", "Run a case file: .vtu/.pvd, diagnostics.csv, frames, charts");
  run->add_option("case", opt.case_file, "Case file (TOML)")->required();
  run->add_option("--out", out, "Output folder (default: output/<case name>/)");
  run->add_option("--set", opt.overrides, "Override a case key: --set fluid.viscosity=0.01 (repeatable)")
      ->take_all();
  run->add_flag("--quiet,-q", opt.quiet, "Print only warnings, errors and the final summary");
  bool no_render = false;
  run->add_flag("--no-render", no_render, "Write no PNG frames or charts");

  auto* chk = cli.add_subcommand("check", "Validate a case file and report stability limits and neighbours");
  chk->add_option("case", opt.case_file, "Case file (TOML)")->required();
  chk->add_option("--set", opt.overrides, "Override a case key (repeatable)")->take_all();

  auto* docs = cli.add_subcommand("docs", "Print the case-file format (Markdown, generated from the schema)");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : sph::app::kBadInput;
  }
  if (!out.empty()) opt.out_dir = out;
  opt.render = !no_render;
  if (*run) return sph::app::run(opt);
  if (*chk) return sph::app::check(opt);
  if (*docs) {
    std::cout << sph::app::case_format_markdown();
    return 0;
  }
  return sph::app::kBadInput;
}
