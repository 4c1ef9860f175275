# soilsweep worker module (see docs/DESIGN.md).

# --- SimSpec -> dem::Config: the one place where the engine's config is built (owned with dem/) ---
add_library(soilsweep_simconfig STATIC src/sim_config.cpp)
target_include_directories(soilsweep_simconfig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_simconfig PUBLIC soilsweep_dem soilsweep_proto PRIVATE soilsweep_flags)

# --- the worker daemon (owned with the service: scheduler/, db/) ---
add_library(soilsweep_worker STATIC
  src/bed_cache.cpp
  src/daemon.cpp
  src/spool.cpp
  src/dem_job.cpp
)
target_include_directories(soilsweep_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_worker
  PUBLIC soilsweep_proto soilsweep_spec soilsweep_dem soilsweep_zmq soilsweep_transport
  PRIVATE soilsweep_simconfig soilsweep_fitting soilsweep_flags spdlog::spdlog)
