cmake_minimum_required(VERSION 3.20)
project(wavecat VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the forecast is benchmarked and must be fast.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)

# Where the bundled vessel, data and calibration live; the binary falls back to this source
# checkout when WAVECAT_DATA_DIR is not set in the environment.
set(WAVECAT_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")

file(GLOB_RECURSE WAVECAT_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER WAVECAT_LIB_SOURCES EXCLUDE REGEX ".*/src/app/.*")

add_library(wavecat_core STATIC ${WAVECAT_LIB_SOURCES})
target_include_directories(wavecat_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(wavecat_core PUBLIC WAVECAT_SOURCE_ROOT="${WAVECAT_SOURCE_ROOT}"
                           WAVECAT_VERSION="${PROJECT_VERSION}")
# -ffp-contract=off: no fused multiply-adds, so the AVX2 kernels and their scalar fallbacks stay
# bit-identical even when built with -march flags that have FMA (GCC contracts the two paths
# differently); -fno-math-errno: sqrt inline (no value change).
# -Wno-psabi: the AVX2 kernels' 4 x double helpers (core/lanes4.hpp) are always inlined, so
# GCC's note that such vectors are passed differently without AVX concerns no real call.
target_compile_options(wavecat_core PRIVATE -Wall -Wextra -fno-math-errno -ffp-contract=off
                       -Wno-psabi)
# Hot loops and functions on cache-line boundaries: without it the forecast's speed moved by
# ~10 % with unrelated edits elsewhere in the library (BM_Forecast 5.2 -> 5.8 ms in session 9
# for bit-identical work, back to 5.2-5.3 ms with these). Layout only: results bit-identical.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(wavecat_core PRIVATE -falign-functions=64 -falign-loops=32)
endif()
target_link_libraries(wavecat_core PUBLIC Eigen3::Eigen Ceres::ceres NLopt::nlopt
                      nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads)

file(GLOB WAVECAT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/app/*.cpp)
add_executable(wavecat ${WAVECAT_APP_SOURCES})
target_link_libraries(wavecat PRIVATE wavecat_core)
target_link_libraries(wavecat PRIVATE CLI11::CLI11)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  file(GLOB WAVECAT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(wavecat_tests ${WAVECAT_TEST_SOURCES})
  target_link_libraries(wavecat_tests PRIVATE wavecat_core GTest::gtest GTest::gtest_main)
  target_include_directories(wavecat_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  # The bit-for-bit oracles in the tests (e.g. the Michell table's) must round like the library.
  target_compile_options(wavecat_tests PRIVATE -ffp-contract=off)
  target_compile_definitions(wavecat_tests PRIVATE
      WAVECAT_BINARY="$<TARGET_FILE:wavecat>")
  add_dependencies(wavecat_tests wavecat)
  include(GoogleTest)
  gtest_discover_tests(wavecat_tests DISCOVERY_TIMEOUT 60)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB WAVECAT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/benchmarks/*.cpp)
  if(WAVECAT_BENCH_SOURCES)
    add_executable(wavecat_bench ${WAVECAT_BENCH_SOURCES})
    target_link_libraries(wavecat_bench PRIVATE wavecat_core benchmark::benchmark)
  endif()
endif()

# tools/plot self-test (Python + matplotlib from Debian).
if(BUILD_TESTING)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME plot_selftest COMMAND /usr/bin/env python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_selftest.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
endif()
