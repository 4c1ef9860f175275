# soilsweep analysis library (docs/DESIGN.md): what the soil database and measured data say —
# the one soil loader and replicate rule, the database-side diagnosis with its extension builders
# and gain step, and the paper reproduction; the one JSON writer of the --json outputs (json.hpp:
# nlohmann-json and its number policy) and the fit and diagnose reports; the export-soil documents (LIGGGHTS, Chrono SCM, csv). Above fitting, db and spec; no ZeroMQ, no worker:
# simulations are run through the RunService interface the caller plugs in.
add_library(soilsweep_analysis STATIC
  src/json.cpp
  src/soils.cpp
  src/diagnose.cpp
  src/diagnose_report.cpp
  src/compare.cpp
  src/sizes.cpp
  src/extensions.cpp
  src/gain.cpp
  src/reproduce.cpp
  src/reproduce_fidelity.cpp
  src/reproduce_figures.cpp
  src/reproduce_paper_job.cpp
  src/reproduce_reasons.cpp
  src/reproduce_report.cpp
  src/fit_report.cpp
  src/calibrate.cpp
  src/calibrate_inputs.cpp
  src/calibrate_report.cpp
  src/calibrate_surrogate.cpp
  src/export_soil.cpp
  src/export_liggghts.cpp
  src/export_chrono.cpp
)
target_include_directories(soilsweep_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_analysis
  PUBLIC soilsweep_db soilsweep_spec soilsweep_proto soilsweep_fitting soilsweep_diagnose nlohmann_json::nlohmann_json
  PRIVATE soilsweep_dem soilsweep_flags)
