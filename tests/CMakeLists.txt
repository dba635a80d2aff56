find_package(GTest REQUIRED)
include(GoogleTest)

# Where tests find the shared reference data and the repository's own files.
set(SPH_SOURCE_DIR ${PROJECT_SOURCE_DIR})

add_subdirectory(unit)
add_subdirectory(golden)
add_subdirectory(validation)
add_subdirectory(render)
