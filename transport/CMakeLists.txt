# soilsweep transport module (see docs/DESIGN.md): what both ends of a ZeroMQ connection share and
# that is not a Protobuf message. Today: CURVE key files and socket options (curve_keys.hpp), used by
# the scheduler (server side), the worker and the client commands (client side). Header-only; it may
# use ZeroMQ only, so the worker gets it without linking soilsweep_scheduler (and db/).
add_library(soilsweep_transport INTERFACE)
target_include_directories(soilsweep_transport INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_transport INTERFACE soilsweep_zmq)
