# Validation tests: small runs compared with analytic solutions or reference data, labelled `validation`.
file(GLOB SPH_VALIDATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(sph_validation_tests ${SPH_VALIDATION_SOURCES})
target_link_libraries(sph_validation_tests PRIVATE sph_sim sph_io sph_cases sph_app GTest::gtest_main sph_warnings)
target_compile_definitions(sph_validation_tests PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPH_BINARY="$<TARGET_FILE:sph>")
gtest_discover_tests(sph_validation_tests PROPERTIES LABELS validation DISCOVERY_TIMEOUT 60)
