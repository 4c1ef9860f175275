# The one binary. One file per command; each file defines register_<command>(CLI::App&).
add_executable(soilsweep
  main.cpp
  cmd_spec.cpp
  cmd_sweep_expand.cpp
  cmd_keygen.cpp
  cmd_health.cpp
  cmd_backup.cpp
  cmd_run.cpp
  cmd_verify.cpp
  cmd_scheduler.cpp
  cmd_worker.cpp
  cmd_submit.cpp
  cmd_status.cpp
  cmd_cancel.cpp
  cmd_sweep.cpp
  local_workers.cpp
  embedded_service.cpp
  calibrate_runs.cpp
  cmd_calibrate.cpp
  cmd_query.cpp
  cmd_export.cpp
  cmd_export_soil.cpp
  cmd_diagnose.cpp
  cmd_fit.cpp
  cmd_match.cpp
  cmd_plot.cpp
  cmd_reproduce.cpp
  run_services.cpp
)
target_link_libraries(soilsweep PRIVATE soilsweep_flags soilsweep_spec soilsweep_scheduler
                      CLI11::CLI11 spdlog::spdlog)
# run/verify (DEM engine): the engine and the SimSpec -> Config mapping.
target_link_libraries(soilsweep PRIVATE soilsweep_simconfig soilsweep_dem)
# keygen/health (deploy): CURVE key helpers (transport/). backup goes through db/ (db::backup).
target_link_libraries(soilsweep PRIVATE soilsweep_transport)
# scheduler/worker/submit/status/cancel/sweep/query/export (sweep service).
target_link_libraries(soilsweep PRIVATE soilsweep_worker soilsweep_db)
# fit/match/plot (fitting): laws, preprocessing, matching.
target_link_libraries(soilsweep PRIVATE soilsweep_fitting)
# diagnose/reproduce/export-soil: the analysis library; run_services.cpp plugs the worker's job runner and the
# scheduler client into it.
target_link_libraries(soilsweep PRIVATE soilsweep_analysis soilsweep_diagnose soilsweep_worker soilsweep_db)
install(TARGETS soilsweep RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/presets/ DESTINATION share/soilsweep/presets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/sweeps/ DESTINATION share/soilsweep/sweeps)
