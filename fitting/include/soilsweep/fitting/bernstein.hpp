#pragma once
// Bernstein p = k z^n fit (paper Eq. 5) and the paper's trace preprocessing.
// Contract used by the worker's fitting stage; SI units (z in m, p in Pa, k in N/m^(n+2)).
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/lsq.hpp"
#include "soilsweep/fitting/model_fit.hpp"

namespace soilsweep::fitting {

struct PowerFit {
  bool ok = false;          // false: too few points or non-positive data; `message` says why
  std::string message;
  double k = 0, n = 0;      // k in N/m^(n+2)
  double k_se = 0, n_se = 0;
  double k_lo = 0, k_hi = 0, n_lo = 0, n_hi = 0;  // 95% intervals
  double r2 = 0, rmse_pa = 0;
  double z_min_m = 0, z_max_m = 0;
  int points = 0;
  double condition_number = 0;  // of the column-normalised Jacobian at the optimum
  double aic = 0, bic = 0;      // Gaussian-likelihood criteria (stats.hpp)
};

// How the scatter of the pressure readings is modelled.
enum class ErrorModel {
  absolute,  // constant noise in Pa: minimise sum (p - model)^2 (the default; DEM traces)
  relative   // noise proportional to p: minimise sum (ln p - ln model)^2 over points with p > 0
};

struct FitOptions {
  double z_max_m = 0;       // 0 = use all points
  double z_min_m = 0;       // points with z <= z_min_m are left out (z = 0 always is)
  Robust robust = Robust::none;  // robust (IRLS) weights against outliers, see lsq.hpp
  double confidence = 0.95;
  ErrorModel errors = ErrorModel::absolute;
  // Optional, one per input point: the trial each point belongs to. Given, the intervals are
  // cluster-robust (trials, not points, are the independent units; see lsq.hpp).
  std::vector<int> clusters;
};

// Non-linear least squares of sum (p - k z^n)^2 (or of log residuals, ErrorModel::relative)
// over the points with z > 0 (and within the depth window), started from the log-log linear fit of the points with p > 0, solved in
// scaled parameters (ln of a reference pressure, n about the geometric-mean depth).
// k's interval is the delta-method interval of ln k (always positive); n's is n +- t se.
PowerFit fit_bernstein(std::span<const double> z_m, std::span<const double> p_pa,
                       const FitOptions& opt = {});
// The same fit as a generic ModelFit (model "bernstein", params "k" [N/m^(n+2)], "n" [1]).
ModelFit fit_bernstein_model(std::span<const double> z_m, std::span<const double> p_pa,
                             const FitOptions& opt = {});

// Paper section 6: sinkage z = 0 at the first sample whose pressure exceeds `threshold_pa`
// (0 = strictly positive). Returns the sinkage of every sample (negative before contact) and
// the index of the first contact sample (or -1 when the plate never touched).
struct Zeroed {
  std::vector<double> z_m;
  std::vector<double> p_pa;
  long first_contact = -1;
};
Zeroed zero_at_first_contact(std::span<const double> plate_travel_m, std::span<const double> p_pa,
                             double threshold_pa = 0.0);

}  // namespace soilsweep::fitting
