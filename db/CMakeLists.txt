# soilsweep db module (see docs/DESIGN.md): the SQLite soil-response database.
add_library(soilsweep_db STATIC
  src/backup.cpp
  src/database.cpp
  src/schema.cpp
  src/jobs.cpp
  src/results.cpp
  src/measurements.cpp
)
target_include_directories(soilsweep_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_db PUBLIC soilsweep_proto PRIVATE soilsweep_flags SQLite::SQLite3)
