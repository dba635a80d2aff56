# Golden tests: reference files of small cases (tests/golden/*.ref, tests/golden/cases/*.toml),
# compared with fresh runs by one driver; labelled `unit` and `golden`. README.md: regenerating.
add_executable(sph_golden_tests test_golden.cpp test_comparator.cpp)
target_link_libraries(sph_golden_tests PRIVATE sph_sim sph_io sph_cases GTest::gtest_main
                                               sph_warnings)
target_compile_definitions(sph_golden_tests
                           PRIVATE SPH_GOLDEN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# PRE_TEST: the tests are listed when ctest runs, so a reference file added later is found. The
# label `golden` comes from the directory (a list does not pass through PROPERTIES).
set_property(DIRECTORY PROPERTY LABELS golden)
gtest_discover_tests(sph_golden_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60
                     DISCOVERY_MODE PRE_TEST)
# The driver must fail, not pass vacuously, when it finds no reference file.
set(SPH_GOLDEN_EMPTY_DIR ${CMAKE_CURRENT_BINARY_DIR}/no-references)
file(MAKE_DIRECTORY ${SPH_GOLDEN_EMPTY_DIR})
add_test(NAME golden_fails_without_references
         COMMAND sph_golden_tests --gtest_filter=Golden.ReferencesFound)
set_tests_properties(golden_fails_without_references PROPERTIES
                     ENVIRONMENT SPH_GOLDEN_DIR=${SPH_GOLDEN_EMPTY_DIR} LABELS unit
                     PASS_REGULAR_EXPRESSION "Failure.*no reference files")
