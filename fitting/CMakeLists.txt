# soilsweep fitting module (see docs/DESIGN.md): pure numerics on Eigen.
add_library(soilsweep_fitting
  src/lsq.cpp
  src/stats.cpp
  src/model_fit.cpp
  src/detail.cpp
  src/bernstein.cpp
  src/zero.cpp
  src/bekker.cpp
  src/measured_csv.cpp
  src/preprocess.cpp
  src/trials.cpp
  src/offset.cpp
  src/two_segment.cpp
  src/reece.cpp
  src/janosi.cpp
  src/match.cpp
  src/trends.cpp
  src/paper_claims.cpp
  src/surrogate.cpp
)
target_include_directories(soilsweep_fitting PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_fitting PUBLIC Eigen3::Eigen PRIVATE ${NLOPT_LIBRARIES} soilsweep_flags)

# Diagnosis (issue 7, docs/diagnosis.md): effect detectors on top of the laws above.
add_library(soilsweep_diagnose
  src/diagnose.cpp
  src/diagnose_models.cpp
  src/diagnose_prep.cpp
  src/diagnose_shape.cpp
  src/diagnose_effects.cpp
)
target_include_directories(soilsweep_diagnose PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_diagnose PUBLIC soilsweep_fitting Eigen3::Eigen PRIVATE soilsweep_flags)
