// Which files of an output folder are the project's: the names `sph run` and `sph render` write,
// so that a run can tell a folder holding another run's output from a fresh one and `--overwrite`
// can remove exactly those files and never a user's own.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sph::io {

// Whether `relative` (a path inside an output folder) is a name the project writes: case.toml,
// particles.pvd, particles_<step>.vtu, diagnostics.csv, summary.csv, checkpoint.h5,
// blowup_particles.csv, the scenes' analysis tables and charts, frames/frame_<step>.png (the run's
// frames), rendered/frame_<step>.png (`sph render`'s), and the temporary files of atomic writes
// (.<name>.tmp.<pid>) that a killed run may leave.
bool is_run_output(const std::filesystem::path& relative);

// The project's files present in `dir` (top level, frames/ and rendered/), relative to `dir`, in
// name order; empty when `dir` does not exist.
std::vector<std::filesystem::path> run_outputs(const std::filesystem::path& dir);

// Removes run_outputs(dir), then frames/ and rendered/ if that left them empty; a user's other
// files stay. Throws IoError naming the file that cannot be removed.
void remove_run_outputs(const std::filesystem::path& dir);

// Throws IoError("output folder '<dir>/<sub>' is a file, not a folder ...") when dir/sub exists
// and is not a folder (a sub-folder the run writes into: frames/, rendered/).
void refuse_file_as_subfolder(const std::filesystem::path& dir, const std::string& sub);

}  // namespace sph::io
