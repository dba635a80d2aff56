// `sph sweep`: one scene over schemes, resolutions and time steps; a table (sweep.csv) of the
// scene's errors against wall time and particle-steps, and charts of error against wall time and
// of stability against the time-step factor.
//
// The pure parts (list parsing, expansion into runs, the CSV table) are inline here so that the
// unit tests can use them without the run loop.
#pragma once

#include "io/output.hpp"
#include "sim/scheme.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph::io {
class Config;
}

namespace sph::app {

struct SweepOptions {
  std::filesystem::path case_file;
  std::vector<std::string> schemes;    // empty: the case's scheme
  std::vector<double> spacings;        // particles.spacing values; empty: the case's
  std::vector<long> resolutions;       // particles along the first axis (spacing = extent / N)
  std::vector<double> dt_factors;      // multiples of the stability limit; empty: case's step
  std::vector<std::string> overrides;  // --set key=value, applied to every run
  // --vary key=v1,v2,...: each key's values, one run per combination (innermost, in order given).
  std::vector<std::pair<std::string, std::vector<std::string>>> vary;
  std::optional<std::filesystem::path> out_dir;  // default output/sweep/<case name>/
  std::vector<std::string> figures;  // figures of merit to chart (default: the scene's errors)
  int jobs = 1;                      // runs at the same time (threads)
  bool charts = true;
  bool quiet = false;   // no per-run progress lines
  bool resume = false;  // keep the runs that already finished with the same resolved case
};

// What the expansion needs to know about the case (from its resolved configuration).
struct SweepCaseInfo {
  std::string scheme;  // scheme.name
  double spacing = 0;  // the initial particle spacing (particles.spacing or from the count)
  double extent = 1;   // domain size along the first axis
  double cfl = 0.25, viscous = 0.125, sound = 0.25, body_force = 0.25;  // time.* coefficients
  double dt = 0;  // time.dt (0: from the limits)
};

// One run of a sweep.
struct SweepPoint {
  std::string scheme;
  double spacing = 0;
  long resolution = 0;              // round(extent / spacing)
  std::optional<double> dt_factor;  // none: the case's own time step
  // The --vary values of this run (key, value), in the order of the --vary options.
  std::vector<std::pair<std::string, std::string>> varied;
  std::string name;                    // sub-folder, e.g. "wcsph_n40_dt2"
  std::vector<std::string> overrides;  // the --set list of this run (the sweep's own last)
};

// One row of sweep.csv.
struct SweepRow {
  SweepPoint point;
  long particles = 0;
  double dt = std::numeric_limits<double>::quiet_NaN();  // largest step taken (diagnostics.csv)
  long steps = 0;
  double particle_steps = 0;
  double wall_seconds = std::numeric_limits<double>::quiet_NaN();
  // CPU seconds of the run (user + system, all its threads), measured when the sweep makes one
  // run at a time (--jobs 1); on a loaded machine the fair measure of cost.
  double cpu_seconds = std::numeric_limits<double>::quiet_NaN();
  std::string status = "not-run";  // ok | blow-up | error | interrupted | not-run
  int exit_code = -1;
  double end_time = std::numeric_limits<double>::quiet_NaN();
  double time_reached = std::numeric_limits<double>::quiet_NaN();
  long blowup_step = -1;  // last row of diagnostics.csv of a blown-up run
  double blowup_time = std::numeric_limits<double>::quiet_NaN();
  std::map<std::string, double> figures;  // the scene's figures of merit from summary.csv
};

// Stable: the run ended without a blow-up ("ok") and every error figure of its summary (a key
// holding "error": errors against the reference in units of its scale, u_max or the lid speed) is
// finite and at most 1. A run can stay clear of the blow-up checks and still diverge: its steps
// shrink with the CFL limit as the speeds grow, and it ends with errors far above 100 %.
inline bool sweep_row_stable(const SweepRow& r) {
  if (r.status != "ok") return false;
  for (const auto& [k, v] : r.figures)
    if (k.find("error") != std::string::npos && !(std::isfinite(v) && v <= 1.0)) return false;
  return true;
}

inline const std::vector<std::string>& sweep_schemes() {
  static const std::vector<std::string> s = names_of(kSchemeNames);
  return s;
}

namespace sweep_detail {
inline std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}
}  // namespace sweep_detail

// "a, b,c" -> {"a", "b", "c"}. Throws std::invalid_argument naming the option on an empty item.
inline std::vector<std::string> parse_list(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    item = sweep_detail::trim(item);
    if (item.empty())
      throw std::invalid_argument(option + ": empty item in the list '" + text + "'");
    out.push_back(item);
  }
  if (out.empty()) throw std::invalid_argument(option + ": empty list");
  if (sweep_detail::trim(text).back() == ',')
    throw std::invalid_argument(option + ": empty item in the list '" + text + "'");
  return out;
}

// A comma-separated list of positive finite numbers; duplicates refused.
inline std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  for (const auto& item : parse_list(text, option)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0')
      throw std::invalid_argument(option + ": '" + item + "' is not a number");
    if (!std::isfinite(v) || !(v > 0))
      throw std::invalid_argument(option + ": '" + item + "' must be a positive number");
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw std::invalid_argument(option + ": '" + item + "' is given twice");
    out.push_back(v);
  }
  return out;
}

// A comma-separated list of positive integers (particle counts along the first axis).
inline std::vector<long> parse_count_list(const std::string& text, const std::string& option) {
  std::vector<long> out;
  for (const auto& item : parse_list(text, option)) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (end == item.c_str() || *end != '\0' || v <= 0)
      throw std::invalid_argument(option + ": '" + item + "' is not a positive integer");
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw std::invalid_argument(option + ": '" + item + "' is given twice");
    out.push_back(v);
  }
  return out;
}

inline std::vector<std::string> parse_scheme_list(const std::string& text,
                                                  const std::string& option) {
  auto out = parse_list(text, option);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& known = sweep_schemes();
    if (std::find(known.begin(), known.end(), out[i]) == known.end())
      throw std::invalid_argument(option + ": unknown scheme '" + out[i] +
                                  "' (wcsph, projection, projection-density)");
    if (std::find(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(i), out[i]) !=
        out.begin() + static_cast<std::ptrdiff_t>(i))
      throw std::invalid_argument(option + ": '" + out[i] + "' is given twice");
  }
  return out;
}

// One --vary option "key=v1,v2,...": the case key and its values (each a TOML value as --set takes
// it). Throws std::invalid_argument naming the option on a missing key, an empty or repeated value.
inline std::pair<std::string, std::vector<std::string>> parse_vary(const std::string& text) {
  const auto eq = text.find('=');
  const std::string key = sweep_detail::trim(eq == std::string::npos ? "" : text.substr(0, eq));
  if (key.empty())
    throw std::invalid_argument("--vary: '" + text + "' is not KEY=VALUE1,VALUE2,...");
  auto values = parse_list(text.substr(eq + 1), "--vary " + key);
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::find(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values[i]) !=
        values.begin() + static_cast<std::ptrdiff_t>(i))
      throw std::invalid_argument("--vary " + key + ": '" + values[i] + "' is given twice");
  return {key, values};
}

// The part of a run's folder name for a varied key: the key's last component and the value, with
// characters other than letters, digits, '.', '-' replaced by '-' (time.integrator=midpoint ->
// "integrator-midpoint").
inline std::string vary_name(const std::string& key, const std::string& value) {
  const auto dot = key.rfind('.');
  std::string s = (dot == std::string::npos ? key : key.substr(dot + 1)) + "-" + value;
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-') ch = '-';
  return s;
}

// Every combination of the --vary values, the first option outermost; one empty combination
// without --vary. Throws std::invalid_argument for a key given twice.
inline std::vector<std::vector<std::pair<std::string, std::string>>> vary_combinations(
    const std::vector<std::pair<std::string, std::vector<std::string>>>& vary) {
  std::vector<std::vector<std::pair<std::string, std::string>>> out{{}};
  std::set<std::string> keys;
  for (const auto& [key, values] : vary) {
    if (!keys.insert(key).second) throw std::invalid_argument("--vary " + key + ": given twice");
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& combination : out)
      for (const auto& v : values) {
        next.push_back(combination);
        next.back().emplace_back(key, v);
      }
    out = std::move(next);
  }
  return out;
}

// A number as a TOML value and a folder-name part: the shortest form that reads back the same.
inline std::string sweep_number(double v) { return io::format_csv_number(v); }

// Every combination scheme x spacing x dt factor, in that nesting order. A dt factor f makes the
// run choose its step from the stability limits (time.dt = 0) with every limit coefficient
// (time.cfl, time.viscous, time.sound, time.body_force) multiplied by f: f = 1 is the solver's
// recommended step, f = 2 twice the binding limit. Without dt factors the case's own time step
// (fixed time.dt or the limits) is kept.
inline std::vector<SweepPoint> expand_sweep(const SweepOptions& o, const SweepCaseInfo& c) {
  if (!o.spacings.empty() && !o.resolutions.empty())
    throw std::invalid_argument("give --spacings or --resolutions, not both");
  std::vector<std::string> schemes =
      o.schemes.empty() ? std::vector<std::string>{c.scheme} : o.schemes;
  std::vector<double> spacings;
  for (double s : o.spacings) spacings.push_back(s);
  for (long n : o.resolutions) spacings.push_back(c.extent / static_cast<double>(n));
  const bool spacing_given = !spacings.empty();
  if (!spacing_given) spacings.push_back(c.spacing);
  std::vector<std::optional<double>> factors;
  for (double f : o.dt_factors) factors.emplace_back(f);
  if (factors.empty()) factors.emplace_back(std::nullopt);

  const auto combinations = vary_combinations(o.vary);

  std::vector<SweepPoint> out;
  std::set<std::string> names;
  for (const auto& scheme : schemes)
    for (double dx : spacings)
      for (const auto& f : factors)
        for (const auto& varied : combinations) {
          SweepPoint p;
          p.scheme = scheme;
          p.spacing = dx;
          p.resolution = std::lround(c.extent / dx);
          p.dt_factor = f;
          p.varied = varied;
          const bool whole = std::abs(c.extent / dx - static_cast<double>(p.resolution)) <
                             1e-6 * static_cast<double>(std::max(1L, p.resolution));
          p.name = scheme + "_" +
                   (whole ? "n" + std::to_string(p.resolution) : "dx" + sweep_number(dx)) + "_" +
                   (f ? "dt" + sweep_number(*f) : std::string("dtcase"));
          for (const auto& [key, value] : varied) p.name += "_" + vary_name(key, value);
          if (!names.insert(p.name).second)
            throw std::invalid_argument("two runs of the sweep would share the folder '" + p.name +
                                        "' (spacings too close?)");
          // The sweep writes no particle files unless asked to (--set output.vtu=true wins).
          p.overrides.push_back("output.vtu=false");
          for (const auto& s : o.overrides) p.overrides.push_back(s);
          p.overrides.push_back("scheme.name=" + scheme);
          if (spacing_given) p.overrides.push_back("particles.spacing=" + sweep_number(dx));
          if (f) {
            p.overrides.push_back("time.dt=0");
            p.overrides.push_back("time.cfl=" + sweep_number(*f * c.cfl));
            p.overrides.push_back("time.viscous=" + sweep_number(*f * c.viscous));
            p.overrides.push_back("time.sound=" + sweep_number(*f * c.sound));
            p.overrides.push_back("time.body_force=" + sweep_number(*f * c.body_force));
          }
          // The varied keys last: a --vary of a time.* coefficient wins over the dt factor's.
          for (const auto& [key, value] : varied) p.overrides.push_back(key + "=" + value);
          out.push_back(std::move(p));
        }
  return out;
}

// The fixed columns of sweep.csv, then the union of the rows' figures of merit (sorted).
inline std::vector<std::string> sweep_columns(const std::vector<SweepRow>& rows) {
  std::vector<std::string> cols{
      "run",         "scheme",      "spacing",   "resolution",     "particles",
      "dt_factor",   "dt",          "steps",     "particle_steps", "wall_seconds",
      "status",      "stable",      "exit_code", "end_time",       "time_reached",
      "blowup_step", "blowup_time", "varied",    "cpu_seconds"};
  std::set<std::string> figs;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.figures) figs.insert(k);
  cols.insert(cols.end(), figs.begin(), figs.end());
  return cols;
}

// The --vary values of a run as "key=value key=value" (empty without --vary).
inline std::string varied_text(const SweepPoint& p) {
  std::string s;
  for (const auto& [key, value] : p.varied) s += (s.empty() ? "" : " ") + key + "=" + value;
  return s;
}

// sweep.csv as text: one row per run; empty cells for what a run does not have (no figures after
// a blow-up, no dt factor when the case's step was kept).
inline std::string sweep_csv(const std::vector<SweepRow>& rows) {
  const auto cols = sweep_columns(rows);
  std::ostringstream s;
  for (std::size_t i = 0; i < cols.size(); ++i) s << (i ? "," : "") << cols[i];
  s << "\n";
  auto num = [](double v) { return std::isnan(v) ? std::string() : io::format_csv_number(v); };
  for (const auto& r : rows) {
    std::vector<std::string> cells{
        r.point.name,
        r.point.scheme,
        num(r.point.spacing),
        std::to_string(r.point.resolution),
        std::to_string(r.particles),
        r.point.dt_factor ? num(*r.point.dt_factor) : std::string(),
        num(r.dt),
        std::to_string(r.steps),
        num(r.particle_steps),
        num(r.wall_seconds),
        r.status,
        sweep_row_stable(r) ? "1" : "0",
        std::to_string(r.exit_code),
        num(r.end_time),
        num(r.time_reached),
        r.blowup_step >= 0 ? std::to_string(r.blowup_step) : std::string(),
        num(r.blowup_time),
        varied_text(r.point),
        num(r.cpu_seconds)};
    for (std::size_t i = cells.size(); i < cols.size(); ++i) {
      const auto it = r.figures.find(cols[i]);
      cells.push_back(it == r.figures.end() ? std::string() : num(it->second));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) s << (i ? "," : "") << cells[i];
    s << "\n";
  }
  return s.str();
}

// The figures charted by default: the scene's headline errors that the rows have (the cavity's
// against Ghia and against the accurate reference).
inline std::vector<std::string> default_sweep_figures(const std::vector<SweepRow>& rows) {
  std::set<std::string> have;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.figures) have.insert(k);
  std::vector<std::string> out;
  for (const char* k : {"u_rms_error", "v_rms_error", "u_rms_error_reference",
                        "v_rms_error_reference", "max_rel_error"})
    if (have.count(k)) out.push_back(k);
  if (out.empty())
    for (const auto& k : have)
      if (k.find("error") != std::string::npos) out.push_back(k);
  if (out.empty() && have.count("density_rms_final")) out.push_back("density_rms_final");
  return out;
}

// The OpenMP threads of each of `jobs` runs at the same time: the threads one run would have
// (max_threads, from OMP_NUM_THREADS or the cores) shared out so that jobs x threads <= cores,
// and at least one (more jobs than cores then share them).
inline int sweep_threads_per_run(int jobs, int max_threads, int cores) {
  return std::max(1, std::min(max_threads, cores) / std::max(1, jobs));
}

// The number of particles of the scene of a loaded case (builds the scene; throws io::CaseError as
// sph run would).
long case_particle_count(const io::Config& cfg);

// Runs the sweep; returns 0 when every run was made (blow-ups are results), kBadInput for bad
// options or a case that does not load, kInterrupted when stopped by a signal.
int sweep(const SweepOptions& options);

}  // namespace sph::app
