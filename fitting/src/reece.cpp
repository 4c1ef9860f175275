// Reece p = (c kc' + gamma (b/2) kphi') (z/b)^n (paper Eq. 3 as printed; b = plate diameter).
#include "soilsweep/fitting/reece.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "detail.hpp"

namespace soilsweep::fitting {

double ReeceFit::predict(double b, double z) const {
  if (!ok || !(z > 0)) return 0.0;
  const double kcp = fit.find("kc_prime") ? kc_prime.value : 0.0;
  return (c_pa * kcp + gamma_n_per_m3 * (b / 2) * kphi_prime.value) * std::pow(z / b, n.value);
}

ReeceFit reece_inputs(double c_pa, double gamma) {
  ReeceFit out;
  out.c_pa = c_pa;
  out.gamma_n_per_m3 = gamma;
  out.fit.model = "reece";
  if (!(gamma > 0) || c_pa < 0) out.message = "Reece needs a unit weight gamma > 0 and a cohesion c >= 0";
  return out;
}

ReeceFit fit_reece(std::span<const PlateCurve> curves, double c_pa, double gamma, const FitOptions& opt) {
  ReeceFit out = reece_inputs(c_pa, gamma);
  if (!out.message.empty()) return out;
  const bool with_c = c_pa > 0;
  const bool rel = opt.errors == ErrorModel::relative;
  // Points with their plate diameter; the scaled depth is zeta = z / b.
  detail::Points pts;
  std::vector<double> b_of;
  std::vector<double> sizes;
  for (const auto& c : curves) {
    detail::Points one = detail::select_window(c.z_m, c.p_pa, opt.z_min_m, opt.z_max_m, c.trial);
    if (rel) one = detail::positive_only(one);
    if (!(c.diameter_m > 0)) {
      out.message = "a curve has no plate diameter";
      return out;
    }
    if (std::none_of(sizes.begin(), sizes.end(), [&](double s) { return std::abs(s - c.diameter_m) < 1e-9; }) && one.size() >= 2)
      sizes.push_back(c.diameter_m);
    for (size_t i = 0; i < one.size(); ++i) {
      pts.z.push_back(one.z[i] / c.diameter_m);
      pts.p.push_back(one.p[i]);
      if (one.g.size() == one.size()) pts.g.push_back(one.g[i]);
      b_of.push_back(c.diameter_m);
      pts.p_abs_max = std::max(pts.p_abs_max, std::abs(one.p[i]));
    }
  }
  if (pts.g.size() != pts.size()) pts.g.clear();
  if (with_c && sizes.size() < 2) {
    out.message = "with c > 0, Reece needs curves of at least two plate sizes to separate kc' from kphi'";
    return out;
  }
  const int np = with_c ? 3 : 2;
  if (static_cast<int>(pts.size()) <= np + 1) {
    out.message = "too few points";
    return out;
  }
  // Start: one log-log line in zeta = z/b over all plates (n and the mean pressure factor),
  // with the factor split evenly between the cohesive and frictional terms.
  const detail::LogLogFit ll = detail::loglog_start(pts.z, pts.p);
  if (!ll.ok) {
    out.message = "too few positive points for the start";
    return out;
  }
  double ln_zr = 0;
  for (double z : pts.z) ln_zr += std::log(z);
  ln_zr /= static_cast<double>(pts.size());
  const double pref = std::exp(ll.ln_k + ll.n * ln_zr);  // pressure at the reference zeta
  double bbar = 0;
  for (double b : b_of) bbar += b / static_cast<double>(b_of.size());
  // Scaled: u = c kc' = x_u pref, v = gamma kphi' = x_v pref / (bbar/2); pressure factor at zr.
  std::vector<double> lzeta(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) lzeta[i] = std::log(pts.z[i]) - ln_zr;
  const double scale = pts.p_abs_max > 0 ? pts.p_abs_max : 1.0;
  LsqProblem prob;
  prob.num_params = np;
  prob.num_residuals = static_cast<int>(pts.size());
  prob.clusters = pts.g;
  prob.residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    const double xu = with_c ? x[0] : 0.0, xv = with_c ? x[1] : x[0], n = x[np - 1];
    for (size_t i = 0; i < pts.size(); ++i) {
      const double fac = pref * (xu + xv * b_of[i] / bbar);
      const auto ii = static_cast<Eigen::Index>(i);
      r[ii] = rel ? (fac > 0 ? std::log(pts.p[i]) - std::log(fac) - n * lzeta[i] : NAN)
                  : (pts.p[i] - fac * std::exp(n * lzeta[i])) / scale;
    }
  };
  Eigen::VectorXd x0(np);
  if (with_c) x0 << 0.5, 0.5, ll.n;
  else x0 << 1.0, ll.n;
  LsqOptions lo;
  lo.robust = opt.robust;
  lo.confidence = opt.confidence;
  const LsqResult r = solve_least_squares(prob, x0, lo);
  if (!r.ok) {
    out.message = r.message;
    return out;
  }
  // The fitted factor multiplies (zeta/zr)^n, so c kc' + gamma (b/2) kphi' =
  // pref (xu + xv b/bbar) zr^-n: kc' = pref xu zr^-n / c, kphi' = pref xv zr^-n / (gamma bbar/2);
  // intervals by the delta method (G = d(kc', kphi', n)/dx).
  const double n = r.x[np - 1];
  const double zrn = std::exp(-n * ln_zr);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(np, np);
  std::vector<double> vals(static_cast<size_t>(np));
  int row = 0;
  if (with_c) {
    vals[0] = pref * r.x[0] * zrn / c_pa;
    G(0, 0) = pref * zrn / c_pa;
    G(0, np - 1) = -ln_zr * vals[0];
    row = 1;
  }
  const double kphi = pref * r.x[with_c ? 1 : 0] * zrn / (gamma * bbar / 2);
  vals[static_cast<size_t>(row)] = kphi;
  G(row, with_c ? 1 : 0) = pref * zrn / (gamma * bbar / 2);
  G(row, np - 1) = -ln_zr * kphi;
  vals[static_cast<size_t>(np - 1)] = n;
  G(np - 1, np - 1) = 1;
  const Eigen::MatrixXd cov = G * r.cov * G.transpose();
  const double t = r.t_quantile;
  auto se = [&](int i) { return std::sqrt(std::max(cov(i, i), 0.0)); };
  if (with_c) out.kc_prime = detail::sym_param("kc_prime", "1", vals[0], se(0), t);
  out.kphi_prime = detail::sym_param("kphi_prime", "1", kphi, se(row), t);
  out.n = detail::sym_param("n", "1", n, se(np - 1), t);
  if (with_c) out.fit.params.push_back(out.kc_prime);
  out.fit.params.push_back(out.kphi_prime);
  out.fit.params.push_back(out.n);
  out.ok = true;
  std::vector<double> yhat(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) yhat[i] = out.predict(b_of[i], pts.z[i] * b_of[i]);
  detail::fill_goodness(out.fit, r, pts.p, yhat, np);
  out.fit.ok = true;
  return out;
}

}  // namespace soilsweep::fitting
