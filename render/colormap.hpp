// Colour maps as VTK lookup tables.
#pragma once

#include <array>
#include <string>

class vtkLookupTable;

namespace sph::render::detail {

using Rgb = std::array<double, 3>;

// Names: viridis, plasma, coolwarm, gray, jet. Throws RenderError for anything else.
// 256 entries over [lo, hi].
void fill_continuous(vtkLookupTable* lut, const std::string& name, double lo, double hi);

// Discrete categorical map (indexed lookup) for phases 0..count-1, annotated "phase k".
void fill_phases(vtkLookupTable* lut, int count, const std::string& name);

// Sample of a continuous map at t in [0, 1].
Rgb sample(const std::string& name, double t);

}  // namespace sph::render::detail
