// What `sph --version` prints: the program's version and the build's compiler, VTK and SuiteSparse.
#pragma once

#include <string>

namespace sph::app {

// "sph 0.1.0", then the compiler, VTK, SuiteSparse (CHOLMOD) and the build type, a line each; the
// versions are those the program was compiled against.
std::string version_text();

}  // namespace sph::app
