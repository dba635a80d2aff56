// Colour maps as VTK lookup tables.
#pragma once

#include <array>
#include <string>
#include <utility>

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

// The colour range of a field `by` (speed, pressure, density, vorticity) that is uniform up to
// round-off, its range [lo, hi] narrower than 1e-9 of its size or of its natural scale (at t = 0
// typically): that scale around its value instead of a bar from -1e-12 to 1e-12. Speed 0 .. U;
// pressure p -+ rho U^2; density rho (1 -+ 1 %); vorticity -+ U / L. U is the velocity scale
// `u` (1 if not positive), `rho` the mean density (1 if not positive), `l` the longest side of
// the box. Any other range is returned as it is.
std::pair<double, double> uniform_field_range(const std::string& by, double lo, double hi, double u,
                                              double rho, double l);

}  // namespace sph::render::detail
