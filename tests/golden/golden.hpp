// Golden references (in the manner of LAMMPS' unittest/force-styles): a small case run for a few
// steps, its particle states written to a plain-text reference file, and a comparison of a fresh
// run against that file field by field with the file's own tolerance. The format and the rule for
// regenerating are in tests/golden/README.md.
#pragma once

#include "cases/scene.hpp"
#include "cases/schema.hpp"
#include "io/config.hpp"
#include "sim/solver.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph::golden {

// Thrown for a malformed reference file or a run that cannot be compared with its reference
// (different particle ids or counts): an error, never a pass.
class GoldenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One recorded state: the particles after step `step`, one row per particle ordered by id, and the
// accelerations evaluated at that state.
struct Block {
  std::string name;  // "start" or "end"
  long step = 0;
  double time = 0.0;
  std::vector<std::int64_t> ids;          // ascending
  std::vector<std::vector<double>> rows;  // per id: the values of the columns after "id"
};

struct Reference {
  std::string case_file;  // relative to tests/golden/
  int dimension = 0;
  long steps = 0;            // N: the "end" block is the state after step N
  double tolerance = 1e-12;  // see the header written by format()
  std::vector<Block> blocks;
};

// The fields of a row in column order, with their number of components.
struct Field {
  std::string name;
  int components;
  bool vector;  // columns <name>.x, <name>.y, <name>.z
};

inline std::vector<Field> fields(int dimension) {
  return {{"phase", 1, false}, {"m", 1, false}, {"r", dimension, true},  {"u", dimension, true},
          {"rho", 1, false},   {"p", 1, false}, {"acc", dimension, true}};
}

inline std::vector<std::string> column_names(int dimension) {
  static const char* axis = "xyz";
  std::vector<std::string> names;
  for (const auto& f : fields(dimension))
    for (int k = 0; k < f.components; ++k)
      names.push_back(f.vector ? f.name + "." + axis[k] : f.name);
  return names;
}

// %.17g: every double reads back to the same bits.
inline std::string format_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The shortest decimal that reads back to the same bits (for the tolerance, 1e-12 not
// 9.9999999999999998e-13).
inline std::string format_shortest(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// --- Running a case ---------------------------------------------------------------------------

// The row of particle a of the solver's state, with the given accelerations row.
template <int D>
std::vector<double> particle_row(const Particles<D>& ps, std::size_t a, const Vec<D>& acc) {
  std::vector<double> row{static_cast<double>(ps.phase[a]), ps.m[a]};
  for (int k = 0; k < D; ++k) row.push_back(ps.r[a][k]);
  for (int k = 0; k < D; ++k) row.push_back(ps.u[a][k]);
  row.push_back(ps.rho[a]);
  row.push_back(ps.p[a]);
  for (int k = 0; k < D; ++k) row.push_back(acc[k]);
  return row;
}

// A block from the state `ps` after step `step` and the accelerations of the next step's force
// evaluation, which is at that state (Solver::accelerations() after the next step). The next step
// must not renumber the particles before its force evaluation (the scene's reorder_every), so that
// acc[i] belongs to ps.id[i].
template <int D>
Block make_block(const std::string& name, long step, double time, const Particles<D>& ps,
                 const std::vector<Vec<D>>& acc) {
  if (acc.size() != ps.size())
    throw GoldenError("block " + name + ": " + std::to_string(acc.size()) + " accelerations for " +
                      std::to_string(ps.size()) + " particles");
  std::vector<std::size_t> order(ps.size());
  for (std::size_t a = 0; a < order.size(); ++a) order[a] = a;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return ps.id[a] < ps.id[b]; });
  Block blk{name, step, time, {}, {}};
  for (auto a : order) {
    if (!blk.ids.empty() && blk.ids.back() == ps.id[a])
      throw GoldenError("block " + name + ": duplicate particle id " + std::to_string(ps.id[a]));
    blk.ids.push_back(ps.id[a]);
    blk.rows.push_back(particle_row<D>(ps, a, acc[a]));
  }
  return blk;
}

// Runs the case N + 1 steps with the public API and records the state after step 1 ("start") and
// after step N ("end"), each with the accelerations evaluated at it: those of the step after.
template <int D>
std::vector<Block> run_blocks(const io::Config& cfg, long steps) {
  if (steps < 1) throw GoldenError("steps must be at least 1");
  auto scene = cases::build_scene<D>(cfg);
  const int reorder = scene.params.reorder_every;
  Solver<D> solver(scene.params, scene.particles);
  std::vector<Block> blocks;
  Particles<D> start, end;
  double start_time = 0.0, end_time = 0.0;
  for (long k = 1; k <= steps + 1; ++k) {
    solver.step();
    if (k == 1 || k == steps) {
      // The accelerations of step k + 1 belong to the state after step k unless step k + 1
      // starts by renumbering the particles (Solver::step: step_count % reorder_every == 0).
      if (reorder > 0 && k % reorder == 0)
        throw GoldenError("step " + std::to_string(k + 1) +
                          " renumbers the particles before its force evaluation: choose another "
                          "number of steps");
      if (k == 1) start = solver.particles(), start_time = solver.time();
      if (k == steps) end = solver.particles(), end_time = solver.time();
    }
    if (k == 2)
      blocks.push_back(make_block<D>("start", 1, start_time, start, solver.accelerations()));
    if (k == steps + 1)
      blocks.push_back(make_block<D>("end", steps, end_time, end, solver.accelerations()));
  }
  return blocks;
}

inline io::Config load_case(const std::filesystem::path& file) {
  return io::Config::load(file, cases::case_schema());
}

inline int case_dimension(const io::Config& cfg) {
  return static_cast<int>(cfg.get_int("case.dimension"));
}

inline std::vector<Block> run_case(const io::Config& cfg, long steps) {
  switch (case_dimension(cfg)) {
    case 1:
      return run_blocks<1>(cfg, steps);
    case 2:
      return run_blocks<2>(cfg, steps);
    case 3:
      return run_blocks<3>(cfg, steps);
  }
  throw GoldenError("case.dimension out of range");
}

// --- The reference file ----------------------------------------------------------------------

inline std::string format_reference(const Reference& ref) {
  std::ostringstream o;
  o << "# sph golden reference, written by SPH_GOLDEN_REGENERATE=1 sph_golden_tests\n"
       "# (tests/golden/README.md says when regenerating is legitimate).\n"
       "# The case is run N + 1 steps with sph::Solver from its scene. Block \"start\" is the "
       "state\n"
       "# after step 1, block \"end\" the state after step N (= steps); each holds, per particle,\n"
       "# particles() after that step and the accelerations evaluated at that state, i.e.\n"
       "# accelerations() after the following step (steps 2 and N + 1). Rows are ordered by id.\n"
       "# Per block and field f (phase, m, r, u, rho, p, acc; a vector's components together) the\n"
       "# run matches when  max_a,k |f_a,k - f_ref_a,k| <= tolerance * max_b,k |f_ref_b,k|  over "
       "the\n"
       "# rows a, b and components k, and the time when |t - t_ref| <= tolerance * |t_ref|. The "
       "ids\n"
       "# (hence the particle count) of each block must be the same exactly.\n";
  o << "case " << ref.case_file << "\n";
  o << "dimension " << ref.dimension << "\n";
  o << "steps " << ref.steps << "\n";
  o << "tolerance " << format_shortest(ref.tolerance) << "\n";
  for (const auto& b : ref.blocks) {
    o << "block " << b.name << " step " << b.step << " time " << format_double(b.time) << " rows "
      << b.ids.size() << "\n";
    o << "columns id";
    for (const auto& c : column_names(ref.dimension)) o << " " << c;
    o << "\n";
    for (std::size_t i = 0; i < b.ids.size(); ++i) {
      o << b.ids[i];
      for (double v : b.rows[i]) o << " " << format_double(v);
      o << "\n";
    }
  }
  return o.str();
}

namespace detail {

inline double parse_double(const std::string& s, const std::string& where) {
  const char* begin = s.c_str();
  char* stop = nullptr;
  const double v = std::strtod(begin, &stop);
  if (s.empty() || *stop != '\0') throw GoldenError(where + ": not a number: '" + s + "'");
  return v;
}

inline long parse_long(const std::string& s, const std::string& where) {
  const char* begin = s.c_str();
  char* stop = nullptr;
  const long long v = std::strtoll(begin, &stop, 10);
  if (s.empty() || *stop != '\0') throw GoldenError(where + ": not an integer: '" + s + "'");
  return static_cast<long>(v);
}

inline std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string t; in >> t;) w.push_back(t);
  return w;
}

}  // namespace detail

// Parses a reference file's text; throws GoldenError (naming `origin` and the line) for anything
// malformed: a missing header key, unknown keys, wrong columns, a row count that does not match
// the block's rows, ids not strictly ascending, a row of the wrong length, a non-number.
inline Reference parse_reference(const std::string& text, const std::string& origin) {
  using detail::words;
  Reference ref;
  bool have_case = false, have_dim = false, have_steps = false, have_tol = false;
  std::size_t expected_rows = 0;
  bool in_block = false, have_columns = false;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  auto where = [&] { return origin + ":" + std::to_string(lineno); };
  auto close_block = [&] {
    if (!in_block) return;
    const auto& b = ref.blocks.back();
    if (b.ids.size() != expected_rows)
      throw GoldenError(where() + ": block " + b.name + " has " + std::to_string(b.ids.size()) +
                        " rows, its header says " + std::to_string(expected_rows));
  };
  while (std::getline(in, line)) {
    ++lineno;
    const auto w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    if (w[0] == "block") {
      close_block();
      if (!(have_case && have_dim && have_steps && have_tol))
        throw GoldenError(where() +
                          ": block before the header (case, dimension, steps, tolerance)");
      if (w.size() != 8 || w[2] != "step" || w[4] != "time" || w[6] != "rows")
        throw GoldenError(where() + ": expected 'block NAME step K time T rows N'");
      Block b;
      b.name = w[1];
      b.step = detail::parse_long(w[3], where());
      b.time = detail::parse_double(w[5], where());
      const long n = detail::parse_long(w[7], where());
      if (n < 0) throw GoldenError(where() + ": negative row count");
      expected_rows = static_cast<std::size_t>(n);
      ref.blocks.push_back(std::move(b));
      in_block = true;
      have_columns = false;
    } else if (w[0] == "columns") {
      if (!in_block || have_columns) throw GoldenError(where() + ": misplaced 'columns' line");
      auto expected = column_names(ref.dimension);
      expected.insert(expected.begin(), "id");
      if (std::vector<std::string>(w.begin() + 1, w.end()) != expected)
        throw GoldenError(where() + ": columns differ from those of a " +
                          std::to_string(ref.dimension) + "-D reference");
      have_columns = true;
    } else if (in_block) {
      if (!have_columns) throw GoldenError(where() + ": row before the 'columns' line");
      auto& b = ref.blocks.back();
      const std::size_t ncol = column_names(ref.dimension).size();
      if (w.size() != ncol + 1)
        throw GoldenError(where() + ": row has " + std::to_string(w.size()) + " values, expected " +
                          std::to_string(ncol + 1));
      const std::int64_t id = detail::parse_long(w[0], where());
      if (!b.ids.empty() && id <= b.ids.back())
        throw GoldenError(where() + ": id " + w[0] +
                          " not above the previous row's (duplicate or "
                          "out of order)");
      std::vector<double> row;
      for (std::size_t c = 1; c < w.size(); ++c) row.push_back(detail::parse_double(w[c], where()));
      b.ids.push_back(id);
      b.rows.push_back(std::move(row));
    } else if (w.size() == 2 && w[0] == "case" && !have_case) {
      ref.case_file = w[1];
      have_case = true;
    } else if (w.size() == 2 && w[0] == "dimension" && !have_dim) {
      ref.dimension = static_cast<int>(detail::parse_long(w[1], where()));
      if (ref.dimension < 1 || ref.dimension > 3) throw GoldenError(where() + ": bad dimension");
      have_dim = true;
    } else if (w.size() == 2 && w[0] == "steps" && !have_steps) {
      ref.steps = detail::parse_long(w[1], where());
      have_steps = true;
    } else if (w.size() == 2 && w[0] == "tolerance" && !have_tol) {
      ref.tolerance = detail::parse_double(w[1], where());
      if (!(ref.tolerance >= 0)) throw GoldenError(where() + ": bad tolerance");
      have_tol = true;
    } else {
      throw GoldenError(where() + ": unexpected line '" + line + "'");
    }
  }
  close_block();
  if (ref.blocks.size() != 2 || ref.blocks[0].name != "start" || ref.blocks[1].name != "end")
    throw GoldenError(origin + ": expected the blocks 'start' and 'end'");
  return ref;
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw GoldenError("cannot read " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline Reference load_reference(const std::filesystem::path& file) {
  return parse_reference(read_text(file), file.string());
}

// --- The comparison ---------------------------------------------------------------------------

struct FieldResult {
  std::string block, field;
  double max_deviation = 0.0;  // max |x - x_ref|
  double scale = 0.0;          // max |x_ref| (the tolerance's unit)
  bool exact = true;           // every value identical to the bit
  bool ok = true;              // max_deviation <= tolerance * scale
};

struct Comparison {
  double tolerance = 0.0;
  std::vector<FieldResult> fields;
  std::vector<std::string> errors;  // ids or blocks that do not correspond: not comparable

  bool passed() const {
    return errors.empty() && !fields.empty() &&
           std::all_of(fields.begin(), fields.end(), [](const auto& f) { return f.ok; });
  }
  bool exact() const {
    return passed() &&
           std::all_of(fields.begin(), fields.end(), [](const auto& f) { return f.exact; });
  }
  std::string report() const {
    std::ostringstream o;
    for (const auto& e : errors) o << "  error: " << e << "\n";
    for (const auto& f : fields) {
      o << "  " << f.block << " " << f.field << ": max |dev| " << format_double(f.max_deviation)
        << " (limit " << format_shortest(tolerance * f.scale) << ")"
        << (f.exact ? " bit-exact" : "") << (f.ok ? "" : "  MISMATCH") << "\n";
    }
    o << "  result: "
      << (exact()    ? "bit-exact"
          : passed() ? "within tolerance, not bit-exact"
                     : "FAILED")
      << "\n";
    return o.str();
  }
};

namespace detail {

inline void account(FieldResult& f, double x, double ref) {
  f.scale = std::max(f.scale, std::abs(ref));
  const double dev = std::abs(x - ref);
  if (std::isnan(dev) || (!std::isnan(f.max_deviation) && dev > f.max_deviation))
    f.max_deviation = dev;  // a NaN deviation sticks
  if (std::bit_cast<std::uint64_t>(x) != std::bit_cast<std::uint64_t>(ref)) f.exact = false;
}

inline void finish(FieldResult& f, double tolerance) {
  f.ok = f.max_deviation <= tolerance * f.scale;  // false for NaN
}

}  // namespace detail

// Compares the blocks of a run with those of the reference, field by field (see
// format_reference's header for the rule).
inline Comparison compare(const Reference& ref, const std::vector<Block>& run) {
  Comparison cmp;
  cmp.tolerance = ref.tolerance;
  if (run.size() != ref.blocks.size()) {
    cmp.errors.push_back("the run has " + std::to_string(run.size()) + " blocks, the reference " +
                         std::to_string(ref.blocks.size()));
    return cmp;
  }
  const auto flds = fields(ref.dimension);
  for (std::size_t bi = 0; bi < run.size(); ++bi) {
    const Block& r = ref.blocks[bi];
    const Block& x = run[bi];
    if (x.name != r.name || x.step != r.step) {
      cmp.errors.push_back("block " + std::to_string(bi) + " is " + x.name + " at step " +
                           std::to_string(x.step) + ", the reference's " + r.name + " at step " +
                           std::to_string(r.step));
      continue;
    }
    if (x.ids != r.ids) {
      const std::set<std::int64_t> have(x.ids.begin(), x.ids.end()),
          want(r.ids.begin(), r.ids.end());
      std::string msg = "block " + r.name + ": " + std::to_string(x.ids.size()) +
                        " particles, the reference " + std::to_string(r.ids.size());
      for (auto id : want)
        if (!have.count(id)) {
          msg += "; id " + std::to_string(id) + " missing";
          break;
        }
      for (auto id : have)
        if (!want.count(id)) {
          msg += "; id " + std::to_string(id) + " not in the reference";
          break;
        }
      cmp.errors.push_back(msg);
      continue;
    }
    FieldResult t{r.name, "time"};
    detail::account(t, x.time, r.time);
    detail::finish(t, ref.tolerance);
    cmp.fields.push_back(t);
    std::size_t col = 0;
    for (const auto& fd : flds) {
      FieldResult f{r.name, fd.name};
      for (std::size_t i = 0; i < r.rows.size(); ++i)
        for (int k = 0; k < fd.components; ++k) {
          const std::size_t c = col + static_cast<std::size_t>(k);
          if (c >= x.rows[i].size() || c >= r.rows[i].size())
            throw GoldenError("row of id " + std::to_string(r.ids[i]) + " too short");
          detail::account(f, x.rows[i][c], r.rows[i][c]);
        }
      detail::finish(f, ref.tolerance);
      cmp.fields.push_back(f);
      col += static_cast<std::size_t>(fd.components);
    }
  }
  return cmp;
}

// --- The files --------------------------------------------------------------------------------

// The stems of the files with extension `ext` in `dir` (sorted); none if dir does not exist.
inline std::vector<std::string> stems(const std::filesystem::path& dir, const std::string& ext) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The reference files of a golden directory (<dir>/<name>.ref) and its cases
// (<dir>/cases/<name>.toml).
inline std::vector<std::string> reference_names(const std::filesystem::path& dir) {
  return stems(dir, ".ref");
}
inline std::vector<std::string> case_names(const std::filesystem::path& dir) {
  return stems(dir / "cases", ".toml");
}

// What is wrong with the set of references in `dir` ("" when nothing): none at all, a case
// without its reference, a reference without its case.
inline std::string check_reference_set(const std::filesystem::path& dir) {
  const auto refs = reference_names(dir), cases = case_names(dir);
  if (refs.empty()) return "no reference files (*.ref) in " + dir.string();
  std::string why;
  for (const auto& c : cases)
    if (!std::binary_search(refs.begin(), refs.end(), c))
      why += "case cases/" + c + ".toml has no reference " + c + ".ref; ";
  for (const auto& r : refs)
    if (!std::binary_search(cases.begin(), cases.end(), r))
      why += "reference " + r + ".ref has no case cases/" + r + ".toml; ";
  return why;
}

// Runs the case of reference `name` in `dir` and compares it with the reference.
inline Comparison check(const std::filesystem::path& dir, const std::string& name) {
  const Reference ref = load_reference(dir / (name + ".ref"));
  const auto cfg = load_case(dir / ref.case_file);
  if (case_dimension(cfg) != ref.dimension)
    throw GoldenError(name + ".ref: dimension differs from its case's");
  if (cfg.get_int("time.max_steps") != ref.steps)
    throw GoldenError(name + ".ref: steps " + std::to_string(ref.steps) +
                      " differ from its case's time.max_steps: regenerate");
  return compare(ref, run_case(cfg, ref.steps));
}

// Writes <dir>/<name>.ref from the case <dir>/cases/<name>.toml, run for its time.max_steps,
// with the tolerance of the existing reference (or `tolerance` for a new one).
inline Reference regenerate(const std::filesystem::path& dir, const std::string& name,
                            double tolerance) {
  const auto file = dir / (name + ".ref");
  Reference ref;
  ref.tolerance = tolerance;
  // Only the tolerance line of the old file is read: a format change must not stop regeneration.
  if (std::ifstream old(file); old)
    for (std::string line; std::getline(old, line);)
      if (line.rfind("tolerance ", 0) == 0) {
        ref.tolerance = detail::parse_double(line.substr(10), file.string());
        break;
      }
  ref.case_file = "cases/" + name + ".toml";
  const auto cfg = load_case(dir / ref.case_file);
  ref.dimension = case_dimension(cfg);
  ref.steps = cfg.get_int("time.max_steps");
  if (ref.steps < 1) throw GoldenError(ref.case_file + ": time.max_steps must be set (>= 1)");
  ref.blocks = run_case(cfg, ref.steps);
  std::ofstream out(file, std::ios::binary);
  out << format_reference(ref);
  if (!out) throw GoldenError("cannot write " + file.string());
  return ref;
}

}  // namespace sph::golden
