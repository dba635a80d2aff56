# sim/: pure numerics (Eigen, SuiteSparse). Nothing of VTK, HDF5 or files.

# Header-only basics every other layer may use (types, kernel, particle arrays and views).
add_library(sph_core INTERFACE)
target_include_directories(sph_core INTERFACE ${PROJECT_SOURCE_DIR})
# OpenMP: the pair loop in cell_list.hpp is parallel, so every user of the headers compiles with it.
target_link_libraries(sph_core INTERFACE Eigen3::Eigen OpenMP::OpenMP_CXX)

# The auxiliary mesh and its Poisson solvers (paper section 3, eqs. 3.4 and 3.12).
# Debian 12's SuiteSparse 5.12 ships neither CMake config nor pkg-config files: find it by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(sph_cholmod INTERFACE)
target_include_directories(sph_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(sph_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

add_library(sph_aux_mesh STATIC aux_mesh.cpp ldl_solve.cpp separable_poisson.cpp)
target_link_libraries(sph_aux_mesh PUBLIC sph_core sph_cholmod PRIVATE sph_warnings)

# The solver: neighbour search, mirrors, SPH sums, time stepping, schemes.
add_library(sph_sim STATIC
  types.cpp
  checks.cpp
  neighbourhood.cpp
  bodies.cpp
  body_geometry.cpp
  body_region.cpp
  open_boundaries.cpp
  pressure_schemes.cpp
  equation_of_state.cpp
  solver.cpp
  particle_shifting.cpp
)
target_link_libraries(sph_sim PUBLIC sph_core sph_aux_mesh PRIVATE sph_warnings)
