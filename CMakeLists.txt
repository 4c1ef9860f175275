cmake_minimum_required(VERSION 3.25)
project(soilsweep VERSION 0.1.0 LANGUAGES CXX)

# ---- options (all prefixed SOILSWEEP_) --------------------------------------
option(SOILSWEEP_NATIVE "Compile with -march=native (not portable to other CPUs)" OFF)
set(SOILSWEEP_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
option(SOILSWEEP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SOILSWEEP_BUILD_BENCH "Build the benchmarks under bench/" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---- dependencies: Debian packages only (deploy/install-deps.sh) -------------
include(cmake/Dependencies.cmake)

# ---- warnings and build flags, as an interface target -----------------------
add_library(soilsweep_flags INTERFACE)
target_compile_options(soilsweep_flags INTERFACE -Wall -Wextra -Wpedantic)
if(SOILSWEEP_NATIVE)
  target_compile_options(soilsweep_flags INTERFACE -march=native)
endif()
if(SOILSWEEP_SANITIZE)
  target_compile_options(soilsweep_flags INTERFACE -fsanitize=${SOILSWEEP_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(soilsweep_flags INTERFACE -fsanitize=${SOILSWEEP_SANITIZE})
endif()
target_compile_definitions(soilsweep_flags INTERFACE SOILSWEEP_VERSION="${PROJECT_VERSION}")

# ---- modules (graph in docs/DESIGN.md) --------------------------------------
add_subdirectory(proto)
add_subdirectory(dem)
add_subdirectory(fitting)
add_subdirectory(db)
add_subdirectory(transport)
add_subdirectory(scheduler)
add_subdirectory(worker)
add_subdirectory(analysis)
add_subdirectory(cli)
include(cmake/CheckGraph.cmake)

if(SOILSWEEP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SOILSWEEP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
