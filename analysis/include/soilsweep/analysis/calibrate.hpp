#pragma once
// Calibration (`soilsweep calibrate`, docs/calibration.md): from a target pressure-sinkage response
// (a measured curve file, a law p = k z^n on a plate, or Bekker kc, kphi, n on several plates) to
// the DEM soil of a calibration sweep that reproduces it, in far fewer simulations than the grid.
//
// The design space is a sweep file: its base (preset + overrides) holds the fixed values, each axis
// other than the plate diameter is a calibrated parameter whose listed values are the lattice the
// search moves on (so the paper's grid, or a finer one, and the catalogue's stored results share
// job keys). The misfit of a lattice point is the L2 log-pressure distance of `match` between the
// simulated and the target curve, RMS over the target's plates (replicate mean over seeds). The
// search: any stored results of lattice points (the catalogue), a maximin Latin hypercube, then
// batches chosen by expected improvement on a Gaussian-process surrogate of the misfit (kriging
// believer: each pick is added at its predicted mean before the next), each batch as large as the
// idle workers allow. The surrogate is composite: one GP (fitted ARD length scales and noise) per
// response feature, ln p at kSurrogateDepths depths of each target plate, and the misfit of a
// candidate is computed from the predicted features (its distribution by common random draws), so
// the surrogate keeps the structure of the L2 distance instead of fitting its cone; 
// it stops when the expected improvement falls below the tolerance (the
// target's own scatter in ln p) or the run budget is spent. Every point is a sweep submitted to a
// scheduler through a BatchRuns that cli/ plugs in (a running scheduler, or the embedded one).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "soilsweep/analysis/result.hpp"
#include "soilsweep/analysis/run_service.hpp"
#include "soilsweep/fitting/surrogate.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::analysis::calibrate {

// ---- design space -------------------------------------------------------------------------------
struct Axis {
  std::string path;                // SimSpec field path, e.g. "material.static_friction"
  std::vector<std::string> texts;  // the lattice values as written, ascending by value
  std::vector<double> values;
  double lo = 0, hi = 0;
  double unit(size_t i) const { return hi > lo ? (values[i] - lo) / (hi - lo) : 0.0; }
};

struct Space {
  std::string sweep_name;           // the calibration sweep's name
  std::string where;                // the file, for messages
  v1::SimSpec base;                 // resolved (preset + overrides)
  std::vector<Axis> axes;           // the calibrated axes (not the plate diameter)
  std::vector<std::string> plates;  // the sweep's bevameter.diameter_m values, if it has that axis
  std::vector<std::uint64_t> seeds; // replicate seeds (empty: the base seed)
  std::size_t lattice_size() const;
};
// From a resolved SweepSpec (base complete, as cli/ resolves it). Every lattice value is checked
// against the spec's valid ranges; errors name `where`, the axis and the value.
Result<Space> make_space(const v1::SweepSpec& resolved, const std::string& where);

// A lattice point: one value index per axis.
using Point = std::vector<int>;

// ---- target -------------------------------------------------------------------------------------
struct TargetPlate {
  double diameter_m = 0;
  std::string diameter_text;        // as set on the spec
  double k = 0, n = 0;              // its Bernstein law, SI (k in N/m^(n+2))
  std::vector<double> z, p;         // the curve matched (measured average, or the law sampled)
  double scatter = 0;               // standard error of its ln p (0 for a law)
};
struct Target {
  std::string source, kind;         // kind: "measured", "law", "bekker"
  std::vector<TargetPlate> plates;
  double scatter = 0;               // RMS over plates of their scatter
  double kc = 0, kphi = 0;          // bekker: the given moduli, SI
};
// plates: which measured plates to use (empty: all); errors name the file or option.
Result<Target> target_from_measured(const std::string& csv, const std::vector<double>& plates);
Result<Target> target_from_law(double k_si, double n, double plate_m, double z_max_m);
Result<Target> target_from_bekker(double kc_si, double kphi_si, double n, const std::vector<double>& plates_m,
                                  double z_max_m);
// The deepest sinkage the space's base spec reaches (penetration travel less the start gap), m.
double penetration_depth_m(const v1::SimSpec& s);

// L2 log-pressure distance (fitting::match, rule l2_log) of a simulated curve from a target plate
// over the target's depth range; NaN when they share no depth range.
double plate_misfit(const TargetPlate& t, const std::vector<double>& z, const std::vector<double>& p);

// ---- running the simulations --------------------------------------------------------------------
// One lattice point as the scheduler runs it: a sweep whose base is the point's spec and whose one
// axis is the target's plates (with the space's seeds); its jobs, plates x seeds, plate slowest.
struct PointRequest {
  Point point;
  v1::SweepSpec sweep;
  std::vector<RunRequest> jobs;
};
PointRequest point_request(const Space& s, const Target& t, const Point& p, const std::string& engine_version);

struct JobOutcome {
  enum class State { Done, Failed, Missing };
  State state = State::Missing;
  std::string error;                // Failed
  v1::JobResult result;             // Done, with its trace
  bool reused = false;              // Done: stored before this calibration asked for it
  bool own = false;                 // reused: stored by this calibration's own soil sweeps (an earlier
                                    // run of it, or another target on the same plates): counts
                                    // against the budget, unlike the catalogue of other sweeps
};

class BatchRuns {
 public:
  virtual ~BatchRuns() = default;
  virtual std::string engine_version() const = 0;
  // Jobs the workers could start now (at least 1).
  virtual int free_slots() = 0;
  // The stored outcomes of these jobs; nothing is run (Missing: not stored).
  virtual Result<std::vector<JobOutcome>> stored(const std::vector<RunRequest>& jobs) = 0;
  // Submits the points and waits until each of their jobs is done or failed; outcomes per point in
  // job order. `waiting(done, total)` is called while it waits. An Error ends the calibration (code
  // 130 when interrupted: nothing is lost, a rerun resumes from the stored results).
  virtual Result<std::vector<std::vector<JobOutcome>>> run(const std::vector<PointRequest>& points,
                                                           const std::function<void(int, int)>& waiting) = 0;
};

// ---- the search ---------------------------------------------------------------------------------
struct Options {
  int budget = 30;          // simulations the search may use: runs, failed runs, and soils stored by
                            // its own soil sweeps (an earlier, interrupted run); other sweeps'
                            // stored soils (the catalogue) are free
  int initial = 0;          // Latin-hypercube points (0: axes + 3)
  double tolerance = -1;    // stop when the expected improvement is below this (< 0: the target's
                            // scatter; a law has none: only the budget stops it; 0: never)
  int max_batch = 0;        // points per batch at most (0: free slots / jobs per point)
  std::uint64_t seed = 1;   // of the Latin hypercube
  double sim_noise = 0.05;  // the smallest seed-to-seed scatter of one simulation's ln p the surrogate
                            // assumes (its noise floor): a few soils cannot tell noise from signal,
                            // and a surrogate that interpolates single-seed runs is overconfident
  std::size_t max_lattice = 2000000;
};
inline constexpr int kSurrogateDepths = 8;       // features per plate

struct Evaluation {
  Point point;
  std::vector<double> values;         // axis values
  double misfit = 0;                  // NaN when failed
  std::vector<double> plate_misfits;
  std::vector<double> plate_k, plate_n;  // per plate: mean ln k and n of its jobs' fits (SI)
  std::vector<std::vector<double>> plate_z, plate_p;  // per plate: the replicate-mean curve (m, Pa)
  std::vector<double> features;       // ln p at the surrogate's depths, plate by plate
  std::vector<std::string> job_keys;
  bool failed = false, reused = false;
  std::string error;
  int batch = 0;                      // 0: catalogue, 1: Latin hypercube, 2...: expected improvement
  double expected_improvement = 0;    // when proposed (batches >= 2)
};

struct AxisVerdict {
  std::string path;
  double best = 0;                    // the best soil's value
  double lo = 0, hi = 0;              // range of the lattice values consistent with the data
  bool determined = false;            // the consistent range is < 75 % of the axis
  double sensitivity = 0;             // range of the predicted misfit (ln p) along this axis alone,
                                      // the other axes at the best soil's values
};

struct Progress {
  std::string phase;                  // "catalogue", "initial design", "batch N", "waiting"
  int runs_new = 0, runs_reused = 0, runs_failed = 0, points = 0;
  double best_misfit = 0, expected_improvement = 0;
  int waiting_done = 0, waiting_total = 0;
};

struct Report {
  Target target;
  std::vector<std::string> axis_paths;
  std::vector<Evaluation> evaluations;  // in the order they were evaluated
  int best = -1;                        // index into evaluations
  int runs_new = 0, runs_reused = 0, runs_failed = 0;
  int runs_reused_own = 0;              // of runs_reused: stored by this calibration's soil sweeps
  int jobs_per_point = 0;
  double tolerance = 0;
  double last_expected_improvement = 0;
  std::string stop_reason;
  std::vector<AxisVerdict> axes;
  double region_threshold = 0;          // misfit below which a soil is consistent with the data
  std::size_t region_points = 0, lattice_points = 0;
  double noise_sd = 0;                  // the surrogate's observation noise (ln p)
  std::vector<std::string> warnings;
};

Result<Report> calibrate(const Space& s, const Target& t, BatchRuns& runs, const Options& o,
                         const std::function<void(const Progress&)>& progress = {});

// ---- the surrogate ------------------------------------------------------------------------------
// The search's composite surrogate, public so that a tool can ask it what the search believed (the
// benchmark's diagnosis, bench/calibrate_replay.cpp): one GP per feature (ln p at kSurrogateDepths
// depths of each target plate) with shared hyperparameters, the misfit of a soil from its predicted
// features, and its expected improvement by common random draws.
class Surrogate {
 public:
  Surrogate(const Space& s, const Target& t, const Options& o);
  // The features of a soil from its per-plate replicate-mean curves (z m, p Pa) and laws (k SI, n):
  // ln p at the depths, the law beyond the curve.
  std::vector<double> features(const std::vector<std::vector<double>>& z, const std::vector<std::vector<double>>& p,
                               const std::vector<double>& k, const std::vector<double>& n) const;
  // Fits the GPs to the successful evaluations; false (and unusable) with fewer than 3.
  bool fit(const std::vector<Evaluation>& evals);
  struct Prediction {
    double mean = 0, lower = 0, ei = 0;  // plug-in misfit, its bound with features 2 sd nearer, EI below `best`
    std::vector<double> feature_mean, feature_sd;
  };
  Prediction predict(const Point& p, double best) const;
  double incumbent() const;  // the best plug-in misfit at a fitted soil
  void believe(const Point& p);  // adds the soil at its predicted features (the kriging believer)
  double noise_sd() const;       // RMS over the features of the fitted observation noise, ln p
  const std::vector<double>& target_features() const { return target_lp_; }
  const std::vector<fitting::GaussianProcess>& gps() const { return gps_; }

 private:
  Eigen::VectorXd unit(const Point& p) const;
  const Space* s_;
  double noise_floor_var_ = 0;
  std::vector<std::vector<double>> depths_;  // per plate
  std::vector<double> target_lp_;            // target ln p at the depths, plate by plate
  static constexpr int kDraws = 64;
  std::vector<double> draws_;                // kDraws x features standard normals
  std::vector<Eigen::VectorXd> xs_;
  std::vector<std::vector<double>> ys_;      // per feature
  std::vector<fitting::GaussianProcess> gps_;
};

// ---- reports ------------------------------------------------------------------------------------
// The terminal report: the best soil, the curve against the target per plate, the consistent region
// (axes the data do not determine are named), the simulations used and why the search stopped.
std::string report_text(const Report& r);
// The --json document (docs/calibration.md).
std::string report_json(const Report& r);
// gnuplot data and script of the best soil's curves against the target (like `soilsweep plot`);
// returns the script's path. Run it with analysis/gnuplot.hpp.
std::string write_plot(const Report& r, const std::string& png, const std::string& stem);

}  // namespace soilsweep::analysis::calibrate
