# io/: case files, .vtu/.pvd, CSV (and HDF5 checkpoints). Imports sim/ for the particle view only.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
add_library(sph_io STATIC config.cpp output.cpp)
target_link_libraries(sph_io PUBLIC sph_core PRIVATE PkgConfig::TOMLPP fmt::fmt ${VTK_LIBRARIES} sph_warnings)
