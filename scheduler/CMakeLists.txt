# soilsweep scheduler module (see docs/DESIGN.md): sweep expansion, job state machine, leases,
# heartbeats, retries, persistence through db/, the ZeroMQ broker. Must not depend on dem/.
add_library(soilsweep_scheduler STATIC
  src/expand.cpp
)
target_include_directories(soilsweep_scheduler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_scheduler PUBLIC soilsweep_spec soilsweep_proto PRIVATE soilsweep_flags)
