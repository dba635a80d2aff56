# Rendering regression tests (label `render`). See README.md for the metric and how to refresh the
# baselines. DISPLAY is unset both here (ENVIRONMENT_MODIFICATION) and by the test programs.
set(SPH_RENDER_TEST_OUT ${CMAKE_CURRENT_BINARY_DIR}/output)

# OSMesa route; this executable links nothing of the renderer but sph_render (proves the shims
# travel with the target).
add_executable(sph_render_tests test_render.cpp)
target_link_libraries(sph_render_tests PRIVATE sph_render GTest::gtest sph_warnings)
target_compile_definitions(sph_render_tests PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    SPH_RENDER_TEST_OUT="${SPH_RENDER_TEST_OUT}")
gtest_discover_tests(sph_render_tests
  PROPERTIES LABELS render ENVIRONMENT_MODIFICATION "DISPLAY=unset:" TIMEOUT 120
  DISCOVERY_TIMEOUT 60)

# EGL route, linked with sph_render_egl (no libOSMesa in the process).
add_executable(sph_render_egl_tests test_render_egl.cpp)
target_link_libraries(sph_render_egl_tests PRIVATE sph_render_egl GTest::gtest sph_warnings)
target_compile_definitions(sph_render_egl_tests PRIVATE SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                        SPH_RENDER_TEST_OUT="${SPH_RENDER_TEST_OUT}")
gtest_discover_tests(sph_render_egl_tests
  PROPERTIES LABELS render ENVIRONMENT_MODIFICATION "DISPLAY=unset:" TIMEOUT 120
  DISCOVERY_TIMEOUT 60)

# `sph render OUT_DIR` on the saved output of a tiny cavity run (links the whole app, runs the
# `sph` program for the command-line test).
add_executable(sph_render_command_tests test_render_command.cpp)
target_link_libraries(sph_render_command_tests PRIVATE sph_app GTest::gtest sph_warnings)
target_compile_definitions(sph_render_command_tests PRIVATE
  SPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SPH_RENDER_TEST_OUT="${SPH_RENDER_TEST_OUT}"
  SPH_BINARY="$<TARGET_FILE:sph>")
add_dependencies(sph_render_command_tests sph)
gtest_discover_tests(sph_render_command_tests
  PROPERTIES LABELS render ENVIRONMENT_MODIFICATION "DISPLAY=unset:" TIMEOUT 300
  DISCOVERY_TIMEOUT 60)
