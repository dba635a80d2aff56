#include "version.hpp"

#include <cholmod.h>
#include <fmt/format.h>
#include <vtkVersionMacros.h>

namespace sph::app {

std::string version_text() {
  return fmt::format(
      "sph {}\ncompiler: {} {}\nVTK {}\nSuiteSparse {}.{}.{} (CHOLMOD {}.{}.{})\nbuild type: "
      "{}\n",
      SPH_VERSION, SPH_COMPILER_ID, SPH_COMPILER_VERSION, VTK_VERSION, SUITESPARSE_MAIN_VERSION,
      SUITESPARSE_SUB_VERSION, SUITESPARSE_SUBSUB_VERSION, CHOLMOD_MAIN_VERSION,
      CHOLMOD_SUB_VERSION, CHOLMOD_SUBSUB_VERSION, SPH_BUILD_TYPE);
}

}  // namespace sph::app
