#pragma once
// Helpers shared by the law implementations (not part of the public face of fitting/).
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/lsq.hpp"
#include "soilsweep/fitting/model_fit.hpp"

namespace soilsweep::fitting::detail {

struct Points {
  std::vector<double> z, p;
  std::vector<int> g;  // cluster id per point (empty when none given)
  double z_min = 0, z_max = 0, p_abs_max = 0;
  size_t size() const { return z.size(); }
};

// Points with z_lo < z (z > 0 always) and z <= z_hi (z_hi <= 0: no upper bound), finite only.
// `g` (optional, one per input point) is carried along.
Points select_window(std::span<const double> z, std::span<const double> p, double z_lo, double z_hi,
                     std::span<const int> g = {});

// The points of `pts` with p > 0 (for log-residual fits).
Points positive_only(const Points& pts);

// Log-log linear fit ln p = ln k + n ln z over the points with z > 0 and p > 0.
struct LogLogFit {
  bool ok = false;
  double ln_k = 0, n = 0;
};
LogLogFit loglog_start(std::span<const double> z, std::span<const double> p);

// Parameter with a symmetric t interval.
inline Param sym_param(std::string name, std::string unit, double v, double se, double t) {
  return Param{std::move(name), std::move(unit), v, se, v - t * se, v + t * se};
}

// Fills the goodness-of-fit fields of `f` (sse, rmse, r2, aic, bic, residuals, weights,
// condition number, points, dof, depth range) from a solved problem and its predictions.
void fill_goodness(ModelFit& f, const LsqResult& r, std::span<const double> y,
                   std::span<const double> yhat, int num_params);

// Maps a solved problem to named physical parameters: row j of `map` applied to x gives the
// parameter (log = false) or its natural log (log = true; value exp(.), interval exp(. +- t se)).
struct ParamSpec {
  std::string name, unit;
  bool log = false;
};
std::vector<Param> map_params(const LsqResult& r, const Eigen::MatrixXd& map,
                              const std::vector<ParamSpec>& specs);

// Residuals for a model m(x, z) on points: (p - m)/scale (absolute) or ln p - ln m (relative;
// requires positive p, non-positive m gives a non-finite residual and the solver stops).
LsqProblem curve_problem(const Points& pts, int num_params, bool relative,
                         std::function<double(const Eigen::VectorXd&, double)> model);

}  // namespace soilsweep::fitting::detail
