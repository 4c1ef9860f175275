#pragma once
// The one way analysis reads simulated soils from a soil-response database: the stored runs of a
// filter (result row, job row, parsed spec, stored result, curve) and the one replicate rule
// (jobs whose specs differ only in numerics.seed are replicates of one soil; their curve is the
// replicate mean of ln p, k and n the means of ln k and n). diagnose, reproduce, match and plot
// all load through here.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "soilsweep/analysis/result.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::analysis {

// Opens a database; the error names the option (e.g. "--db soils.db: ...").
Result<db::Database> open_db(const std::string& option, const std::string& path, db::OpenMode mode);

// One stored result with everything the analyses read of it.
struct StoredRun {
  db::ResultView row;                 // axes, fit, porosity, counts
  db::JobRow job;                     // state, spec text, timings
  v1::SimSpec spec;                   // the job's canonical spec as stored
  bool has_spec = false;              // false when the stored spec text does not parse
  std::optional<v1::JobResult> result;  // the stored JobResult (with_result)
  std::vector<v1::TracePoint> trace;  // the stored trace (the one trace form from worker to db)
};
// Columns of a trace: sinkage (m) and pressure (Pa), in recording order.
std::vector<double> sinkages(const std::vector<v1::TracePoint>& trace);
std::vector<double> pressures(const std::vector<v1::TracePoint>& trace);
struct LoadOptions {
  bool fitted_only = true;   // only results with a usable fit (the stored fit_ok)
  bool with_result = false;  // also parse the stored JobResult
  bool with_curve = true;
  bool skip_diagnose_extensions = false;  // leave out jobs of diagnose's own sweeps ("diagnose-*")
  std::vector<std::int64_t> job_ids;      // only these jobs (empty: every job of the filter)
};
// Throws db::Error on a broken database; callers turn it into an Error naming their option.
std::vector<StoredRun> load_runs(db::Database& d, const db::ResultFilter& f, const LoadOptions& o);

// The same soil apart from the fields `clear` blanks (e.g. the plate diameter): equal canonical
// text once those fields, the name and the seed (replicates are one soil) are cleared in both.
std::string soil_key(v1::SimSpec s, bool clear_diameter = false, bool clear_grain = false, bool clear_box = false);
// Indices of `keys` grouped by equal key, groups in order of first appearance, indices ascending.
std::vector<std::vector<std::size_t>> replicate_groups(const std::vector<std::string>& keys);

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
// extension sweeps, "diagnose-*", are left out). Replicates are one soil: the curve is their
// replicate mean, k and n the means of ln k and n (the law of the mean ln p), `job` the first of
// `replicates`, and the spec the first one's.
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
  v1::SimSpec spec;
  bool has_spec = false;
};
std::vector<SimSoil> load_soils(db::Database& d);  // throws db::Error

// ln p of the soil at z: its curve inside the curve's range, else its power law.
double soil_ln_p(const SimSoil& s, double z);
// Standard error of the soil's replicate-mean ln p at z (sd over its seeds / sqrt(seeds)); NaN with
// one seed.
double soil_se_ln_p(const SimSoil& s, double z);

}  // namespace soilsweep::analysis
