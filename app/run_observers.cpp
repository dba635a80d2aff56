#include "run_observers.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <utility>
#include <vector>

namespace sph::app {
namespace {

// A word of a command line, quoted for a POSIX shell when it needs it.
std::string shell_word(const std::string& w) {
  const bool plain = !w.empty() && w.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMN"
                                       "OPQRSTUVWXYZ0123456789_@%+=:,./-") == std::string::npos;
  if (plain) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string restart_command(const RunOptions& o, const std::filesystem::path& checkpoint) {
  std::string c = "sph run " + shell_word(o.case_file.string());
  if (o.out_dir) c += " --out " + shell_word(o.out_dir->string());
  for (const auto& s : o.overrides) c += " --set " + shell_word(s);
  return c + " --restart " + shell_word(checkpoint.string());
}

std::string time_breakdown(const StepTimings& t, double wall) {
  std::vector<std::pair<double, const char*>> parts;
  for (int p = 0; p < static_cast<int>(StepPart::Count); ++p)
    if (t.seconds[static_cast<std::size_t>(p)] > 0)
      parts.emplace_back(t.seconds[static_cast<std::size_t>(p)],
                         StepTimings::name(static_cast<StepPart>(p)));
  std::sort(parts.begin(), parts.end(), std::greater<>());
  std::string out =
      fmt::format("  wall time by part ({:.1f} of {:.1f} s in the steps):", t.total(), wall);
  for (std::size_t i = 0; i < parts.size(); ++i)
    out += fmt::format("{} {} {:.0f} %", i ? "," : "", parts[i].second,
                       wall > 0 ? 100.0 * parts[i].first / wall : 0.0);
  return out;
}

std::string blow_up_remedy(const BlowUp& b, Scheme scheme) {
  if (b.check != "density-collapse")
    return "reduce time.dt (or time.cfl / time.viscous / time.sound) below the binding limit, "
           "or refine the spacing";
  if (scheme == Scheme::ProjectionDensity)
    return "the density correction (3.12) did not hold the particle distribution: take a smaller "
           "time step (time.dt, or time.cfl / time.viscous), check the initial particle layout "
           "(sph check), or raise stability.max_density_rms to go on";
  return "without the density correction (3.12) the particle density drifts: use "
         "scheme.name = projection-density (or raise stability.max_density_rms to go on)";
}

std::filesystem::path keep_rows_up_to(const std::filesystem::path& file, long step) {
  const std::string text = io::read_text(file);
  std::istringstream in(text);
  std::string line, kept;
  for (bool header = true; std::getline(in, line); header = false)
    if (header || std::strtol(line.c_str(), nullptr, 10) <= step) kept += line + '\n';
  if (kept != text) io::write_text_atomic(file, kept);
  return file;
}

void remove_vtus_after(const std::filesystem::path& out, double time) {
  for (const auto& [t, file] : io::read_pvd(out / "particles.pvd"))
    if (!std::filesystem::path(file).has_parent_path() && t > time * (1 + 1e-12) + 1e-300)
      std::filesystem::remove(out / file);
}

void remove_frames_after(const std::filesystem::path& out, long step) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(out / "frames")) return;
  std::vector<fs::path> later;
  for (const auto& e : fs::directory_iterator(out / "frames")) {
    const std::string name = e.path().filename().string();
    long n = 0;
    if (std::sscanf(name.c_str(), "frame_%ld.png", &n) == 1 &&
        name == fmt::format("frame_{:06d}.png", n) && n > step)
      later.push_back(e.path());
  }
  for (const auto& f : later) fs::remove(f);
}

}  // namespace sph::app
