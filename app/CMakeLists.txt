# app/: the run loop and the command line.
add_library(sph_app STATIC cli.cpp run.cpp restart_rules.cpp run_folder.cpp run_observers.cpp render_command.cpp sweep.cpp progress.cpp interrupt.cpp paper.cpp)
# sph paper finds the case files in ./cases, else in the source tree.
target_compile_definitions(sph_app PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sph_app PUBLIC sph_cases sph_sim sph_io sph_render PRIVATE CLI11::CLI11 fmt::fmt sph_warnings)
add_executable(sph main.cpp wait_policy.cpp)
target_link_libraries(sph PRIVATE sph_app CLI11::CLI11 fmt::fmt sph_warnings)
# sph --version: the program's version and what the build used (VTK's and SuiteSparse's versions
# from their headers, the compiler's from CMake).
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore)
target_sources(sph PRIVATE version.cpp)
target_link_libraries(sph PRIVATE VTK::CommonCore sph_cholmod)
target_compile_definitions(sph PRIVATE SPH_VERSION="${PROJECT_VERSION}"
  SPH_COMPILER_ID="${CMAKE_CXX_COMPILER_ID}" SPH_COMPILER_VERSION="${CMAKE_CXX_COMPILER_VERSION}"
  SPH_BUILD_TYPE="$<IF:$<CONFIG:>,none,$<CONFIG>>")
