# render/: the VTK off-screen pipeline. Imports sim/ for the particle view only.
add_library(sph_render INTERFACE)
target_link_libraries(sph_render INTERFACE sph_core)
