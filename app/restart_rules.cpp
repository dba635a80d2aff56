#include "restart_rules.hpp"

#include "cli.hpp"

#include "cases/schema.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace sph::app {
namespace {

// The keys a restart may change, each group with why it keeps the run the same run: the state
// saved and the steps still to come are those of the saved case. A name ending in '.' covers its
// section. Every other key (the physics, the resolution, the scheme, the boundaries, the time-step
// settings, the seeds, the scene's analysis, and any key added later) changes the run and is
// refused unless --force-restart.
constexpr const char* kSameRunKeys[] = {
    // When the run stops: the steps before the stop are the same (a run that stopped at time.end
    // saved the state before a step shortened only to land there, so an extension continues its
    // step sequence).
    "time.end",
    "time.max_steps",
    "time.steady_tolerance",
    // What is written, how often and where: no step depends on it but for output.interval, whose
    // instants the steps land on, which moves an instant in time but changes no equation.
    "output.",
    // How the frames and charts look.
    "render.",
    "analysis.charts",
    // The checks that stop an unstable run: they read the state and never change a step.
    "stability.",
    // Words.
    "case.description",
};

std::string quoted(const std::string& s) { return fmt::format("\"{}\"", s); }

// The value of `path` in `cfg` as the resolved case writes it, or "(not set)".
std::string value_text(const io::Config& cfg, const io::KeySpec& spec, const std::string& path) {
  if (!cfg.has(path)) return "(not set)";
  switch (spec.type) {
    case io::ValueType::Bool:
      return cfg.get_bool(path) ? "true" : "false";
    case io::ValueType::Int:
      return fmt::format("{}", cfg.get_int(path));
    case io::ValueType::Float:
      return fmt::format("{}", cfg.get_float(path));
    case io::ValueType::String:
      return quoted(cfg.get_string(path));
    case io::ValueType::FloatArray:
      return fmt::format("[{}]", fmt::join(cfg.get_array(path), ", "));
    case io::ValueType::StringArray: {
      std::vector<std::string> q;
      for (const auto& s : cfg.get_strings(path)) q.push_back(quoted(s));
      return fmt::format("[{}]", fmt::join(q, ", "));
    }
  }
  return "";
}

// The paths a key of the schema stands for: itself, or a free-form table's names on either side.
std::vector<std::string> paths_of(const io::KeySpec& spec, const io::Config& a,
                                  const io::Config& b) {
  if (!spec.path.ends_with(".*")) return {spec.path};
  const std::string table = spec.path.substr(0, spec.path.size() - 2);
  auto paths = a.keys_of(table);
  for (const auto& p : b.keys_of(table))
    if (std::find(paths.begin(), paths.end(), p) == paths.end()) paths.push_back(p);
  std::sort(paths.begin(), paths.end());
  return paths;
}

std::vector<CaseChange> only(const std::vector<CaseChange>& changes, bool same_run) {
  std::vector<CaseChange> out;
  std::copy_if(changes.begin(), changes.end(), std::back_inserter(out),
               [&](const CaseChange& c) { return c.same_run == same_run; });
  return out;
}

}  // namespace

bool keeps_the_run(const std::string& key) {
  return std::any_of(std::begin(kSameRunKeys), std::end(kSameRunKeys), [&](std::string_view k) {
    return k.ends_with('.') ? key.starts_with(k) : key == k;
  });
}

std::vector<CaseChange> case_changes(const io::Config& saved, const io::Config& current) {
  std::vector<CaseChange> out;
  for (const auto& spec : cases::case_schema().keys())
    for (const auto& path : paths_of(spec, saved, current)) {
      auto before = value_text(saved, spec, path), after = value_text(current, spec, path);
      if (before != after)
        out.push_back({path, std::move(before), std::move(after), keeps_the_run(path)});
    }
  return out;
}

std::string describe_changes(const std::vector<CaseChange>& changes) {
  std::string s;
  for (const auto& c : changes)
    s += fmt::format("{}{} {} -> {}", s.empty() ? "" : ", ", c.key, c.saved, c.current);
  return s;
}

std::vector<CaseChange> check_restart_case(const io::Config& cfg, const io::Checkpoint& checkpoint,
                                           const RunOptions& opt) {
  const std::string file = opt.restart->string();
  std::vector<CaseChange> changes;
  try {
    const auto saved =
        io::Config::parse(checkpoint.case_text, "the case saved in " + file, cases::case_schema());
    changes = case_changes(saved, cfg);
  } catch (const io::CaseError& e) {
    // A checkpoint of another version whose case this schema does not read.
    if (!opt.force_restart)
      throw io::CaseError(fmt::format(
          "checkpoint '{}': its saved case cannot be compared with the current one ({}); add "
          "--force-restart to continue the saved state with the current case",
          file, e.what()));
    warn(
        fmt::format("checkpoint '{}': its saved case cannot be read ({}); continuing with the "
                    "current case (--force-restart)",
                    file, e.what()));
    return {};
  }
  const auto changing = only(changes, false), same = only(changes, true);
  if (!changing.empty() && !opt.force_restart)
    throw io::CaseError(fmt::format(
        "checkpoint '{}': the case differs from the one saved there in keys that change the run: "
        "{}; set them back, or add --force-restart to continue the saved state with the current "
        "case",
        file, describe_changes(changing)));
  if (!changing.empty())
    warn(
        fmt::format("checkpoint '{}': continuing with the current case, which changes the run "
                    "(--force-restart): {}",
                    file, describe_changes(changing)));
  return same;
}

void refuse_nothing_to_run(const io::Checkpoint& checkpoint, const RunOptions& opt, double end_time,
                           long max_steps) {
  // The run loop's own test of the end (run_loop.hpp).
  if (checkpoint.time >= end_time * (1 - 1e-12))
    throw io::CaseError(fmt::format(
        "{}: the checkpoint is at t = {:.6g}, at or past time.end = {:g}: nothing to run; raise "
        "time.end",
        opt.restart->string(), checkpoint.time, end_time));
  if (max_steps > 0 && checkpoint.step >= max_steps)
    throw io::CaseError(fmt::format(
        "{}: the checkpoint is at step {}, at or past time.max_steps = {}: nothing to run; raise "
        "time.max_steps",
        opt.restart->string(), checkpoint.step, max_steps));
}

}  // namespace sph::app
