// Trials fitted one by one and combined over trials (trials.hpp, docs/fitting.md "Trials").
#include "soilsweep/fitting/trials.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "soilsweep/fitting/stats.hpp"

namespace soilsweep::fitting {
namespace {

struct MeanT {
  double mean = 0, sd = 0, se = 0, t = 0;
};
// Mean, sample sd, standard error and t quantile (m - 1 dof) of values over trials.
MeanT mean_t(std::span<const double> v, double confidence) {
  MeanT r;
  const auto m = static_cast<double>(v.size());
  r.mean = std::accumulate(v.begin(), v.end(), 0.0) / m;
  double ss = 0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.sd = v.size() > 1 ? std::sqrt(ss / (m - 1)) : 0.0;
  r.se = r.sd / std::sqrt(m);
  r.t = v.size() > 1 ? student_t_quantile(0.5 + 0.5 * confidence, m - 1) : 0.0;
  return r;
}

Param sym(const char* name, const char* unit, double v, double se, double t) {
  return Param{name, unit, v, se, v - t * se, v + t * se};
}

// Least squares y = X b over trials (rows), t intervals on (rows - cols) dof; also the
// condition number of the column-normalised X.
struct Linear {
  bool ok = false;
  Eigen::VectorXd b, se;
  double t = 0, cond = 0;
};
Linear linear_over_trials(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, double confidence) {
  Linear r;
  const long m = X.rows(), q = X.cols();
  if (m <= q) return r;
  const Eigen::MatrixXd XtX = X.transpose() * X;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(XtX);
  if (lu.rank() < q) return r;
  r.b = lu.solve(X.transpose() * y);
  const double s2 = (y - X * r.b).squaredNorm() / static_cast<double>(m - q);
  const Eigen::MatrixXd cov = s2 * lu.inverse();
  r.se = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  r.t = student_t_quantile(0.5 + 0.5 * confidence, static_cast<double>(m - q));
  Eigen::MatrixXd Xn = X;
  for (long j = 0; j < q; ++j) Xn.col(j) /= X.col(j).norm();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Xn);
  r.cond = svd.singularValues()(0) / svd.singularValues()(q - 1);
  r.ok = std::isfinite(r.b.sum());
  return r;
}

// Mean n over every trial of every plate; each used trial with its plate.
struct AllTrials {
  std::vector<const TrialFit*> fits;
  std::vector<double> diameter;
  MeanT n;
};
AllTrials all_trials(std::span<const CombinedFit> plates, double confidence) {
  AllTrials a;
  std::vector<double> ns;
  for (const auto& p : plates)
    for (const auto& t : p.trial_fits)
      if (t.ok) {
        a.fits.push_back(&t);
        a.diameter.push_back(p.plate_diameter_m);
        ns.push_back(t.n);
      }
  if (ns.empty()) return a;
  a.n = mean_t(ns, confidence);
  // Plates may differ in n by more than their trials' scatter says (the shared n is a model
  // assumption): a DerSimonian-Laird between-plate variance tau^2 over the plate means; when it
  // is positive, the random-effects mean and its standard error replace the trial mean's.
  std::vector<double> m, v;
  for (const auto& p : plates)
    if (p.ok && p.trials >= 2 && p.n.se > 0) {
      m.push_back(p.n.value);
      v.push_back(p.n.se * p.n.se);
    }
  if (m.size() < 2) return a;
  double sw = 0, sw2 = 0, swm = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    sw += 1 / v[i];
    sw2 += 1 / (v[i] * v[i]);
    swm += m[i] / v[i];
  }
  const double fixed = swm / sw;
  double q = 0;
  for (size_t i = 0; i < m.size(); ++i) q += (m[i] - fixed) * (m[i] - fixed) / v[i];
  const double tau2 = std::max(0.0, (q - static_cast<double>(m.size() - 1)) / (sw - sw2 / sw));
  if (!(tau2 > 0)) return a;
  double w = 0, wm = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    w += 1 / (v[i] + tau2);
    wm += m[i] / (v[i] + tau2);
  }
  a.n.mean = wm / w;
  a.n.se = std::max(a.n.se, std::sqrt(1 / w));
  return a;
}

// R2 and RMSE of a law p(d, z) over the points of the plates.
void goodness(ModelFit& f, std::span<const CombinedFit> plates, const std::function<double(double, double)>& law) {
  std::vector<double> y, yhat;
  f.z_min_m = INFINITY;
  f.z_max_m = 0;
  for (const auto& p : plates)
    for (size_t i = 0; i < p.z_m.size(); ++i) {
      y.push_back(p.p_pa[i]);
      yhat.push_back(law(p.plate_diameter_m, p.z_m[i]));
      f.z_min_m = std::min(f.z_min_m, p.z_m[i]);
      f.z_max_m = std::max(f.z_max_m, p.z_m[i]);
    }
  double sse = 0;
  for (size_t i = 0; i < y.size(); ++i) sse += (y[i] - yhat[i]) * (y[i] - yhat[i]);
  f.points = static_cast<int>(y.size());
  f.sse = sse;
  f.rmse_pa = y.empty() ? 0.0 : std::sqrt(sse / static_cast<double>(y.size()));
  f.r2 = r_squared(y, yhat);
}

}  // namespace

TrialFit fit_trial(const PreparedTrial& t, const FitOptions& opt) {
  TrialFit f;
  f.name = t.name;
  f.contact_m = t.contact.z0_m;
  FitOptions o = opt;
  o.clusters.clear();
  const PowerFit pf = fit_bernstein(t.z_m, t.p_pa, o);
  f.points = pf.points;
  if (!pf.ok) {
    f.message = pf.message;
    return f;
  }
  f.ok = true;
  f.k = pf.k;
  f.n = pf.n;
  f.z_max_m = pf.z_max_m;
  double s = 0;
  int m = 0;
  for (size_t i = 0; i < t.z_m.size(); ++i)
    if (t.z_m[i] > std::max(0.0, opt.z_min_m) && (opt.z_max_m <= 0 || t.z_m[i] <= opt.z_max_m)) {
      s += std::log(t.z_m[i]);
      f.p_max_pa = std::max(f.p_max_pa, t.p_pa[i]);
      ++m;
    }
  f.ln_zr = m ? s / m : 0.0;
  return f;
}

CombinedFit combine_trials(std::span<const PreparedTrial> trials, const FitOptions& opt) {
  CombinedFit c;
  std::vector<double> contacts;
  for (const auto& t : trials) {
    if (!t.touched) continue;
    c.plate_diameter_m = t.plate_diameter_m;
    c.trial_fits.push_back(fit_trial(t, opt));
    contacts.push_back(t.contact.z0_m);
    for (size_t i = 0; i < t.z_m.size(); ++i)
      if (t.z_m[i] > std::max(0.0, opt.z_min_m) && (opt.z_max_m <= 0 || t.z_m[i] <= opt.z_max_m)) {
        c.z_m.push_back(t.z_m[i]);
        c.p_pa.push_back(t.p_pa[i]);
      }
  }
  if (!contacts.empty()) {
    c.contact_mean_m = std::accumulate(contacts.begin(), contacts.end(), 0.0) / static_cast<double>(contacts.size());
    c.contact_min_m = *std::min_element(contacts.begin(), contacts.end());
    c.contact_max_m = *std::max_element(contacts.begin(), contacts.end());
  }
  std::vector<double> ns, lnks;
  const TrialFit* only = nullptr;
  for (const auto& f : c.trial_fits)
    if (f.ok) {
      ns.push_back(f.n);
      lnks.push_back(std::log(f.k));
      only = &f;
    }
  c.trials = static_cast<int>(ns.size());
  if (ns.empty()) {
    c.message = c.trial_fits.empty() ? "no trial touched the soil"
                                     : "no trial could be fitted: " + c.trial_fits.front().message;
    return c;
  }
  if (ns.size() == 1) {
    // One trial: its own least-squares intervals (points taken as independent).
    PreparedTrial const* t = nullptr;
    for (const auto& tr : trials)
      if (tr.touched && tr.name == only->name) t = &tr;
    FitOptions o = opt;
    o.clusters.clear();
    const PowerFit pf = fit_bernstein(t->z_m, t->p_pa, o);
    c.k = Param{"k", "N/m^(n+2)", pf.k, pf.k_se, pf.k_lo, pf.k_hi};
    c.n = Param{"n", "1", pf.n, pf.n_se, pf.n_lo, pf.n_hi};
    c.ln_k_se = pf.k > 0 ? pf.k_se / pf.k : 0.0;
    c.n_min = c.n_max = pf.n;
    c.intervals = "single trial (independent points)";
  } else {
    const MeanT n = mean_t(ns, opt.confidence);
    const MeanT lk = mean_t(lnks, opt.confidence);
    c.n = sym("n", "1", n.mean, n.se, n.t);
    c.k = Param{"k", "N/m^(n+2)", std::exp(lk.mean), std::exp(lk.mean) * lk.se, std::exp(lk.mean - lk.t * lk.se),
                std::exp(lk.mean + lk.t * lk.se)};
    c.ln_k_se = lk.se;
    c.n_sd = n.sd;
    c.n_min = *std::min_element(ns.begin(), ns.end());
    c.n_max = *std::max_element(ns.begin(), ns.end());
    std::vector<double> at;
    for (const auto& f : c.trial_fits)
      if (f.ok) at.push_back(std::log(f.k_at(n.mean)));
    c.ln_k_sd = mean_t(at, opt.confidence).sd;
    c.intervals = "t over trials";
  }
  ModelFit g;
  const CombinedFit* self = &c;
  goodness(g, std::span<const CombinedFit>(self, 1), [&](double, double z) { return c.predict(z); });
  c.points = g.points;
  c.z_min_m = g.z_min_m;
  c.z_max_m = g.z_max_m;
  c.r2 = g.r2;
  c.rmse_pa = g.rmse_pa;
  c.ok = true;
  return c;
}

BekkerFit combine_bekker(std::span<const CombinedFit> plates, const FitOptions& opt) {
  BekkerFit out;
  out.fit.model = "bekker";
  const AllTrials a = all_trials(plates, opt.confidence);
  for (const auto& p : plates)
    if (p.ok) out.plate_radii_m.push_back(p.plate_diameter_m / 2);
  if (out.plate_radii_m.size() < 2) {
    out.message = "Bekker needs trials on at least two plate sizes";
    return out;
  }
  const long m = static_cast<long>(a.fits.size());
  Eigen::MatrixXd X(m, 2);
  Eigen::VectorXd y(m);
  for (long i = 0; i < m; ++i) {
    X(i, 0) = 2.0 / a.diameter[static_cast<size_t>(i)];
    X(i, 1) = 1.0;
    y(i) = a.fits[static_cast<size_t>(i)]->k_at(a.n.mean);
  }
  const Linear l = linear_over_trials(X, y, opt.confidence);
  if (!l.ok) {
    out.message = "the plate system over the trials is singular";
    return out;
  }
  out.kc = sym("kc", "N/m^(n+1)", l.b(0), l.se(0), l.t);
  out.kphi = sym("kphi", "N/m^(n+2)", l.b(1), l.se(1), l.t);
  out.n = sym("n", "1", a.n.mean, a.n.se, a.n.t);
  out.fit.params = {out.kc, out.kphi, out.n};
  out.fit.condition_number = l.cond;
  out.condition_number = plate_system_condition_number(out.plate_radii_m);
  out.ok = out.fit.ok = true;
  goodness(out.fit, plates, [&](double d, double z) { return out.predict(d, z); });
  set_bekker_verdict(out);
  return out;
}

ReeceFit combine_reece(std::span<const CombinedFit> plates, double c_pa, double gamma, const FitOptions& opt) {
  ReeceFit out = reece_inputs(c_pa, gamma);
  if (!out.message.empty()) return out;
  const bool with_c = c_pa > 0;
  int sizes = 0;
  for (const auto& p : plates) sizes += p.ok ? 1 : 0;
  if (sizes < (with_c ? 2 : 1)) {
    out.message = with_c ? "Reece with c > 0 needs trials on at least two plate sizes" : "no plate could be fitted";
    return out;
  }
  const AllTrials a = all_trials(plates, opt.confidence);
  const long m = static_cast<long>(a.fits.size());
  const long q = with_c ? 2 : 1;
  Eigen::MatrixXd X(m, q);
  Eigen::VectorXd y(m);
  for (long i = 0; i < m; ++i) {
    const double d = a.diameter[static_cast<size_t>(i)];
    if (with_c) X(i, 0) = c_pa;
    X(i, q - 1) = gamma * d / 2;
    y(i) = a.fits[static_cast<size_t>(i)]->k_at(a.n.mean) * std::pow(d, a.n.mean);
  }
  const Linear l = linear_over_trials(X, y, opt.confidence);
  if (!l.ok) {
    out.message = "the plate system over the trials is singular";
    return out;
  }
  if (with_c) out.kc_prime = sym("kc_prime", "1", l.b(0), l.se(0), l.t);
  out.kphi_prime = sym("kphi_prime", "1", l.b(q - 1), l.se(q - 1), l.t);
  out.n = sym("n", "1", a.n.mean, a.n.se, a.n.t);
  if (with_c) out.fit.params.push_back(out.kc_prime);
  out.fit.params.push_back(out.kphi_prime);
  out.fit.params.push_back(out.n);
  out.fit.condition_number = l.cond;
  out.ok = out.fit.ok = true;
  goodness(out.fit, plates, [&](double d, double z) { return out.predict(d, z); });
  return out;
}

}  // namespace soilsweep::fitting
