# soilsweep scheduler module (see docs/DESIGN.md): sweep expansion, job state machine, leases,
# heartbeats, retries, persistence through db/, the ZeroMQ broker. Must not depend on dem/.
add_library(soilsweep_scheduler STATIC
  src/expand.cpp
  src/curve_auth.cpp
  src/clock.cpp
  src/job_book.cpp
  src/broker.cpp
  src/broker_client.cpp
  src/client.cpp
)
target_include_directories(soilsweep_scheduler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_scheduler PUBLIC soilsweep_spec soilsweep_proto PRIVATE soilsweep_flags)
target_link_libraries(soilsweep_scheduler PUBLIC soilsweep_zmq soilsweep_transport PRIVATE spdlog::spdlog)
target_link_libraries(soilsweep_scheduler PUBLIC soilsweep_db)
# The CURVE key files and socket options are in transport/ (soilsweep_transport): the worker uses
# them too and must not link soilsweep_scheduler.
