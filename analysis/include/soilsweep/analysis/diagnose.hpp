#pragma once
// The database half of `soilsweep diagnose` (docs/diagnosis.md): what the simulated soils get
// wrong against the measured data (compare.cpp), the simulation-side size detectors particle_scale
// and container_effect (sizes.cpp), the extended simulations built per detected effect
// (extensions.cpp, a table from effect id to builder) and their gain (gain.cpp). Running a
// simulation is the caller's: a RunService (run_service.hpp) plugged in by cli/.
#include <string>
#include <vector>

#include "soilsweep/analysis/json.hpp"
#include "soilsweep/analysis/result.hpp"
#include "soilsweep/analysis/run_service.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/fitting/diagnose.hpp"

namespace soilsweep::analysis {

// What `soilsweep diagnose` is asked.
struct DiagnoseRequest {
  std::vector<std::string> files;  // measured curve CSVs of one soil
  std::string db;                  // the soil-response database; empty: the measured-data half only
  std::string extend = "none";     // none | local | submit (the RunService runs or submits)
};
struct DiagnoseOutcome {
  fitting::diagnose::Diagnosis diagnosis;
  fitting::diagnose::SimulationReport sim;
  fitting::diagnose::GainReport gain;
};
// The whole diagnosis: the measured files, the database comparison and (extend != none, with
// `runs`) the extension runs and their gain. Errors name the file or option.
Result<DiagnoseOutcome> diagnose(const DiagnoseRequest& req, RunService* runs);

// The stable JSON document of `soilsweep diagnose --json` (schema in docs/diagnosis.md; numbers to
// 6 significant digits) and the same content as a Markdown report (`--report out.md`).
Json diagnosis_json(const DiagnoseOutcome& out, const std::vector<std::string>& files);
std::string diagnosis_markdown(const DiagnoseOutcome& out, const std::vector<std::string>& files);

// The measured trials of the files (plate diameters required).
Result<std::vector<fitting::diagnose::Trial>> read_trials(const std::vector<std::string>& files);

// Best simulated soils by Eq. 6 and L2, the remaining error profile, the measured features no
// simulated soil produces, and particle_scale / container_effect from the database's grain- and
// box-size series (they replace the "not evaluable" entries of `d`).
Status compare_with_database(fitting::diagnose::Diagnosis& d, const std::string& db_path,
                             fitting::diagnose::SimulationReport& sim);

// Builds the extended SimSpecs of the detected effects from the best-matching simulated soil, has
// `runs` run or submit them (stored results are reused) and reports the gain in the same metrics,
// on the matched plate and on the held-out plate.
Status run_extensions(const fitting::diagnose::Diagnosis& d, const std::string& db_path, RunService& runs,
                      const fitting::diagnose::SimulationReport& sim, fitting::diagnose::GainReport& gain);

// The measured curve of one plate: mean over its trials of ln p of their chosen (robust) shape
// model on a log grid over the depth range at least half of them cover, and its Bernstein law.
struct Target {
  double diameter_m = 0, lo = 0, hi = 0, k = 0, n = 0;
  std::vector<double> z, lp;
  // Across-trial scatter at z_ref = sqrt(lo hi): sd of the trials' ln p and the trial count.
  double sd_ln_p_ref = 0;
  int trials = 0;
};
Target measured_target(const fitting::diagnose::Diagnosis& d, double diameter);

// RMS of ln p (target - simulated) over the target grid inside [lo, hi] and the curve's range.
double rmse_lnp(const Target& t, const Curve& c, double lo, double hi);
// Relative Eq. 6 difference of the power law (k, n) against the target's law over its range.
double eq6_rel(const Target& t, double k, double n);

// Simulation-side particle_scale and container_effect (sizes.cpp).
void size_effects(fitting::diagnose::Diagnosis& d, const std::vector<SimSoil>& soils, const Target& t,
                  double sim_diameter_m, const std::string& best_job);

}  // namespace soilsweep::analysis
