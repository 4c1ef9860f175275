# soilsweep fitting module (see docs/DESIGN.md): pure numerics on Eigen.
add_library(soilsweep_fitting
  src/lsq.cpp
  src/stats.cpp
  src/model_fit.cpp
  src/detail.cpp
  src/bernstein.cpp
  src/zero.cpp
)
target_include_directories(soilsweep_fitting PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_fitting PUBLIC Eigen3::Eigen PRIVATE soilsweep_flags)
