// The output folder of `sph run`, prepared before the run writes anything: a run never mixes its
// files with another run's.
#pragma once

#include "io/config.hpp"
#include "run_options.hpp"

#include <filesystem>

namespace sph::app {

// Makes `out` ready for the run: refuses (CommandError, exit 2) a folder that holds another run's
// output (io::run_outputs) unless options.overwrite, which first removes exactly those files, or
// the run restarts from a checkpoint in `out` itself (the restarted run continues its own output);
// then creates the folder and checks that it can be written, and that frames/ is not a file when
// the run renders frames. `dimension` is the case's: frames are drawn for 2-D cases only, and a
// run of another dimension that asks for them says in one line that it skips them.
void prepare_run_folder(const std::filesystem::path& out, const RunOptions& options,
                        const io::Config& cfg, int dimension);

}  // namespace sph::app
