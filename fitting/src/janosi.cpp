// Janosi-Hanamoto tau = (c + sigma tan phi)(1 - exp(-j/K)) (standard form; the paper's Eq. 4
// prints exp(-K/j), a typo).
#include "soilsweep/fitting/janosi.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail.hpp"

namespace soilsweep::fitting {

double JanosiFit::predict(double sigma, double j) const {
  if (!ok) return 0.0;
  const double tmax = separable ? fit.value("c") + sigma * std::tan(fit.value("phi") * std::numbers::pi / 180)
                                : fit.value("tau_max");
  return tmax * (1 - std::exp(-j / fit.value("K")));
}

JanosiFit fit_janosi(std::span<const ShearCurve> curves, double confidence) {
  JanosiFit out;
  out.fit.model = "janosi";
  std::vector<double> sig, j, tau, sigmas, tmaxes;
  double tabs = 0, jmax = 0;
  for (const auto& c : curves) {
    double tm = 0;
    for (size_t i = 0; i < std::min(c.j_m.size(), c.tau_pa.size()); ++i) {
      if (!(c.j_m[i] >= 0) || !std::isfinite(c.tau_pa[i])) continue;
      sig.push_back(c.sigma_pa);
      j.push_back(c.j_m[i]);
      tau.push_back(c.tau_pa[i]);
      tm = std::max(tm, c.tau_pa[i]);
      tabs = std::max(tabs, std::abs(c.tau_pa[i]));
      jmax = std::max(jmax, c.j_m[i]);
    }
    if (std::none_of(sigmas.begin(), sigmas.end(), [&](double s) { return std::abs(s - c.sigma_pa) <= 1e-9 * std::abs(s); })) {
      sigmas.push_back(c.sigma_pa);
      tmaxes.push_back(tm);
    }
  }
  out.separable = sigmas.size() >= 2;
  const int np = out.separable ? 3 : 2;
  if (static_cast<int>(tau.size()) <= np || !(tabs > 0) || !(jmax > 0)) {
    out.message = "too few shear points";
    return out;
  }
  // Start: tau_max(sigma) by a line through the per-curve maxima, K from the 63% rise.
  double c0 = tmaxes[0], t0 = 0;
  if (out.separable) {
    Eigen::MatrixXd a(static_cast<Eigen::Index>(sigmas.size()), 2);
    Eigen::VectorXd b(static_cast<Eigen::Index>(sigmas.size()));
    for (size_t i = 0; i < sigmas.size(); ++i) {
      a(static_cast<Eigen::Index>(i), 0) = 1;
      a(static_cast<Eigen::Index>(i), 1) = sigmas[i];
      b[static_cast<Eigen::Index>(i)] = tmaxes[i];
    }
    const Eigen::Vector2d s = a.colPivHouseholderQr().solve(b);
    c0 = s[0];
    t0 = s[1];
  }
  double k0 = jmax / 5;
  for (size_t i = 0; i < tau.size(); ++i) {
    const double tm = out.separable ? c0 + t0 * sig[i] : c0;
    if (tm > 0 && tau[i] >= 0.632 * tm) {
      k0 = std::max(j[i], jmax * 1e-3);
      break;
    }
  }
  // Scaled: c = x0 tabs, tan phi = x1, K = k0 exp(x2) (positive).
  LsqProblem prob;
  prob.num_params = np;
  prob.num_residuals = static_cast<int>(tau.size());
  prob.residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    const double K = k0 * std::exp(x[np - 1]);
    for (size_t i = 0; i < tau.size(); ++i) {
      const double tm = out.separable ? x[0] * tabs + x[1] * sig[i] : x[0] * tabs;
      r[static_cast<Eigen::Index>(i)] = (tau[i] - tm * (1 - std::exp(-j[i] / K))) / tabs;
    }
  };
  Eigen::VectorXd x0(np);
  if (out.separable) x0 << c0 / tabs, t0, 0.0;
  else x0 << c0 / tabs, 0.0;
  LsqOptions lo;
  lo.confidence = confidence;
  const LsqResult r = solve_least_squares(prob, x0, lo);
  if (!r.ok) {
    out.message = r.message;
    return out;
  }
  const double t = r.t_quantile;
  const double K = k0 * std::exp(r.x[np - 1]);
  const double se_lnK = r.se[np - 1];
  if (out.separable) {
    const double tanphi = r.x[1];
    const double phi = std::atan(tanphi) * 180 / std::numbers::pi;
    const double dphi = 180 / std::numbers::pi / (1 + tanphi * tanphi);
    out.fit.params.push_back(detail::sym_param("c", "Pa", r.x[0] * tabs, r.se[0] * tabs, t));
    out.fit.params.push_back(detail::sym_param("phi", "deg", phi, r.se[1] * dphi, t));
  } else {
    out.fit.params.push_back(detail::sym_param("tau_max", "Pa", r.x[0] * tabs, r.se[0] * tabs, t));
  }
  out.fit.params.push_back(Param{"K", "m", K, K * se_lnK, K * std::exp(-t * se_lnK), K * std::exp(t * se_lnK)});
  out.ok = true;
  std::vector<double> yhat(tau.size());
  for (size_t i = 0; i < tau.size(); ++i) yhat[i] = out.predict(sig[i], j[i]);
  detail::fill_goodness(out.fit, r, tau, yhat, np);
  out.fit.z_min_m = 0;
  out.fit.z_max_m = jmax;
  out.fit.ok = true;
  return out;
}

}  // namespace soilsweep::fitting
