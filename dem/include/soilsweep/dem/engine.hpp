#pragma once
// Public face of the DEM engine: run the virtual bevameter for one Config.
// The engine knows nothing of networks, databases or Protobuf. Progress is published through
// atomics that the caller reads from another thread; cancellation is a flag the engine polls.
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "soilsweep/dem/config.hpp"

namespace soilsweep::dem {

// A run that cannot proceed (invalid config, time step above the stability limit, blow-up).
// `what()` is one line naming the step / particle / field.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// Thrown when Control::cancel was set.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Stage : int { Fill = 0, Settle = 1, Trim = 2, Precompress = 3, Penetrate = 4, Done = 5 };
const char* stage_name(Stage s);

struct Progress {
  std::atomic<int> stage{0};               // a Stage
  std::atomic<double> sim_time_s{0};       // simulated time so far
  std::atomic<double> total_time_s{0};     // expected simulated time of the whole run
  std::atomic<std::int64_t> steps{0};
  std::atomic<double> sphere_steps_per_s{0};
};

// Prepared beds kept for reuse across runs (issue 8 item 4; DESIGN.md "Bed reuse"). The caller owns
// the storage and chooses the keys; equal keys must mean equal inputs of that stage (the worker hashes
// the part of the spec a stage depends on, with the seed, thread count and engine version).
class BedStore {
 public:
  virtual ~BedStore() = default;
  virtual bool load(const std::string& key, std::string& bytes) = 0;  // false: not held
  virtual void store(const std::string& key, const std::string& bytes) = 0;
  virtual void discard(const std::string& key) = 0;  // a held checkpoint that did not load
};
struct BedReuse {
  BedStore* store = nullptr;
  std::string settled_key;        // fill + settle + trim + relax; empty: not reused
  std::string precompressed_key;  // + pre-compression and withdrawal; empty: not reused
  bool load = true;               // false: only store (used after a checkpoint failed to load)
};

struct Control {
  const std::atomic<bool>* cancel = nullptr;  // polled between steps
  Progress* progress = nullptr;               // written by the engine
  const BedReuse* beds = nullptr;             // optional bed checkpoints
};

struct TraceSample {
  double t_s, plate_z_m, force_n, pressure_pa, sinkage_m;
};

// One stage of the procedure (PHYSICS.md 13): its cost, whether it ended at rest, and the overlap
// statistics of its contacts (PHYSICS.md 3.8).
struct StageReport {
  std::string name;              // "settle", "compress", "rest after compression", "trim", "penetrate"
  int layer = 0;                 // bed layer (bottom up)
  double sim_time_s = 0, wall_s = 0;
  std::int64_t steps = 0;
  bool rest_stage = false;       // runs until the bed is at rest (or the time limit)
  bool at_rest = false;          // the rest criterion was met
  double mean_ke_j = 0;          // mean KE per particle at the end, J
  double floor_force_n = 0, side_walls_force_n = 0, bed_weight_n = 0;  // vertical, window means
  double balance = 0;            // (floor + side walls) / weight - 1
  double max_overlap_fraction = 0, p99_overlap_fraction = 0;
  double plate_lowest_z_m = 0;   // compress: lowest position of the compression plate, m
  double withdraw_m = 0;         // compress: how far the plate rose until clear of the bed for 0.01 s, m
};

struct Result {
  std::vector<TraceSample> trace;
  std::vector<StageReport> stages;  // in the order they ran (a reused bed brings its own)
  double porosity = 0, porosity_stderr = 0, porosity_mass_based = 0;
  std::int64_t spheres = 0, particles = 0, steps = 0;
  double dt_s = 0;
  double wall_s = 0, fill_s = 0, settle_s = 0, precompress_s = 0, penetrate_s = 0;
  double sphere_steps_per_s = 0;
  double bed_mass_kg = 0;
  double base_force_after_settle_n = 0;
  double side_walls_vertical_force_after_settle_n = 0;
  // Bed reuse: which prepared bed the run started from ("none", "settled", "precompressed"), the
  // sphere-steps computed by this run and those the reused checkpoint had cost when it was made.
  std::string reused_bed = "none";
  std::int64_t sphere_steps = 0, sphere_steps_reused = 0;
};

// Runs fill, settle, trim, pre-compress and penetrate (DESIGN.md "The virtual bevameter").
Result run_bevameter(const Config& cfg, const Control& ctl = {});

const char* engine_version();

}  // namespace soilsweep::dem
