// What `sph run --restart` accepts: the case saved in the checkpoint against the current one, key
// by key (the changes that keep the run the same run pass, the others need --force-restart), and a
// checkpoint that has nothing left to run.
#pragma once

#include "run_options.hpp"

#include "io/checkpoint.hpp"
#include "io/config.hpp"

#include <string>
#include <vector>

namespace sph::app {

// A key whose value differs between the saved case and the current one ("(not set)" for a key
// that has no value on one side).
struct CaseChange {
  std::string key;
  std::string saved;
  std::string current;
  bool same_run = false;  // the change keeps the run the same run (keeps_the_run)
};

// Whether a change of `key` keeps the run the same run (the table in restart_rules.cpp).
bool keeps_the_run(const std::string& key);

// The keys whose values differ between two resolved cases of the same schema, in schema order.
std::vector<CaseChange> case_changes(const io::Config& saved, const io::Config& current);

// "time.end 0.2 -> 0.4, fluid.viscosity 0.01 -> 0.02".
std::string describe_changes(const std::vector<CaseChange>& changes);

// Compares the case saved in `checkpoint` (read from opt.restart) with `cfg` and returns the
// changes that keep the run the same run; the others throw io::CaseError naming them and
// --force-restart, or with opt.force_restart give a warning naming them. A saved case that this
// version cannot read counts as such a change.
std::vector<CaseChange> check_restart_case(const io::Config& cfg, const io::Checkpoint& checkpoint,
                                           const RunOptions& opt);

// Throws io::CaseError when the checkpoint's time is at or past `end_time` (or its step at or past
// `max_steps`, when > 0): the restart would compute nothing.
void refuse_nothing_to_run(const io::Checkpoint& checkpoint, const RunOptions& opt, double end_time,
                           long max_steps);

}  // namespace sph::app
