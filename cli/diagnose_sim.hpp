#pragma once
// The database half of `soilsweep diagnose`: what the simulated soils get wrong against the measured
// data (cmd_diagnose_sim.cpp), the simulation-side size detectors particle_scale and container_effect
// (cmd_diagnose_sizes.cpp), and the extended simulations with their gain (cmd_diagnose_extend.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include "soilsweep/db/database.hpp"
#include "soilsweep/fitting/diagnose.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::cli {

// Best simulated soils by Eq. 6 and L2, the remaining error profile, the measured features no
// simulated soil produces, and particle_scale / container_effect from the database's grain- and
// box-size series (they replace the "not evaluable" entries of `d`). Errors opening the database end
// the command with one line.
void compare_with_database(fitting::diagnose::Diagnosis& d, const std::string& db_path,
                           fitting::diagnose::SimulationReport& sim);

// Builds the extended SimSpecs of the detected effects from the best-matching simulated soil,
// runs them (mode "local": in this process, stored in the database; "submit": sent to the
// scheduler as one sweep each; stored results are reused in both modes) and reports the gain in the
// same metrics, on the matched plate and on the held-out plate.
void run_extensions(const fitting::diagnose::Diagnosis& d, const std::string& db_path, const std::string& mode,
                    const std::string& scheduler, int threads, const fitting::diagnose::SimulationReport& sim,
                    fitting::diagnose::GainReport& gain);

namespace diag {

// A simulated curve as a function: recording order, points that deepen the sinkage, p > 0.
struct Curve {
  std::vector<double> z, lp;
  double ln_p(double zz) const;  // NaN outside the curve's range
};
Curve make_curve(const std::vector<double>& z, const std::vector<double>& p);

// The replicate mean of one soil's curves (the same spec run with different seeds): at every
// recorded sinkage of any replicate inside the range all of them cover, p = exp(mean ln p). A DEM
// bed of a few hundred grains scatters by ~0.5 in ln p from seed to seed, so one run cannot show
// the gain of an extension; the mean of N seeds scatters sqrt(N) times less. One curve is returned
// as recorded.
void replicate_mean(const std::vector<std::vector<double>>& zs, const std::vector<std::vector<double>>& ps,
                    std::vector<double>& z, std::vector<double>& p);

// One simulated soil of the database with its curve and stored spec (jobs of diagnose's own
// extension sweeps, "diagnose-*", are left out). Jobs whose specs differ only in numerics.seed are
// replicates of one soil: the curve is their replicate mean, k and n the means of ln k and n (the
// law of the mean ln p), `job` the first of `replicates`, and the spec the first one's.
struct SimSoil {
  std::int64_t job = 0;
  std::vector<std::int64_t> replicates;  // job ids, ascending
  std::vector<std::uint64_t> seeds;      // their seeds, in the same order
  std::string label;
  double diameter_m = 0, k = 0, n = 0;
  std::vector<double> z, p;
  Curve curve;
  // Each replicate's own curve and law (for the simulated scatter; one entry with one seed).
  struct Replicate {
    Curve curve;
    double k = 0, n = 0;
  };
  std::vector<Replicate> replicate_fits;
  v1::SimSpec spec;  // the job's canonical spec as stored
  bool has_spec = false;
};
std::vector<SimSoil> load_soils(db::Database& d);

// ln p of the soil at z: its curve inside the curve's range, else its power law.
double soil_ln_p(const SimSoil& s, double z);
// Standard error of the soil's replicate-mean ln p at z (sd over its seeds / sqrt(seeds)); NaN with
// one seed.
double soil_se_ln_p(const SimSoil& s, double z);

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

// The same soil apart from the fields `clear` blanks (e.g. the plate diameter): equal canonical
// text once those fields and the seed (replicates are one soil) are cleared in both.
std::string soil_key(v1::SimSpec s, bool clear_diameter, bool clear_grain, bool clear_box);

db::Database open_db(const std::string& path, db::OpenMode mode);

// Simulation-side particle_scale and container_effect (cmd_diagnose_sizes.cpp).
void size_effects(fitting::diagnose::Diagnosis& d, const std::vector<SimSoil>& soils, const Target& t,
                  double sim_diameter_m, const std::string& best_job);

}  // namespace diag
}  // namespace soilsweep::cli
