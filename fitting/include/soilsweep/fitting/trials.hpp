#pragma once
// Trials combined as they scatter (docs/fitting.md, "Trials"): each trial of a plate is fitted
// on its own, and the law of the plate is the mean over trials of ln k and n, with Student-t
// intervals over the trials (m - 1 dof): the trials are the independent units. The combined law
// exp(mean ln k) z^(mean n) is the geometric mean of the trial curves at every depth. Bekker and
// Reece across plates: n is the mean over every trial of every plate (when the plates' own means
// differ by more than their trials' scatter allows, the DerSimonian-Laird random-effects mean
// over plates and its larger standard error; t on trials - 1 dof); each trial's k is moved to
// that n at its own reference depth, and kc, kphi (kc', kphi') are the least squares over the
// trials of the linear plate system, with t intervals on (trials - coefficients) dof.
//
// The alternative, one least-squares fit of all pooled points (`fit --pool`), is biased when the
// trials scatter in sinkage and end at a load cap: at large sinkage only the softest trials are
// still recording, which pulls the pooled curve down there (LHS-1: pooled n 1.16 on the 0.040 m
// plate, outside the range 1.26-2.37 of its trials' own fits).
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/bekker.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/preprocess.hpp"
#include "soilsweep/fitting/reece.hpp"

namespace soilsweep::fitting {

// One trial's own Bernstein fit.
struct TrialFit {
  std::string name;
  bool ok = false;
  std::string message;
  double k = 0, n = 0;   // SI, k in N/m^(n+2)
  double ln_zr = 0;      // ln of the geometric-mean depth of its points (reference depth, m)
  int points = 0;
  double z_max_m = 0, p_max_pa = 0;
  double contact_m = 0;  // the contact correction of the trial (Contact::z0_m)
  // k moved to exponent n2 at the trial's reference depth: the same pressure there.
  double k_at(double n2) const { return std::exp(std::log(k) + (n - n2) * ln_zr); }
};
TrialFit fit_trial(const PreparedTrial& t, const FitOptions& opt = {});

// The combined law of one plate.
struct CombinedFit {
  bool ok = false;
  std::string message;
  double plate_diameter_m = 0;
  std::vector<TrialFit> trial_fits;  // every touched trial, fitted or not
  int trials = 0;                    // trials whose fit is used
  Param k, n;                        // k = exp(mean ln k): the interval of ln k, exponentiated
  double ln_k_se = 0;
  // Between-trial scatter: sample sd of n, range of n, and the sd of ln k at the common n
  // (k_at(n)), a relative scatter of the stiffness (0.1 = about 10%).
  double n_sd = 0, n_min = 0, n_max = 0, ln_k_sd = 0;
  // "t over trials" (>= 2 trials), or "single trial (independent points)" (the trial's own fit).
  std::string intervals;
  // Of the combined law against every trial point: points, depth range, R2, RMSE.
  int points = 0;
  double z_min_m = 0, z_max_m = 0, r2 = 0, rmse_pa = 0;
  // Contact corrections of the trials (mean, min, max; m) and the rule that set them.
  double contact_mean_m = 0, contact_min_m = 0, contact_max_m = 0;
  std::vector<double> z_m, p_pa;     // the trial points in the depth window (for the fits above)
  double predict(double z_m) const { return k.value * std::pow(z_m, n.value); }
};
// Fits each touched trial (opt: depth window, error model, robust weights; clusters ignored)
// and combines them; confidence from opt.
CombinedFit combine_trials(std::span<const PreparedTrial> trials, const FitOptions& opt = {});

// Bekker p = (kc/b + kphi) z^n (b = plate radius) from the combined plates.
BekkerFit combine_bekker(std::span<const CombinedFit> plates, const FitOptions& opt = {});
// Reece (Eq. 3 as printed, b = plate diameter) from the combined plates; c, gamma known.
ReeceFit combine_reece(std::span<const CombinedFit> plates, double c_pa, double gamma_n_per_m3,
                       const FitOptions& opt = {});

}  // namespace soilsweep::fitting
