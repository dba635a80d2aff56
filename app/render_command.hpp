// `sph render OUT_DIR`: re-renders the saved .vtu output of a run as PNG frames.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "render/render.hpp"
#include "sim/bodies.hpp"

#include <array>

namespace sph::app {

struct RenderCommandOptions {
  std::filesystem::path out_dir;                    // a run's output folder (case.toml, *.vtu)
  std::optional<std::filesystem::path> frames_dir;  // default: out_dir/rendered
  long every = 1;                                   // every Nth saved output (the last always)
  std::vector<std::string> overrides;  // render.* keys on top of out_dir/case.toml (--set, flags)
  bool quiet = false;
};

// Renders rendered/frame_<step>.png (or into frames_dir) for the outputs listed in
// out_dir/particles.pvd (or, without a .pvd, for every out_dir/particles_*.vtu in step order). The
// run's own frames/ stay as they are; the frame_<step>.png already in the target folder are removed
// first (and a line says how many), so that it holds this rendering only. Returns an ExitStatus
// (cli.hpp): kOk; kBadInput with one "sph: error: ..." line for a missing folder, case.toml or .vtu
// file, a corrupt .vtu, a 1-D or 3-D output (frames are 2-D only) or a bad override; kInternalError
// when the off-screen context fails.
int render_output(const RenderCommandOptions& options);

// The renderer's options from the render.* keys of a resolved case, h = smoothing length of the
// grid interpolation; used by the run loop's in-situ frames and by `sph render`.
render::FrameOptions frame_options_from_case(const io::Config& cfg, double h);

// The outlines of the bodies as the frames draw them, pose_of(b) giving body b's pose: the
// running solver's in the run loop, the pose at an output's time in `sph render`.
template <class PoseOf>
std::vector<std::vector<std::array<double, 2>>> frame_solids(
    const std::vector<BodyParams<2>>& bodies, PoseOf pose_of) {
  std::vector<std::vector<std::array<double, 2>>> out;
  for (std::size_t b = 0; b < bodies.size(); ++b)
    for (const auto& loop : sph::body_outlines(bodies[b], pose_of(b))) {
      out.emplace_back();
      for (const auto& x : loop) out.back().push_back({x[0], x[1]});
    }
  return out;
}

}  // namespace sph::app
