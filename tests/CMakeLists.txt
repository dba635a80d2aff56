find_package(GTest REQUIRED)
include(GoogleTest)

# Where tests find the repository's own files (case files, cases/reference/, baselines).
set(SPH_SOURCE_DIR ${PROJECT_SOURCE_DIR})

add_subdirectory(unit)
add_subdirectory(golden)
add_subdirectory(validation)
add_subdirectory(render)

# The code's structure (issue 13): no include loop between units, no friend, no function over 100
# lines in sim/, cases/, app/ (.ci/check-structure); and the check fails on a tree that breaks it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Structure.NoLoopsFriendsOrLongFunctions
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/.ci/check-structure ${PROJECT_SOURCE_DIR})
add_test(NAME Structure.CheckFailsOnABadTree
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/.ci/check-structure
                 ${CMAKE_CURRENT_SOURCE_DIR}/structure/bad)
set_tests_properties(Structure.NoLoopsFriendsOrLongFunctions PROPERTIES LABELS unit)
set_tests_properties(Structure.CheckFailsOnABadTree PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "check-structure: 3 files, 3 problem")
