#pragma once
// Preprocessing of measured (and simulated) loading traces before a fit:
//   1. sensor spikes in sinkage removed (Hampel rule on a running median),
//   2. contact = first point whose pressure exceeds a stated noise threshold ("non-zero"),
//      sinkage re-zeroed there (paper section 6),
//   3. unloading parts removed (keep the virgin loading branch),
//   4. repeated trials of one plate averaged, with their spread.
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/measured_csv.hpp"

namespace soilsweep::fitting {

struct PreprocessOptions {
  // "Non-zero" pressure: above this threshold. 100 Pa = 0.1 kPa, ~12 counts of a 0.01 N load
  // cell on a 0.040 m plate and < 0.1% of the shipped curves' peak (~150-190 kPa).
  double contact_threshold_pa = 100.0;
  // A sinkage reading farther than this from the running median of its neighbours is a spike.
  double spike_threshold_m = 0.005;
  int spike_half_window = 5;  // neighbours on each side (runs of up to 4 spikes are caught)
  // Unloading: a point whose pressure is below the running maximum by more than this fraction
  // of that maximum (plus the contact threshold) is on an unloading or reloading branch.
  double unload_fraction = 0.02;
  // Re-zero the sinkage at first contact (paper section 6). false: keep the file's sinkage (for
  // curves already zeroed, e.g. exported simulated traces) and only drop the pre-contact points.
  bool rezero = true;
};

// Indices of spikes in `z` (Hampel rule with a fixed threshold, see PreprocessOptions).
std::vector<size_t> find_spikes(std::span<const double> z, double threshold, int half_window);

// Mask (true = keep) of the virgin loading branch of a trace in recording order: points on an
// unloading or reloading part (p below the running max, see PreprocessOptions) are dropped.
std::vector<bool> loading_branch(std::span<const double> p_pa, double unload_fraction,
                                 double threshold_pa);

// A trial after steps 1-3: z >= 0 from first contact, loading branch only.
struct PreparedTrial {
  std::string name;
  double plate_diameter_m = 0;
  std::vector<double> z_m, p_pa;
  std::vector<long> line;          // file lines of the kept points
  size_t spikes_removed = 0, unloading_removed = 0, before_contact = 0;
  double seating_m = 0;            // sinkage recorded before first contact (plate seating)
  bool touched = false;            // false: never exceeded the threshold
};
PreparedTrial prepare_trial(const Trial& t, const PreprocessOptions& opt = {});

// Step 4: repeated trials of one plate on a common pressure grid (sinkage is what scatters
// between trials at a given load). Each level holds the mean, sample sd, min and max sinkage
// over the trials that reach it; levels span the pressure range all trials share.
struct AveragedCurve {
  double plate_diameter_m = 0;
  int trials = 0;
  std::vector<double> p_pa, z_mean_m, z_sd_m, z_min_m, z_max_m;
};
AveragedCurve average_trials(std::span<const PreparedTrial> trials, int levels = 30);

// All prepared points of the trials of one plate pooled (for a fit over every trial).
struct PooledCurve {
  double plate_diameter_m = 0;
  int trials = 0;
  std::vector<double> z_m, p_pa;
  std::vector<int> trial;  // trial id of each point: first_id + index of the trial in the input
};
PooledCurve pool_trials(std::span<const PreparedTrial> trials, int first_id = 0);

// Everything above for a whole measured file, one entry per plate diameter (ascending): the
// prepared trials, their pooled points (trial ids unique across plates) and averaged curve.
struct PlateData {
  double diameter_m = 0;
  std::vector<PreparedTrial> trials;
  PooledCurve pooled;
  AveragedCurve averaged;
  size_t spikes_removed = 0, unloading_removed = 0;
};
std::vector<PlateData> prepare_plates(const MeasuredData& data, const PreprocessOptions& opt = {},
                                      int average_levels = 30);

// Trials needed before intervals are made cluster-robust over trials (fewer: points are taken
// as independent, which understates the uncertainty when trials scatter).
inline constexpr int kMinTrialsForClusterIntervals = 5;

}  // namespace soilsweep::fitting
