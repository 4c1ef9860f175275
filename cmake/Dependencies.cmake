# Finds every dependency of soilsweep and names the Debian package of any that is missing.
# All come from Debian 12 packages; deploy/install-deps.sh installs exactly these.

macro(soilsweep_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR "soilsweep: missing dependency ${what} (Debian package ${package}); "
                        "run 'sudo deploy/install-deps.sh'")
  endif()
endmacro()

find_package(Threads REQUIRED)

find_package(OpenMP COMPONENTS CXX)
soilsweep_require(OpenMP_CXX_FOUND "OpenMP" "libgomp1 (part of g++)")

find_package(Eigen3 3.3 NO_MODULE QUIET)
soilsweep_require(Eigen3_FOUND "Eigen3" "libeigen3-dev")

find_package(Protobuf QUIET)
soilsweep_require(Protobuf_FOUND "Protobuf" "libprotobuf-dev")
if(NOT Protobuf_PROTOC_EXECUTABLE)
  message(FATAL_ERROR "soilsweep: missing dependency protoc (Debian package protobuf-compiler); run 'sudo deploy/install-deps.sh'")
endif()

find_package(PkgConfig QUIET)
soilsweep_require(PKG_CONFIG_FOUND "pkg-config" "pkg-config")
pkg_check_modules(ZMQ QUIET IMPORTED_TARGET libzmq>=4.3)
soilsweep_require(ZMQ_FOUND "ZeroMQ (libzmq >= 4.3)" "libzmq3-dev")
find_path(CPPZMQ_INCLUDE_DIR zmq.hpp)
find_path(CPPZMQ_ADDON_DIR zmq_addon.hpp)
if(NOT CPPZMQ_INCLUDE_DIR OR NOT CPPZMQ_ADDON_DIR)
  message(FATAL_ERROR "soilsweep: missing dependency cppzmq (Debian package cppzmq-dev); run 'sudo deploy/install-deps.sh'")
endif()
add_library(soilsweep_zmq INTERFACE)
target_include_directories(soilsweep_zmq INTERFACE ${CPPZMQ_INCLUDE_DIR})
target_link_libraries(soilsweep_zmq INTERFACE PkgConfig::ZMQ)

find_package(SQLite3 QUIET)
soilsweep_require(SQLite3_FOUND "SQLite3" "libsqlite3-dev")

find_package(spdlog QUIET)
soilsweep_require(spdlog_FOUND "spdlog" "libspdlog-dev")

find_package(CLI11 QUIET)
soilsweep_require(CLI11_FOUND "CLI11" "libcli11-dev")

find_package(nlohmann_json 3 QUIET)
soilsweep_require(nlohmann_json_FOUND "nlohmann-json" "nlohmann-json3-dev")

find_package(NLopt QUIET CONFIG)
soilsweep_require(NLopt_FOUND "NLopt (C++)" "libnlopt-cxx-dev")

if(SOILSWEEP_BUILD_TESTS)
  find_package(GTest QUIET)
  soilsweep_require(GTest_FOUND "GoogleTest" "libgtest-dev")
endif()
if(SOILSWEEP_BUILD_BENCH)
  find_package(benchmark QUIET)
  soilsweep_require(benchmark_FOUND "Google Benchmark" "libbenchmark-dev")
endif()
