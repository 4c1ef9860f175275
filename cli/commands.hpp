#pragma once
// Every command of the soilsweep binary registers itself here (one file per command).
#include <CLI/CLI.hpp>

namespace soilsweep::cli {
// Registration functions; add one line per command (keep alphabetical).
void register_spec(CLI::App& app);
void register_sweep_expand(CLI::App& app);
}  // namespace soilsweep::cli
