#include "run_folder.hpp"

#include "cli.hpp"

#include "io/output.hpp"
#include "io/output_folder.hpp"

#include <fmt/format.h>

#include <system_error>

namespace sph::app {
namespace {

namespace fs = std::filesystem;

// Whether the run restarts from a checkpoint saved in `out` itself.
bool restarts_in_place(const fs::path& out, const RunOptions& o) {
  if (!o.restart) return false;
  const fs::path saved_in =
      o.restart->parent_path().empty() ? fs::path(".") : o.restart->parent_path();
  std::error_code ec;
  return fs::equivalent(saved_in, out, ec);
}

// "case.toml, particles.pvd and 19 more files"
std::string some_of(const std::vector<fs::path>& files) {
  std::string s = files[0].string();
  if (files.size() >= 2) s += (files.size() == 2 ? " and " : ", ") + files[1].string();
  if (files.size() > 2)
    s += fmt::format(" and {} more file{}", files.size() - 2, files.size() == 3 ? "" : "s");
  return s;
}

}  // namespace

void prepare_run_folder(const fs::path& out, const RunOptions& o, const io::Config& cfg,
                        int dimension) {
  const bool in_place = restarts_in_place(out, o);
  if (in_place && o.overwrite)
    throw CommandError(fmt::format(
        "--overwrite would remove the output that --restart {} continues: give one or the other",
        o.restart->string()));
  const auto earlier = in_place ? std::vector<fs::path>{} : io::run_outputs(out);
  if (!earlier.empty() && !o.overwrite) {
    const bool resumable = fs::exists(out / "checkpoint.h5");
    throw CommandError(fmt::format(
        "output folder '{}' holds the output of another run ({}): run with --overwrite to replace "
        "it, or with --out to write elsewhere{}",
        out.string(), some_of(earlier),
        resumable
            ? fmt::format(" (or --restart {} to continue it)", (out / "checkpoint.h5").string())
            : ""));
  }
  if (!earlier.empty()) io::remove_run_outputs(out);
  io::ensure_writable_dir(out);
  const bool frames =
      o.render && (cfg.get_int("render.every") > 0 || cfg.get_float("render.interval") > 0 ||
                   cfg.get_bool("render.final"));
  if (frames && dimension == 2) io::refuse_file_as_subfolder(out, "frames");
  if (frames && dimension != 2 && !o.quiet)
    fmt::print("sph: frames are drawn for 2-D cases only; this {}-D run writes none{}\n", dimension,
               cfg.get_bool("output.vtu") ? " (its particles are in the .vtu files)" : "");
}

}  // namespace sph::app
