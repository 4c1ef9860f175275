#pragma once
// The database half of `soilsweep diagnose` (cmd_diagnose_sim.cpp): what the simulated soils get
// wrong against the measured data, and the extended simulations with their gain.
#include <string>

#include "soilsweep/fitting/diagnose.hpp"

namespace soilsweep::cli {

// Best simulated soils by Eq. 6 and L2, the remaining error profile, and the measured features
// no simulated soil produces. Errors opening the database end the command with one line.
void compare_with_database(const fitting::diagnose::Diagnosis& d, const std::string& db_path,
                           fitting::diagnose::SimulationReport& sim);

// Builds the extended SimSpecs of the detected effects from the best-matching simulated soil,
// runs them (mode "local": in this process, stored in the database; "submit": sent to the
// scheduler as one sweep each) and reports the gain in the same metrics.
void run_extensions(const fitting::diagnose::Diagnosis& d, const std::string& db_path, const std::string& mode,
                    const std::string& scheduler, int threads, const fitting::diagnose::SimulationReport& sim,
                    fitting::diagnose::GainReport& gain);

}  // namespace soilsweep::cli
