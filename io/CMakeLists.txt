# io/: case files, .vtu/.pvd, CSV and HDF5 checkpoints. Imports sim/ for the particle view and
# the solver's restart state (headers only).
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(sph_io STATIC config.cpp output.cpp output_folder.cpp vtu.cpp checkpoint.cpp checkpoint_state.cpp)
# VTK, HDF5 and toml++ are linked privately: their headers stay out of io/*.hpp, and as imported
# targets their include folders are SYSTEM, so their warnings do not trip -Werror.
target_link_libraries(sph_io PUBLIC sph_core PRIVATE PkgConfig::TOMLPP fmt::fmt ${VTK_LIBRARIES} HDF5::HDF5 sph_warnings)
# The program version a checkpoint records.
target_compile_definitions(sph_io PRIVATE SPH_VERSION="${PROJECT_VERSION}")
vtk_module_autoinit(TARGETS sph_io MODULES ${VTK_LIBRARIES})
