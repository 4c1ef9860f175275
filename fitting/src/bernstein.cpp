// Bernstein p = k z^n (paper Eq. 5) by non-linear least squares in scaled parameters.
#include "soilsweep/fitting/bernstein.hpp"

#include <cmath>

#include "detail.hpp"

namespace soilsweep::fitting {

ModelFit fit_bernstein_model(std::span<const double> z_m, std::span<const double> p_pa,
                             const FitOptions& opt) {
  ModelFit fit;
  fit.model = "bernstein";
  if (!opt.clusters.empty() && opt.clusters.size() != z_m.size()) {
    fit.message = "FitOptions::clusters must hold one id per point";
    return fit;
  }
  detail::Points pts = detail::select_window(z_m, p_pa, opt.z_min_m, opt.z_max_m, opt.clusters);
  const bool rel = opt.errors == ErrorModel::relative;
  if (rel) pts = detail::positive_only(pts);
  fit.z_min_m = pts.z_min;
  fit.z_max_m = pts.z_max;
  fit.points = static_cast<int>(pts.size());
  if (pts.size() < 3) {
    fit.message = "too few points with z > 0 in the depth window: " + std::to_string(pts.size());
    return fit;
  }
  const detail::LogLogFit start = detail::loglog_start(pts.z, pts.p);
  if (!start.ok) {
    fit.message = "fewer than two points with positive sinkage and pressure";
    return fit;
  }
  // Scaled model: p = P0 e^a (z/zr)^n with zr the geometric mean depth and P0 the start's
  // pressure at zr, so a ~ 0 and a, n are nearly uncorrelated; residuals scaled by p_abs_max.
  double ln_zr = 0;
  for (double z : pts.z) ln_zr += std::log(z);
  ln_zr /= static_cast<double>(pts.size());
  const double ln_p0 = start.ln_k + start.n * ln_zr;
  const double scale = pts.p_abs_max > 0 ? pts.p_abs_max : 1.0;
  const int m = static_cast<int>(pts.size());
  std::vector<double> lz(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) lz[i] = std::log(pts.z[i]) - ln_zr;

  LsqProblem prob;
  prob.num_params = 2;
  prob.num_residuals = m;
  prob.clusters = pts.g;
  auto model = [&](const Eigen::VectorXd& x, size_t i) {
    return std::exp(ln_p0 + x[0] + x[1] * lz[i]);
  };
  prob.residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    for (int i = 0; i < m; ++i) {
      const auto u = static_cast<size_t>(i);
      r[i] = rel ? std::log(pts.p[u]) - (ln_p0 + x[0] + x[1] * lz[u])
                 : (pts.p[u] - model(x, u)) / scale;
    }
  };
  prob.jacobian = [&](const Eigen::VectorXd& x, Eigen::MatrixXd& j) {
    for (int i = 0; i < m; ++i) {
      const auto u = static_cast<size_t>(i);
      const double v = rel ? 1.0 : model(x, u) / scale;
      j(i, 0) = -v;
      j(i, 1) = -v * lz[u];
    }
  };
  LsqOptions lo;
  lo.robust = opt.robust;
  lo.confidence = opt.confidence;
  const LsqResult r = solve_least_squares(prob, Eigen::Vector2d(0.0, start.n), lo);
  if (!r.ok) {
    fit.message = r.message;
    return fit;
  }
  const double n = r.x[1];
  const double ln_k = ln_p0 + r.x[0] - n * ln_zr;
  const double var_lnk = r.cov(0, 0) + ln_zr * ln_zr * r.cov(1, 1) - 2 * ln_zr * r.cov(0, 1);
  const double se_lnk = std::sqrt(std::max(var_lnk, 0.0));
  const double k = std::exp(ln_k);
  const double t = r.t_quantile;
  fit.params.push_back(Param{"k", "N/m^(n+2)", k, k * se_lnk, std::exp(ln_k - t * se_lnk),
                             std::exp(ln_k + t * se_lnk)});
  fit.params.push_back(detail::sym_param("n", "1", n, r.se[1], t));
  std::vector<double> yhat(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) yhat[i] = k * std::pow(pts.z[i], n);
  detail::fill_goodness(fit, r, pts.p, yhat, 2);
  fit.predict = [k, n](double z) { return z > 0 ? k * std::pow(z, n) : 0.0; };
  fit.ok = true;
  return fit;
}

PowerFit fit_bernstein(std::span<const double> z_m, std::span<const double> p_pa,
                       const FitOptions& opt) {
  const ModelFit f = fit_bernstein_model(z_m, p_pa, opt);
  PowerFit out;
  out.ok = f.ok;
  out.message = f.message;
  out.points = f.points;
  out.z_min_m = f.z_min_m;
  out.z_max_m = f.z_max_m;
  if (!f.ok) return out;
  const Param& k = *f.find("k");
  const Param& n = *f.find("n");
  out.k = k.value;
  out.k_se = k.se;
  out.k_lo = k.lo;
  out.k_hi = k.hi;
  out.n = n.value;
  out.n_se = n.se;
  out.n_lo = n.lo;
  out.n_hi = n.hi;
  out.r2 = f.r2;
  out.rmse_pa = f.rmse_pa;
  out.condition_number = f.condition_number;
  out.aic = f.aic;
  out.bic = f.bic;
  return out;
}

}  // namespace soilsweep::fitting
