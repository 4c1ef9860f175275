#pragma once
// `soilsweep reproduce`: the paper reproduction document from a soil-response database. The one
// entry point is reproduce() (reproduce.cpp: data loading, figure plan, matching, claims); its
// figures are in reproduce_figures.cpp (gnuplot), its Markdown writer in reproduce_report.cpp, the
// fidelity table and likely reasons in reproduce_reasons.cpp, the fidelity study in
// reproduce_fidelity.cpp.
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "soilsweep/analysis/result.hpp"
#include "soilsweep/fitting/paper_claims.hpp"
#include "soilsweep/fitting/trends.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::analysis::reproduce {

// One stored result of the sweep with what the document needs from its job and its JobResult.
struct Job {
  fitting::GridSoil soil;  // axis values, fit, porosity (one replicate)
  std::int64_t job_id = 0;
  std::string job_key;
  std::uint64_t seed = 0;
  v1::SimSpec spec;        // the resolved spec the job ran
  std::string soil_key;    // analysis::soil_key(spec): replicates share it
  double porosity_mass_based = 0;
  std::int64_t spheres = 0, particles = 0, steps = 0;
  double dt_s = 0, wall_s = 0, sphere_steps_per_s = 0;
  // JobResult: the sphere-steps this job computed and those of the prepared bed it started from
  // (0 when the result predates bed reuse: then spheres x steps), "none"/"settled"/"precompressed".
  std::int64_t sphere_steps = 0, sphere_steps_reused = 0;
  std::string reused_bed;
  std::string worker_id;
  double started_at = 0, finished_at = 0;
};

// A job's stored trace, the points with sinkage >= 0.
using Curve = std::vector<v1::TracePoint>;

// One figure in the layout of the paper's Figures 10-13.
struct Figure {
  int paper_number = 0;          // 10..13
  double precompression_m = 0;   // the sweep's level used
  double diameter_m = 0;
  double paper_precompression_m = 0, paper_diameter_m = 0;  // what the paper's figure shows
  std::vector<double> frictions, pull_offs;                 // rows (down), columns (across)
  std::vector<std::vector<const Job*>> panels;              // [row][col], nullptr = no result
  std::string png, script, data;                            // paths written
};

// The Figure 14 match (Eq. 6 and L2 on the plate nearest 0.4 m).
struct FieldMatch {
  double diameter_m = 0, z_lo_m = 0, z_hi_m = 0;
  std::size_t considered = 0;
  const Job* eq6 = nullptr;
  const Job* l2 = nullptr;
  double eq6_rel = 0, l2_log_of_eq6 = 0, eq6_rel_of_l2 = 0, l2_log = 0;
  std::string message;  // when no match could be made
  std::string png;
};

// The fidelity study (--fidelity-db, reproduce_fidelity.cpp): sweeps named fidelity-* that rerun a
// few grid points with one coarsening of the sweep's preset put back to the paper's value; the
// sweep fidelity-reference runs them as they are.
struct FidelityPoint {
  std::string variant;             // sweep name without "fidelity-"
  std::string job_key;
  double friction = 0, pull_off = 0, precompression = 0, diameter = 0;
  bool done = false, fit_ok = false;
  std::string failure;             // the job's last error or the fit's message
  double k_si = NAN, k_lo_si = NAN, k_hi_si = NAN, n = NAN, porosity = NAN, r2 = NAN;
  double p_ref_pa = NAN;           // the fitted law at the study's reference sinkage
  double wall_s = 0, sphere_steps = 0;
  std::int64_t spheres = 0;
  std::map<std::string, std::string> fields;  // leaf fields of the resolved spec, by path
};
struct FidelityStudy {
  std::string db_path;
  double z_ref_m = 0.05;           // sinkage at which the laws are compared
  std::vector<FidelityPoint> points;
};

// One paper-fidelity job as `bench/paper_job --json` measured it (bench/README.md "paper-job"): the
// library's settled bed, the pre-compression and each plate's penetration, wall seconds on `threads`
// threads of a `cores`-core machine. A reused bed's stages count at what they cost when made.
struct PaperJob {
  struct Plate {
    double diameter_m = 0, penetration_s = 0, sphere_steps = 0, rate = 0, k_kn = 0, n = 0;
    std::int64_t spheres = 0;
    std::string reused_bed;
  };
  struct Stage {
    double plate_m = 0, sim_s = 0, wall_s = 0;
    std::int64_t steps = 0;
    std::string name;
    bool rest_stage = false, at_rest = false;
  };
  std::string path, preset, engine, measured_at;
  int threads = 0, cores = 0;
  bool complete = false;          // every plate asked for ran
  double library_bed_s = 0, precompression_s = 0, job_s = 0;
  std::vector<Plate> plates;
  std::vector<Stage> stages;      // of every plate's run, in order
};
struct Inputs {
  std::string db_path, sweep, out_path, figures_dir, paper_preset_name;
  std::string command;  // the one command that regenerates the document
  int job_threads = 0;  // --job-threads: threads per job where the specs say 0 (the worker's --threads); 0 = unknown
  int total_jobs = 0, failed_jobs = 0, unfinished_jobs = 0;
  double sweep_created_at = 0, sweep_finished_at = 0;
  std::vector<Job> jobs;                   // results of the sweep
  std::map<std::int64_t, Curve> curves;    // stored curve of each job, by job id
  std::vector<fitting::GridSoil> results;  // one per job (replicates separate)
  std::vector<fitting::GridSoil> soils;    // replicates averaged
  double z_ref_m = 0;                      // reference sinkage of the stiffness measure
  std::vector<fitting::Claim> claims;
  std::vector<Figure> figures;
  std::string figure_note;                 // how the pre-compression / diameter levels were chosen
  FieldMatch match;
  v1::SimSpec paper_preset;
  bool figures_made = false;
  std::string figures_problem;             // why figures are missing (no gnuplot, --no-figures)
  FidelityStudy study;                     // empty without --fidelity-db
  std::optional<PaperJob> paper_job;       // --paper-job: the measured paper-fidelity job
};

// Reads a paper_job --json file; errors name the file and the field.
Result<PaperJob> load_paper_job(const std::string& path);
// The cost section's measured paper-fidelity job and the sweep it projects (empty without one).
std::string render_paper_job(const Inputs& in);

// What `soilsweep reproduce` is asked.
struct Request {
  std::string db, sweep, out = "docs/reproduction.md", figures = "docs/reproduction", preset = "paper";
  std::string fidelity_db;
  std::string paper_job;  // --paper-job: a bench/paper_job --json measurement for the cost section
  double zmax = 0.1;
  int job_threads = 0;
  bool no_figures = false;
};
struct Outcome {
  std::string sweep;
  std::size_t results = 0;
  int agree = 0, differ = 0;
  bool figures_made = false;
  std::string figures_problem;
  int exit_code = 0;  // 2 when the figures could not be made (the document is written all the same)
};
// Loads the sweep, makes the figures and writes the document. Errors name the option.
Result<Outcome> reproduce(const Request& req);

// Reads the fidelity-* sweeps of `db_path` (one-line error on a bad database).
Result<FidelityStudy> load_fidelity_study(const std::string& db_path);
// Section "Coarse against higher fidelity" (empty string when there is no study).
std::string render_fidelity_study(const Inputs& in);
// What the study measured for the variants that change the spec field `field` (dotted path), as one
// sentence to append to a hypothesis; empty when no variant changes it.
std::string fidelity_evidence(const Inputs& in, const std::string& field);

// The sweep's fidelity against the paper preset, read from the stored specs (reproduce_reasons.cpp).
struct FidelityRow {
  std::string what, unit;
  double sweep = 0, paper = 0;  // NaN when not applicable
  bool varies = false;          // the value differs between the sweep's jobs
  std::string sweep_text, paper_text;  // for non-numeric rows (enums)
  bool differs() const;
};
struct Fidelity {
  std::vector<FidelityRow> rows;
  double radius_m = 0, paper_radius_m = 0, spacing_ratio = 0;
  double plate_per_particle = 0, paper_plate_per_particle = 0;  // largest plate / particle length
  double box_per_plate = 0, paper_box_per_plate = 0;            // box width / largest plate
  double depth_per_plate = 0, paper_depth_per_plate = 0;        // trimmed bed height / largest plate
  double travel_m = 0, paper_travel_m = 0;                      // plate speed x penetration time
  double speed_m_s = 0, paper_speed_m_s = 0;
  double dt_fraction = 0, paper_dt_fraction = 0;                // dt / Rayleigh time
  int replicates = 1;
  std::string damping, tangential, coulomb, rolling = "EDEM standard (engine)";
  bool wall_same_as_particles = true;
  double porosity_mass_min = 0, porosity_mass_max = 0;
};
Fidelity fidelity_of(const Inputs& in);

// Hypotheses for a claim that differs, each with the test that would decide it.
std::vector<std::string> likely_reasons(const fitting::Claim& c, const Fidelity& f, const Inputs& in);

// Measured cost of the sweep and the projection of the full paper sweep.
struct Cost {
  int jobs = 0, workers = 0, threads_per_job = 1;
  bool threads_known = true;
  double wall_mean_s = 0, wall_median_s = 0, wall_min_s = 0, wall_max_s = 0, wall_sum_s = 0;
  double spheres_mean = 0, steps_mean = 0, sphere_steps_mean = 0, sphere_steps_sum = 0;
  double sphere_steps_independent_sum = 0;  // the same runs each from scratch (computed + reused)
  int from_scratch = 0, from_settled = 0, from_precompressed = 0;
  double rate_median = 0, rate_min = 0, rate_max = 0;  // sphere-steps per second per job
  double elapsed_s = 0;                                 // sweep created -> finished (or first start -> last end)
  // Paper preset projection.
  double paper_spheres = 0, paper_spheres_lo = 0, paper_spheres_hi = 0, porosity_used = 0;
  double paper_spheres_scaled = 0;  // the sweep's spheres per bed volume, scaled by (r / r_paper)^3
  double paper_dt_s = 0, paper_steps = 0, paper_setup_steps = 0, paper_sphere_steps = 0;
  double paper_job_core_h = 0, paper_sweep_core_h = 0, paper_sweep_core_h_reuse = 0;
  int paper_jobs = 0;
  double measured_steps_ratio = 0;  // the sweep's steps / ((setup + duration) / dt)
};
Cost cost_of(const Inputs& in);
inline constexpr int kNodeCores = 32;  // cores of the reference cluster node in the projection table

// Stored curve of a job (sinkage >= 0), read once by the command.
const Curve& curve_of(const Inputs& in, std::int64_t job_id);

// Writes every figure's data and script and runs gnuplot; false (with in.figures_problem) when
// gnuplot is missing or fails. Paths are stored in the figures.
bool write_figures(Inputs& in);

// The Markdown document.
std::string render_report(const Inputs& in);

// printf into a string (up to 1 kB), and a duration in s / min / h, for the document writers.
std::string f(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string hours(double s);

}  // namespace soilsweep::analysis::reproduce
