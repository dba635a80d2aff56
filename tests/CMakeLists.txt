find_package(GTest REQUIRED)
include(GoogleTest)

# Where tests find the repository's own files (case files, cases/reference/, baselines).
set(SPH_SOURCE_DIR ${PROJECT_SOURCE_DIR})

add_subdirectory(unit)
add_subdirectory(golden)
add_subdirectory(validation)
add_subdirectory(render)
