#pragma once
// Every command of the soilsweep binary registers itself here (one file per command).
#include <CLI/CLI.hpp>

namespace soilsweep::cli {
// Registration functions; add one line per command (keep alphabetical).
void register_backup(CLI::App& app);
void register_calibrate(CLI::App& app);
void register_cancel(CLI::App& app);
void register_diagnose(CLI::App& app);
void register_export(CLI::App& app);
void register_export_soil(CLI::App& app);
void register_fit(CLI::App& app);
void register_health(CLI::App& app);
void register_keygen(CLI::App& app);
void register_match(CLI::App& app);
void register_plot(CLI::App& app);
void register_query(CLI::App& app);
void register_reproduce(CLI::App& app);
void register_run(CLI::App& app);
void register_scheduler(CLI::App& app);
void register_spec(CLI::App& app);
void register_verify(CLI::App& app);
void register_status(CLI::App& app);
void register_submit(CLI::App& app);
void register_sweep(CLI::App& app);
void register_sweep_expand(CLI::App& app);
void register_worker(CLI::App& app);

// The `sweep` command is shared: `sweep expand FILE` (cmd_sweep_expand.cpp) and
// `sweep SWEEP --workers N --db FILE` (the embedded service). Both get the same CLI::App from here.
// The parent's callback also runs after `sweep expand`: it must return at once when
// `app.got_subcommand("expand")`.
CLI::App& sweep_command(CLI::App& app);

// The exit status of a command-line parse error (`cli11_code`, what CLI::App::exit returned): 2 for
// the commands that follow the usage-error convention (export-soil), CLI11's own code for the others.
inline int usage_exit_code(const CLI::App& app, int cli11_code) {
  return cli11_code != 0 && app.got_subcommand("export-soil") ? 2 : cli11_code;
}
}  // namespace soilsweep::cli
