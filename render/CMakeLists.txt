# render/: the VTK off-screen pipeline (particle frames and XY charts to PNG, no X server).
# Imports sim/ for the particle view only. docs/headless-rendering.md says why the pieces below are
# needed with Debian's X-only VTK 9.1.
#
# Targets:
#   sph_render      link this: OSMesa route (the default backend). Brings, in this order,
#                   render/gl_shim.cpp as an object file, libOSMesa, then the library and VTK.
#   sph_render_egl  the same library for the EGL (Mesa surfaceless) route, without libOSMesa.
#   sph_render_base the static library itself (do not link it alone: no shims, black images).
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel
  FiltersCore FiltersFlowPaths FiltersSources
  IOImage
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D InteractionStyle)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPH_OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(SPH_EGL REQUIRED IMPORTED_TARGET egl)

add_library(sph_render_base STATIC
  chart.cpp
  colormap.cpp
  context.cpp
  field.cpp
  frame.cpp
  image.cpp
)
target_link_libraries(sph_render_base
  PUBLIC sph_core
  PRIVATE
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
    VTK::FiltersCore VTK::FiltersFlowPaths VTK::FiltersSources VTK::IOImage
    VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingAnnotation
    VTK::RenderingContext2D VTK::RenderingContextOpenGL2 VTK::ChartsCore VTK::ViewsContext2D VTK::InteractionStyle
    PkgConfig::SPH_EGL ${CMAKE_DL_LIBS}
    sph_warnings)
# VTK's headers are SYSTEM (imported targets), so -Werror applies to our code only. The OSMesa
# header is used for its types and constants; its functions are looked up at run time.
target_include_directories(sph_render_base SYSTEM PRIVATE ${SPH_OSMESA_INCLUDE_DIRS})

# glewInit / glXGetProcAddress shims: must be defined in the executable itself (VTK's and GLEW's
# shared libraries look them up), so they travel as object files on every consumer's link line.
add_library(sph_render_gl_shim OBJECT gl_shim.cpp)
target_link_libraries(sph_render_gl_shim PRIVATE sph_warnings)

add_library(sph_render INTERFACE)
# libOSMesa first: it must precede glvnd's libGL/libOpenGL (pulled in by libGLEW and VTK) in the
# dynamic symbol lookup, so every gl* call lands in OSMesa.
# Debian's GCC links with --as-needed, and nothing on the link line references OSMesa symbols
# directly (the library looks them up at run time), so it is wrapped in --no-as-needed to keep it
# as the executable's first DT_NEEDED entry.
target_link_libraries(sph_render INTERFACE
  $<TARGET_OBJECTS:sph_render_gl_shim>
  "-Wl,--push-state,--no-as-needed" PkgConfig::SPH_OSMESA "-Wl,--pop-state"
  sph_render_base)
target_link_options(sph_render INTERFACE
  "LINKER:--export-dynamic-symbol=glewInit"
  "LINKER:--export-dynamic-symbol=glXGetProcAddressARB"
  "LINKER:--export-dynamic-symbol=glXGetProcAddress"
  "LINKER:--export-dynamic-symbol=sph_render_gl_shim_present")
add_dependencies(sph_render sph_render_gl_shim)

add_library(sph_render_egl INTERFACE)
target_link_libraries(sph_render_egl INTERFACE $<TARGET_OBJECTS:sph_render_gl_shim> sph_render_base)
target_link_options(sph_render_egl INTERFACE
  "LINKER:--export-dynamic-symbol=glewInit"
  "LINKER:--export-dynamic-symbol=glXGetProcAddressARB"
  "LINKER:--export-dynamic-symbol=glXGetProcAddress"
  "LINKER:--export-dynamic-symbol=sph_render_gl_shim_present")
add_dependencies(sph_render_egl sph_render_gl_shim)

# Frame-cost benchmark (bench/render_frame.cpp): `ninja -C build/<dir> sph_render_frame_bench`.
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/render_frame.cpp)
  add_executable(sph_render_frame_bench EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/bench/render_frame.cpp)
  target_link_libraries(sph_render_frame_bench PRIVATE sph_render sph_warnings)
endif()
