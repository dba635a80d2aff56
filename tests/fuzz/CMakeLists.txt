# libFuzzer target for the case-file reader (io/config.cpp with the case schema).
#
# Included from the top level with -DSPH_FUZZ=ON (add_subdirectory(tests/fuzz)), or configured on
# its own: cmake -S tests/fuzz -B build/fuzz. Either way it needs clang (libFuzzer comes with
# Debian's libclang-rt-14-dev). It compiles the reader's sources itself, with toml++ in header-only
# mode so that the TOML parser is instrumented too, and links neither VTK nor HDF5.
# tests/fuzz/run-fuzz configures, builds and runs it.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(sph_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  get_filename_component(SPH_FUZZ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
  find_package(fmt REQUIRED)
else()
  set(SPH_FUZZ_ROOT "${PROJECT_SOURCE_DIR}")
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPH_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++ "
                      "(tests/fuzz/run-fuzz does this); the compiler is ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT TARGET fmt::fmt)
  find_package(fmt REQUIRED)
endif()
# The schema reads its numerical defaults from sim/params.hpp, whose types are Eigen's.
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()

set(SPH_FUZZ_SANITIZERS "fuzzer,address,undefined" CACHE STRING
    "-fsanitize= list of the fuzz target")

add_executable(sph_fuzz_config
  ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_config.cpp
  ${SPH_FUZZ_ROOT}/io/config.cpp
  ${SPH_FUZZ_ROOT}/cases/schema.cpp
  ${SPH_FUZZ_ROOT}/sim/types.cpp)
target_include_directories(sph_fuzz_config PRIVATE ${SPH_FUZZ_ROOT})
target_compile_features(sph_fuzz_config PRIVATE cxx_std_20)
# Header-only toml++ (Debian also ships it as a shared library; the header-only build instruments
# the parser). fmt is linked as usual: it is not the code under test. The code is compiled without NDEBUG (-UNDEBUG below); toml_assert.hpp makes toml++'s internal
# assertions behave as in Debian's library (off), or abort with SPH_FUZZ_TOML_ASSERTS=ON.
option(SPH_FUZZ_TOML_ASSERTS "Fuzz build: abort on toml++'s internal assertions" OFF)
if(SPH_FUZZ_TOML_ASSERTS)
  set(SPH_FUZZ_TOML_ASSERTS_VALUE 1)
else()
  set(SPH_FUZZ_TOML_ASSERTS_VALUE 0)
endif()
target_compile_definitions(sph_fuzz_config PRIVATE TOML_HEADER_ONLY=1 TOML_SHARED_LIB=0
  SPH_FUZZ_TOML_ASSERTS=${SPH_FUZZ_TOML_ASSERTS_VALUE})
set_source_files_properties(${SPH_FUZZ_ROOT}/io/config.cpp TARGET_DIRECTORY sph_fuzz_config
  PROPERTIES COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/toml_assert.hpp")
target_compile_options(sph_fuzz_config PRIVATE
  -fsanitize=${SPH_FUZZ_SANITIZERS} -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1 -UNDEBUG
  -Wall -Wextra -Wpedantic -Werror)
target_link_options(sph_fuzz_config PRIVATE -fsanitize=${SPH_FUZZ_SANITIZERS})
target_link_libraries(sph_fuzz_config PRIVATE fmt::fmt Eigen3::Eigen)
