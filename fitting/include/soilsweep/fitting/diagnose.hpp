#pragma once
// Diagnosis of measured bevameter data (issue 7, docs/diagnosis.md): which effects of the
// catalogue are in the data, with evidence, estimated parameters, cause and model extension,
// and what the extension gains. Pure numerics: this header knows nothing of files, databases
// or the DEM engine; the CLI (cli/cmd_diagnose.cpp) feeds it trials and simulated curves.
// SI units throughout (z in m, p in Pa); reported parameters carry their unit in the name.
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "soilsweep/fitting/diagnose_models.hpp"

namespace soilsweep::fitting::diagnose {

// One plate-sinkage trial, points in recording order, sinkage as recorded (the instrument's
// zero; the diagnosis does not re-zero, so a seating offset stays visible as z0).
struct Trial {
  std::string id;               // trial name, e.g. "lhs1.csv:(LHS 11_27) DATA10.TXT"
  double plate_diameter_m = 0;  // circular plate
  std::vector<double> z_m, p_pa;
};

// Catalogue ids, in report order.
inline const std::vector<std::string>& effect_ids() {
  static const std::vector<std::string> ids = {
      "seating_offset", "layered_bed",     "depth_gradient", "plate_size_effect",
      "particle_scale", "container_effect", "unload_reload",  "outliers"};
  return ids;
}

// A value in the evidence/parameters maps of the report.
using Value = std::variant<double, long, bool, std::string, std::vector<double>>;
struct Entry {
  std::string key;
  Value value;
};
struct Estimate {  // an effect parameter with its 95% interval (lo = hi = value when none)
  std::string name;  // with unit, e.g. "offset_mm", "interface_depth_m"
  double value = 0, lo = 0, hi = 0;
  bool has_interval = true;
};

struct Effect {
  std::string id;
  bool detected = false;
  bool evaluable = true;             // false: the data cannot show it (evidence says why)
  std::vector<Entry> evidence;       // test statistics, delta BIC, p-values, thresholds
  std::vector<Estimate> parameters;  // effect parameters with units in the names
  std::string cause;                 // the physical cause, one sentence
  std::string extension;             // the model extension that addresses it
  // Analysis-side gain against the measured data: error of the model without the extension
  // and with it, in `gain_metric` (e.g. "rmse_ln_p"); NaN when not evaluated.
  std::string gain_metric;
  double error_before = 0, error_after = 0;
};

// Tunable analysis constants; the defaults are the documented, justified thresholds
// (docs/diagnosis.md, "Thresholds"). Tests use the defaults.
struct Options {
  double window_fraction = 0.05;     // fit points with p >= this x the trial's peak pressure
  double spike_sigmas = 8.0;         // spike: deviation > this x robust step scale ...
  double spike_span_fraction = 0.1;  // ... and > this x the trial's sinkage span
  double unload_drop = 0.3;          // an unload excursion drops p by >= 30% of its start
  double delta_bic = 10.0;           // "very strong" evidence (Kass & Raftery 1995)
  double p_value = 1e-3;             // trial-level two-sided t-test level
  double min_offset_m = 0.25e-3;     // smallest seating offset reported (sensor resolution)
  double min_exponent_change = 0.3;  // smallest change of local exponent for layer/gradient
  int min_side_points = 5;           // points on each side of a knee
};

// Per-trial analysis products (the tests score these against the generator's truth).
struct TrialAnalysis {
  std::string id;
  double plate_diameter_m = 0;
  std::vector<double> z_m, p_pa;       // the trial's points, as given
  std::vector<size_t> spikes;          // indices into the trial's points
  std::vector<size_t> window;          // virgin-loading points used by the shape fits
  std::vector<UnloadBranch> unloads;   // unload-reload excursions
  ShapeFit naive;                      // Bernstein on the window, spikes left in (baseline)
  ShapeFit power;                      // Bernstein on the window, spikes removed
  std::vector<ShapeFit> shapes;        // every candidate shape model (same points)
  ShapeFit best;                       // of `shapes`, the model chosen for the data set
  ShapeFit robust;                     // `best` form refitted with Cauchy weights
};

// Plate-level laws fitted over all trials (plate_size_effect).
struct PlateLaw {
  bool ok = false;
  double n = 0, ln_k = 0;  // size-independent: ln p = ln_k + n ln z (one k, n for the soil)
  // size-dependent: ln p = ln_k0 + beta ln(b/b_ref) + n_sized ln z, b = plate radius
  double n_sized = 0, ln_k0 = 0, beta = 0, b_ref_m = 0;
  double predict_ln(double z_m, double radius_m, bool size_dependent) const;
};

struct Diagnosis {
  std::vector<Effect> effects;  // one per catalogue id, in effect_ids() order
  std::vector<TrialAnalysis> trials;
  std::string best_model;       // shape model chosen by summed BIC
  PlateLaw plate_law;
  // Wong unload-reload law k_u = k0 + Au z_u fitted over all unloading branches (NaN if none).
  double unload_k0_pa_per_m = std::numeric_limits<double>::quiet_NaN();
  double unload_au_pa_per_m2 = std::numeric_limits<double>::quiet_NaN();
  double shared_z_lo_m = 0, shared_z_hi_m = 0;  // depth range common to all trials
  // Overall: RMSE of ln p over all window points, plain Bernstein vs the chosen extended model.
  double rmse_lnp_baseline = 0, rmse_lnp_extended = 0;
  std::vector<std::string> notes;
  const Effect& effect(const std::string& id) const;  // throws std::out_of_range
};

// ---- against simulated soils (filled by the CLI from the database; plain data here) ----------
struct SimMatch {
  std::string job;           // database job id
  std::string label;         // swept values, for people
  double diameter_m = 0, k = 0, n = 0;  // k in N/m^(n+2)
  double eq6_rel = 0;        // paper Eq. 6 |area difference| / measured area
  double l2_log = 0;         // RMS of ln p difference over the shared depth range
};
struct SimulationReport {
  bool evaluated = false;
  std::string reason;                    // why not, when not evaluated
  std::string database;
  long soils = 0;                        // simulated results considered
  double measured_k = 0, measured_n = 0;  // measured Bernstein law (all trials of the plate matched)
  double match_diameter_m = 0;
  double z_lo_m = 0, z_hi_m = 0;         // depth range of the comparison
  std::vector<SimMatch> best_eq6, best_l2;
  // Remaining error of the best L2 match: ln(p_measured / p_simulated) at depths z.
  std::vector<double> profile_z_m, profile_ln_ratio;
  double db_n_min = 0, db_n_max = 0, db_k_min = 0, db_k_max = 0;
  std::vector<std::string> unreachable;  // measured features no simulated soil produces
};
struct GainRow {
  std::string effect, extension, spec_name, job;  // job: the first replicate's
  int replicates = 1;                              // seeds whose mean curve is compared (as the base soil's)
  double rmse_lnp_before = 0, rmse_lnp_after = 0;  // against the measured curve, shared range
  double eq6_before = 0, eq6_after = 0;            // relative Eq. 6 difference
  // The same metric on the held-out (smallest) plate, never used to choose or build the specs; NaN
  // with one plate size.
  double heldout_diameter_m = std::numeric_limits<double>::quiet_NaN();
  double heldout_before = std::numeric_limits<double>::quiet_NaN();
  double heldout_after = std::numeric_limits<double>::quiet_NaN();
};
struct GainReport {
  bool evaluated = false;
  std::string reason;
  std::string mode;  // "none", "local", "submit"
  std::vector<GainRow> rows;
  std::vector<std::string> notes;
};

// (The JSON and Markdown reports of a diagnosis are analysis/'s: soilsweep/analysis/diagnose.hpp.)

// Plate diameters of the trials rounded to 0.1 mm, sorted, distinct.
std::vector<double> plate_sizes(const std::vector<TrialAnalysis>& trials);

// Pressure on an unload-reload branch at sinkage z by Wong's law, p = p_u - (k0 + Au z_u)(z_u - z),
// clipped at zero.
double wong_unload_p(const UnloadBranch& b, double z_m, double k0, double au);

// The measured-data half: detectors on the trials alone.
Diagnosis diagnose_measured(const std::vector<Trial>& trials, const Options& opt = {});

// ---- simulation-side size detectors: particle_scale and container_effect ------------------------
// A series of simulated soils that differ only in grain size (sphere radius) or in box size, each
// compared with the measurement at one sinkage z_ref.
struct SizePoint {
  std::string job;
  double size_m = 0;    // sphere radius (particle_scale) or box side (container_effect)
  double ratio = 0;     // plate diameter / grain diameter, or box side / plate diameter
  double ln_p_ref = 0;  // simulated ln p at z_ref (p in Pa)
  double rmse_lnp = std::numeric_limits<double>::quiet_NaN();  // against the measured target
  // The simulation's own scatter: standard error of the replicate-mean ln p at z_ref (sd over the
  // soil's seeds / sqrt(seeds)); NaN with one seed.
  double se_ln_p_ref = std::numeric_limits<double>::quiet_NaN();
  int replicates = 1;
};
struct SizeSeries {
  std::string label;               // what the series' soils share, for people
  double plate_diameter_m = 0;
  bool contains_best_match = false;  // the best L2 match of the database is one of its soils
  std::vector<SizePoint> points;
};
struct SizeContext {
  double z_ref_m = 0;            // reference sinkage (geometric middle of the compared range)
  double measured_sd_ln_p = 0;   // across-trial sd of the measured ln p at z_ref
  int measured_trials = 0;
  long soils = 0;                // simulated soils in the database
  std::vector<double> sizes_m;   // distinct sizes in the database (for the not-evaluable reason)
};
// particle_scale (id "particle_scale", series over sphere radius) or container_effect (series over
// box side). Rule (docs/diagnosis.md): of the chosen series (the one holding the best match, else
// the longest), the two most converged soils (finest grains / largest boxes) must agree at z_ref
// within 1.96 x sqrt(se_meas^2 + se_1^2 + se_2^2): the measurement's standard error sd / sqrt(trials)
// and the two soils' replicate standard errors; detected when they do not. Without replicates (one
// seed per soil) the simulated terms are unknown and left out, which the evidence says.
Effect size_effect(const std::string& id, const std::vector<SizeSeries>& series, const SizeContext& ctx);

}  // namespace soilsweep::fitting::diagnose
