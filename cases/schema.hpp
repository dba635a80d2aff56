// The case-file format: every key a case file may hold (the one place it is defined; the format
// documentation cases/README.md is generated from it by `sph docs`).
#pragma once

#include "io/config.hpp"
#include "sim/types.hpp"

namespace sph::cases {

// The schema of case files.
const io::Schema& case_schema();

// The case-file format documentation (Markdown) generated from the schema; cases/README.md holds
// its output and a test keeps the two equal.
std::string case_format_markdown();

// The boundary kinds a side may have, named by sph::to_string(SideKind) (boundary.*.kind).
inline constexpr SideKind kSideKinds[5] = {SideKind::NoSlip, SideKind::FreeSlip, SideKind::Periodic,
                                           SideKind::Inlet, SideKind::Outlet};

// Sides in the order of the keys boundary.x_lo, x_hi, y_lo, y_hi, z_lo, z_hi.
inline constexpr const char* kSideNames[6] = {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"};

}  // namespace sph::cases
