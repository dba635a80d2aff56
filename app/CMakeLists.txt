# app/: the run loop and the command line.
add_library(sph_app STATIC cli.cpp run.cpp run_observers.cpp render_command.cpp sweep.cpp progress.cpp interrupt.cpp paper.cpp)
# sph paper finds the case files in ./cases, else in the source tree.
target_compile_definitions(sph_app PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sph_app PUBLIC sph_cases sph_sim sph_io sph_render PRIVATE CLI11::CLI11 fmt::fmt sph_warnings)
add_executable(sph main.cpp wait_policy.cpp)
target_link_libraries(sph PRIVATE sph_app CLI11::CLI11 fmt::fmt sph_warnings)
