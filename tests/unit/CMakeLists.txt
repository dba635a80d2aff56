# Unit tests: every test_*.cpp in this folder goes into one executable, labelled `unit`.
file(GLOB SPH_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(sph_unit_tests ${SPH_UNIT_SOURCES})
# The checkpoint tests build broken files with the HDF5 API directly.
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(sph_unit_tests PRIVATE sph_sim sph_io sph_cases GTest::gtest_main HDF5::HDF5
                                             sph_warnings)
target_compile_definitions(sph_unit_tests PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sph_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
