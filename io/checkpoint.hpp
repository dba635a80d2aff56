// HDF5 checkpoints for exact restart: everything the next step needs, bit for bit.
//
// The checkpoint is dimension-erased (vectors are flattened particle-major), so one reader serves
// 1-, 2- and 3-D runs; the caller checks dimension and scene against its own case.
//
// File layout (format "sph-checkpoint", format_version 1); all numbers little-endian IEEE / two's
// complement, strings variable-length UTF-8; readable by h5dump and h5py:
//
//   /                       root group
//     @format               string   "sph-checkpoint"
//     @format_version       int32    1
//     @dimension            int32    1, 2 or 3
//     @particles            int64    n, the number of particles
//     @scene                string   case.name
//     @program_version      string   e.g. "sph 0.1.0"
//     @time                 float64  simulated time
//     @step                 int64    steps taken
//     @dt                   float64  the last step taken
//     @next_id              int64    next particle id to hand out (inflow)
//     case                  string dataset (scalar): the fully resolved case, TOML text
//     rng_state             string dataset (scalar): std::mt19937_64 state (operator<<), may be ""
//     solver_state          float64 [k]: extra solver numbers (k may be 0)
//     scheme_state          float64 [k]: what the pressure scheme carries between steps (the
//                           leapfrog filter's source per mesh cell); only when not empty, absent
//                           in older checkpoints (read as empty)
//     particles/            group: a dataset per field of SPH_PARTICLE_FIELDS (sim/particles.hpp)
//       position            float64 [n][dimension]
//       velocity            float64 [n][dimension]
//       mass                float64 [n]
//       density             float64 [n]
//       pressure            float64 [n]
//       phase               int32   [n]
//       id                  int64   [n]
//     scalars/              group with one float64 scalar attribute per named scalar (may be none)
//
// e.g. `h5dump -H checkpoint.h5` shows the layout, `h5dump -d /particles/position checkpoint.h5`
// the positions; in Python, `h5py.File("checkpoint.h5")["particles/position"][:]`.
//
// The functions below use the (serial, not thread-safe) HDF5 library: call them from one thread at
// a time. HDF5's own error printing is silenced during the call; its innermost error is quoted in
// the IoError instead.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/output.hpp"  // IoError
#include "sim/particles.hpp"

namespace sph::io {

inline constexpr const char* kCheckpointFormat = "sph-checkpoint";
inline constexpr int kCheckpointFormatVersion = 1;

struct Checkpoint {
  int dimension = 2;            // 1, 2 or 3
  std::string scene;            // case.name
  std::string case_text;        // the fully resolved case (TOML text)
  std::string program_version;  // e.g. "sph 0.1.0"
  double time = 0.0;
  long step = 0;
  double dt = 0.0;  // the last step taken
  // One member per particle field of sim/particles.hpp, named after it (r, u, m, rho, p, phase,
  // id): a vector field holds n*dimension values, particle-major, a scalar field n values.
#define SPH_CHECKPOINT_MEMBER(name, type, ...) std::vector<type> name;
  SPH_PARTICLE_FIELDS(SPH_CHECKPOINT_MEMBER)
#undef SPH_CHECKPOINT_MEMBER
  std::int64_t next_id = 0;          // next id to hand out (inflow)
  std::string rng_state;             // textual state of std::mt19937_64 (operator<<), may be empty
  std::vector<double> solver_state;  // extra solver numbers needed bit-exactly, may be empty
  std::vector<double> scheme_state;  // the pressure scheme's carried state, may be empty
  std::map<std::string, double> scalars;  // other named scalars (inlet state, counters)
  std::size_t size() const { return id.size(); }
};

// Writes `c` to `file` atomically (a temporary file beside it, closed and synced, then renamed),
// so a run killed at any moment leaves the old or the new checkpoint, never a torn one. Throws
// IoError("cannot write checkpoint '<file>': <reason>") if the data are inconsistent (sizes,
// dimension) or the file cannot be written; an existing checkpoint is then left untouched.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c);

// Reads and validates a checkpoint: HDF5 file, format tag and version, every attribute and
// dataset present with the right type and shape, sizes consistent with `particles` and
// `dimension`, dimension 1-3, finite time, dt, positions, velocities, masses and densities.
// Throws IoError("checkpoint '<file>': <reason>") otherwise. Doubles are bit-exact.
Checkpoint read_checkpoint(const std::filesystem::path& file);

}  // namespace sph::io
