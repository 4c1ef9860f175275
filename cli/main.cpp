// soilsweep: build databases of DEM soft-soil models. See README.md.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"soilsweep: DEM bevameter sweeps, soil-response database, fitting and diagnosis"};
  app.set_version_flag("--version", std::string("soilsweep ") + SOILSWEEP_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  // Registration order is the order in --help.
  soilsweep::cli::register_run(app);
  soilsweep::cli::register_spec(app);
  soilsweep::cli::register_verify(app);
  soilsweep::cli::register_sweep_expand(app);
  soilsweep::cli::register_sweep(app);
  soilsweep::cli::register_scheduler(app);
  soilsweep::cli::register_worker(app);
  soilsweep::cli::register_submit(app);
  soilsweep::cli::register_status(app);
  soilsweep::cli::register_cancel(app);
  soilsweep::cli::register_query(app);
  soilsweep::cli::register_export(app);
  soilsweep::cli::register_export_soil(app);
  soilsweep::cli::register_diagnose(app);
  soilsweep::cli::register_calibrate(app);
  soilsweep::cli::register_fit(app);
  soilsweep::cli::register_match(app);
  soilsweep::cli::register_plot(app);
  soilsweep::cli::register_reproduce(app);
  soilsweep::cli::register_keygen(app);
  soilsweep::cli::register_health(app);
  soilsweep::cli::register_backup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return soilsweep::cli::usage_exit_code(app, app.exit(e));
  } catch (const soilsweep::cli::ExitCode& e) {
    return e.code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "soilsweep: %s\n", e.what());
    return 1;
  }
  return 0;
}
