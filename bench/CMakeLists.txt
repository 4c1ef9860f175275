# soilsweep bench module (see docs/DESIGN.md)
include(${CMAKE_CURRENT_SOURCE_DIR}/peers.cmake)
