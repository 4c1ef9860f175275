#pragma once
// A generic fit result shared by every law: named parameters with units, intervals and
// goodness of fit, plus the fitted curve as a callable. Model comparison works on these.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace soilsweep::fitting {

struct Param {
  std::string name;   // e.g. "k", "n", "kc", "z0"
  std::string unit;   // SI unit, e.g. "N/m^(n+2)", "1", "m"
  double value = 0, se = 0, lo = 0, hi = 0;  // 95% interval [lo, hi]
  bool contains(double v) const { return lo <= v && v <= hi; }
  bool straddles_zero() const { return lo <= 0.0 && hi >= 0.0; }
};

struct ModelFit {
  bool ok = false;
  std::string model;     // "bernstein", "offset", "two-segment", "bekker", ...
  std::string message;   // why not ok, or notes
  std::vector<Param> params;
  double sse = 0;        // Pa^2
  double rmse_pa = 0;
  double r2 = 0;
  double aic = 0, bic = 0;
  double condition_number = 0;
  int points = 0, dof = 0;
  double z_min_m = 0, z_max_m = 0;
  std::vector<double> residuals_pa;  // observed - predicted, in input order of the points used
  std::vector<double> weights;       // robust weights (1 without robust fitting)
  // p(z) in Pa for the fitted parameters (z in m); for multi-plate laws see the law's header.
  std::function<double(double)> predict;

  const Param* find(const std::string& name) const;
  double value(const std::string& name) const;  // throws std::out_of_range if absent
};

// Ranking of fits of the same data by an information criterion (lower is better).
struct ModelRank {
  std::string model;
  double aic = 0, bic = 0;
  double delta_aic = 0, delta_bic = 0;  // relative to the best by that criterion
  double aic_weight = 0;                // Akaike weight exp(-dAIC/2) / sum
};
struct ModelComparison {
  std::vector<ModelRank> ranks;  // sorted by AIC, best first; only fits with ok=true
  std::string best_aic, best_bic;
};
// Fits must be of the same points (same `points` count); others are skipped with no error.
ModelComparison compare_models(const std::vector<ModelFit>& fits);

}  // namespace soilsweep::fitting
