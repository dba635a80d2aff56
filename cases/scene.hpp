// A scene: a validated case file turned into solver parameters and initial particles.
#pragma once

#include "io/config.hpp"
#include "sim/solver.hpp"

#include <string>

namespace sph::cases {

template <int D>
struct Scene {
  std::string name;
  SolverParams<D> params;
  Particles<D> particles;
  double spacing = 0.0;  // initial particle spacing dx
  double end_time = 0.0;
  long max_steps = 0;
  double steady_tolerance = 0.0;
};

// Builds the scene of a case file whose `case.dimension` is D. Throws io::CaseError naming the
// file, the key and the reason for anything the schema alone cannot check (array lengths against
// the dimension, periodic pairs, a spacing that does not fit the domain, ...).
template <int D>
Scene<D> build_scene(const io::Config& cfg);

// Turns a solver's refusal of its parameters into a case error.
[[noreturn]] void case_error(const io::Config& cfg, const std::string& key, const std::string& why);

}  // namespace sph::cases
