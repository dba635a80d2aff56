// The analyses by name: the one case.analysis names, and where their reference data are.
#pragma once

#include "analysis.hpp"

#include <filesystem>
#include <memory>

namespace sph::cases {

// The analysis named by case.analysis (a do-nothing one for "none"). Throws io::CaseError when the
// scene does not fit it (wrong dimension, missing moving wall, ...).
template <int D>
std::unique_ptr<Analysis<D>> make_analysis(const io::Config& cfg, const Scene<D>& scene);

// Folder holding the reference data (Ghia et al.): $SPH_REFERENCE_DIR, else the source tree's
// cases/reference.
std::filesystem::path reference_dir();

}  // namespace sph::cases
