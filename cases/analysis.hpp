// Scene-specific comparisons with references: what a case file cannot say. The run loop calls the
// hooks; an analysis only reads the solver's state.
#pragma once

#include "io/chart_spec.hpp"
#include "scene.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sph::cases {

struct AnalysisResult {
  std::vector<std::pair<std::filesystem::path, io::ChartSpec>> charts;  // to draw
  std::vector<std::string> summary;       // lines printed at the end of the run
  std::map<std::string, double> figures;  // figures of merit (also written to summary.csv)
};

template <int D>
class Analysis {
 public:
  virtual ~Analysis() = default;
  // Instants at which the run must produce an output (exact times, dt is shortened to hit them).
  virtual std::vector<double> output_times() const { return {}; }
  // After every step.
  virtual void on_step(const Solver<D>&) {}
  // At every output, including the first and the last.
  virtual void on_output(const Solver<D>&) {}
  // At the end of the run: writes the comparison files into out_dir.
  virtual AnalysisResult finish(const Solver<D>&, const std::filesystem::path&) { return {}; }
};

}  // namespace sph::cases
