// Offset power law p = k (z - z0)^n.
#include "soilsweep/fitting/offset.hpp"

#include <cmath>

#include "detail.hpp"

namespace soilsweep::fitting {

ModelFit fit_offset(std::span<const double> z_m, std::span<const double> p_pa, const FitOptions& opt) {
  ModelFit fit;
  fit.model = "offset";
  detail::Points pts = detail::select_window(z_m, p_pa, opt.z_min_m, opt.z_max_m, opt.clusters);
  const bool rel = opt.errors == ErrorModel::relative;
  if (rel) pts = detail::positive_only(pts);
  fit.z_min_m = pts.z_min;
  fit.z_max_m = pts.z_max;
  fit.points = static_cast<int>(pts.size());
  if (pts.size() < 5) {
    fit.message = "too few points for the offset law: " + std::to_string(pts.size());
    return fit;
  }
  const ModelFit start = fit_bernstein_model(z_m, p_pa, opt);
  if (!start.ok) {
    fit.message = "Bernstein start failed: " + start.message;
    return fit;
  }
  // x = (a, n, u): p = exp(a) ((z - z0)/zr)^n, z0 = zmin - span * exp(u) < zmin (so every point
  // is on the power-law branch), zr = geometric-mean depth.
  double ln_zr = 0;
  for (double z : pts.z) ln_zr += std::log(z);
  ln_zr /= static_cast<double>(pts.size());
  const double zr = std::exp(ln_zr), zmin = pts.z_min, span = pts.z_max - pts.z_min;
  const double n0 = start.value("n"), k0 = start.value("k");
  auto z0_of = [=](double u) { return zmin - span * std::exp(u); };
  // Start with z0 = 0 when possible (u such that zmin - span e^u = 0), else just below zmin.
  const double u0 = std::log(std::max(zmin, 1e-3 * span) / span);
  const Eigen::Vector3d x0(std::log(k0) + n0 * ln_zr, n0, u0);
  LsqProblem prob = detail::curve_problem(pts, 3, rel, [=](const Eigen::VectorXd& x, double z) {
    const double d = z - z0_of(x[2]);
    return d > 0 ? std::exp(x[0] + x[1] * (std::log(d) - ln_zr)) : 0.0;
  });
  LsqOptions lo;
  lo.robust = opt.robust;
  lo.confidence = opt.confidence;
  const LsqResult r = solve_least_squares(prob, x0, lo);
  if (!r.ok) {
    fit.message = r.message;
    return fit;
  }
  // ln k = a - n ln zr; n = n; z0 is non-linear in u: delta method by its derivative.
  Eigen::MatrixXd map = Eigen::MatrixXd::Zero(3, 3);
  map(0, 0) = 1;
  map(0, 1) = -ln_zr;
  map(1, 1) = 1;
  map(2, 2) = -span * std::exp(r.x[2]);  // dz0/du
  LsqResult lin = r;
  lin.x[2] = z0_of(r.x[2]) / map(2, 2);  // so that map * x gives z0 in row 2
  fit.params = detail::map_params(lin, map, {{"k", "N/m^(n+2)", true}, {"n", "1", false}, {"z0", "m", false}});
  const double k = fit.params[0].value, n = fit.params[1].value, z0 = fit.params[2].value;
  (void)zr;
  std::vector<double> yhat(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) yhat[i] = pts.z[i] > z0 ? k * std::pow(pts.z[i] - z0, n) : 0.0;
  detail::fill_goodness(fit, r, pts.p, yhat, 3);
  fit.predict = [k, n, z0](double z) { return z > z0 ? k * std::pow(z - z0, n) : 0.0; };
  fit.ok = true;
  return fit;
}

}  // namespace soilsweep::fitting
