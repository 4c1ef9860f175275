#pragma once
// Preprocessing of measured (and simulated) loading traces before a fit:
//   1. sensor spikes in sinkage removed (Hampel rule on a running median),
//   2. contact: the first point whose pressure exceeds a stated noise threshold ("non-zero") is
//      the first loaded sample; the sinkage zero is then set by a ZeroRule (estimate_contact),
//   3. unloading parts removed (keep the virgin loading branch),
//   4. repeated trials of one plate averaged, with their spread.
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/measured_csv.hpp"

namespace soilsweep::fitting {

// Where the sinkage zero (first contact) of a trace is put.
enum class ZeroRule {
  // From the data (the default for measured files; docs/fitting.md "Contact"): where samples
  // precede the first loaded one (p > threshold), the contact lies between the lower of the
  // file's zero and the first recorded sinkage, and the first loaded sample, placed where the trace's own power law p = k (z - z0)^n
  // puts it (least squares profiled over z0 in that bracket, the samples below the threshold
  // included, the model reading zero before z0); where the trace begins loaded (no sample before
  // the first loaded one, or none at a sinkage above the file's zero: a logger zeroed at the
  // surface), the file's zero holds unless the seating-offset law beats the Bernstein law by
  // more than 10 in BIC on that trace with a seating z0 > 0.25 mm, its interval clear of zero.
  estimate,
  // Paper section 6: z = 0 at the first loaded sample (for simulated traces saved every
  // 0.25 mm of travel; on field curves sampled every 1-3 mm it shifts the curve by one sample).
  paper,
  // The file's zero (curves already zeroed, e.g. exported simulated traces).
  file
};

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
  // The sinkage zero; the points before the first loaded sample are dropped under every rule.
  ZeroRule zero = ZeroRule::estimate;
};

// BIC margin by which the seating-offset law must beat the Bernstein law on a trace that begins
// loaded before its z0 replaces the file's zero ("very strong", Kass & Raftery 1995, as diagnose).
inline constexpr double kSeatingDeltaBic = 10.0;
// ... and its z0 must exceed the sensor resolution (as diagnose's min_offset_m) with a 95%
// interval clear of zero.
inline constexpr double kMinSeatingM = 0.25e-3;

// The contact point of one trace (ZeroRule), in the file's sinkage coordinates.
struct Contact {
  bool touched = false;       // false: no sample above the threshold
  size_t first_loaded = 0;    // index of the first loaded sample (among the kept ones)
  double z0_m = 0;            // the sinkage zero: z - z0 is the sinkage from contact
  double bracket_lo_m = NAN;  // min(0, sinkage recorded before the first loaded sample) (NAN: none)
  double bracket_hi_m = NAN;  // the first loaded sample's sinkage
  // How z0 was set: "bracket" (estimated between the start of the trace and the first loaded
  // sample), "seating offset" (trace begins loaded, the offset law preferred by BIC), "file
  // zero", "paper" (first loaded sample), "file" (ZeroRule::file).
  std::string how;
  double delta_bic = NAN;     // BIC(Bernstein) - BIC(offset) for a trace that begins loaded
};
// `keep` (empty = all) masks points out (spikes). Uses the loading branch after the first
// loaded sample. One function for fit, match, plot and diagnose.
Contact estimate_contact(std::span<const double> z_m, std::span<const double> p_pa,
                         const std::vector<bool>& keep, const PreprocessOptions& opt = {});

// Indices of spikes in `z` (Hampel rule with a fixed threshold, see PreprocessOptions).
std::vector<size_t> find_spikes(std::span<const double> z, double threshold, int half_window);

// Mask (true = keep) of the virgin loading branch of a trace in recording order: points on an
// unloading or reloading part (p below the running max, see PreprocessOptions) are dropped,
// unless (z given) the sinkage advances past its running max: a pressure reading that dips while
// the plate goes deeper is noise, not unloading (field traces carry 3-8% pressure noise).
std::vector<bool> loading_branch(std::span<const double> p_pa, double unload_fraction, double threshold_pa,
                                 std::span<const double> z_m = {});

// A trial after steps 1-3: z >= 0 from first contact, loading branch only.
struct PreparedTrial {
  std::string name;
  double plate_diameter_m = 0;
  std::vector<double> z_m, p_pa;
  std::vector<long> line;          // file lines of the kept points
  size_t spikes_removed = 0, unloading_removed = 0, before_contact = 0;
  double seating_m = 0;            // sinkage recorded before the first loaded sample (plate seating)
  Contact contact;                 // where the zero was put (z_m = file sinkage - contact.z0_m)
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
