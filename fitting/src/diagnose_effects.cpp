// Detectors: plate_size_effect, unload_reload, outliers, and the simulation-only effects when
// no simulated data are at hand (docs/diagnosis.md).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "diagnose_internal.hpp"
#include "soilsweep/fitting/stats.hpp"

namespace soilsweep::fitting::diagnose {

double wong_unload_p(const UnloadBranch& b, double z_m, double k0, double au) {
  return std::max(0.0, b.p_u - (k0 + au * b.z_u) * (b.z_u - z_m));
}

double PlateLaw::predict_ln(double z_m, double radius_m, bool size_dependent) const {
  if (!(z_m > 0)) return -std::numeric_limits<double>::infinity();
  if (!size_dependent) return ln_k + n * std::log(z_m);
  return ln_k0 + beta * std::log(radius_m / b_ref_m) + n * std::log(z_m);
}

std::vector<double> plate_sizes(const std::vector<TrialAnalysis>& trials) {
  std::vector<double> out;
  for (const auto& t : trials) {
    const double b = std::round(t.plate_diameter_m * 1e4) / 1e4;
    if (std::find_if(out.begin(), out.end(), [&](double x) { return std::abs(x - b) < 5e-5; }) == out.end())
      out.push_back(b);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace detail {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Column-normalised condition number of a design matrix.
double condition_number(Eigen::MatrixXd A) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    const double nrm = A.col(j).norm();
    if (nrm > 0) A.col(j) /= nrm;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  const auto& s = svd.singularValues();
  return s[s.size() - 1] > 0 ? s[0] / s[s.size() - 1] : std::numeric_limits<double>::infinity();
}

// Pooled linear fit of ln p over every window point of every trial, with and without a
// ln(b/b_ref) term: the soil-level law a database match assumes (one k, n for the soil).
void fit_plate_law(Diagnosis& d) {
  PlateLaw& L = d.plate_law;
  std::vector<double> lz, lb, lp;
  double lbref = 0;
  for (const auto& tr : d.trials) lbref += std::log(0.5 * tr.plate_diameter_m);
  if (d.trials.empty()) return;
  lbref /= static_cast<double>(d.trials.size());
  L.b_ref_m = std::exp(lbref);
  for (const auto& tr : d.trials)
    for (size_t i : tr.window) {
      lz.push_back(std::log(tr.z_m[i]));
      lb.push_back(std::log(0.5 * tr.plate_diameter_m) - lbref);
      lp.push_back(std::log(tr.p_pa[i]));
    }
  const auto m = static_cast<Eigen::Index>(lz.size());
  if (m < 4) return;
  Eigen::MatrixXd A0(m, 2), A1(m, 3);
  Eigen::VectorXd y(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto u = static_cast<size_t>(i);
    A0(i, 0) = 1;
    A0(i, 1) = lz[u];
    A1(i, 0) = 1;
    A1(i, 1) = lb[u];
    A1(i, 2) = lz[u];
    y[i] = lp[u];
  }
  const Eigen::VectorXd c0 = A0.colPivHouseholderQr().solve(y);
  L.ln_k = c0[0];
  L.n = c0[1];
  const bool sized = plate_sizes(d.trials).size() >= 2;
  const Eigen::VectorXd c1 = sized ? Eigen::VectorXd(A1.colPivHouseholderQr().solve(y)) : Eigen::VectorXd();
  L.ln_k0 = sized ? c1[0] : c0[0];
  L.beta = sized ? c1[1] : 0.0;
  L.n_sized = sized ? c1[2] : c0[1];
  L.ok = true;
}

Estimate interval(const std::string& name, double v, double se, double t) {
  return {name, v, v - t * se, v + t * se, std::isfinite(se)};
}

}  // namespace


Effect not_evaluable(const std::string& id, const std::string& needs) {
  Effect e;
  e.id = id;
  e.evaluable = false;
  e.evidence.push_back({"status", std::string("not evaluable: needs ") + needs});
  if (id == "particle_scale") {
    e.cause = "simulated grains too coarse for the plate (plate/grain diameter ratio too small), "
              "so the simulated response depends on grain size";
    e.extension = "finer particles, checked by a grain-size convergence study";
  } else if (id == "container_effect") {
    e.cause = "the simulated box is too small for the plate, so walls carry load and stiffen the response";
    e.extension = "larger box, checked by a box-size convergence study";
  }
  return e;
}

Effect detect_plate_size(Diagnosis& d, const Options& opt) {
  Effect e;
  e.id = "plate_size_effect";
  e.cause = "pressure at a given sinkage depends on plate size: Bekker's kc/b (cohesive soils, "
            "smaller plate stiffer) or Reece's gamma b term (frictional soils, larger plate stiffer)";
  e.extension = "simulate at least three plate sizes spanning a ratio >= 2 and store the Reece form "
                "in the database; analysis: a size-dependent law ln k = ln k0 + beta ln(b/b_ref)";
  fit_plate_law(d);
  const std::vector<double> sizes = plate_sizes(d.trials);
  e.evidence.push_back({"plate_diameters_m", sizes});
  if (sizes.size() < 2) {
    e.evaluable = false;
    e.evidence.push_back({"status", std::string("not evaluable: needs curves from at least two plate sizes")});
    return e;
  }
  // Pressure of every trial's chosen shape model at one reference sinkage inside the depth
  // range all trials share: model-independent, and k's unit does not depend on n.
  double lo = d.shared_z_lo_m, hi = d.shared_z_hi_m;
  if (!(hi > lo && lo > 0)) {
    std::vector<double> l, h;
    for (const auto& t : d.trials) { l.push_back(t.best.z_lo); h.push_back(t.best.z_hi); }
    std::sort(l.begin(), l.end());
    std::sort(h.begin(), h.end());
    lo = l[l.size() / 2];
    hi = h[h.size() / 2];
  }
  const double z_ref = std::sqrt(lo * hi);
  std::vector<double> x, y, r, nloc;
  for (const auto& t : d.trials) {
    const double v = t.best.predict_ln(z_ref);
    if (!std::isfinite(v)) continue;
    x.push_back(std::log(t.plate_diameter_m));
    r.push_back(0.5 * t.plate_diameter_m);
    y.push_back(v);
    nloc.push_back(t.best.local_exponent(z_ref));
  }
  const LinReg reg = linear_regression(x, y);
  if (!reg.ok) {
    e.evidence.push_back({"status", std::string("regression on plate size failed")});
    return e;
  }
  // One curve per plate size: the size exponent and the Bekker split are exact, but there is
  // no trial scatter to test them against.
  const bool testable = reg.dof >= 1;
  if (!testable)
    e.evidence.push_back({"status", std::string("one curve per plate size: size exponent and Bekker split "
                                                "reported, no trial-level test (needs >= 3 trials)")});
  const double tq = testable ? student_t_quantile(0.975, reg.dof) : kNaN;
  const double pv = testable ? t_pvalue(reg.c1 / reg.se1, reg.dof) : kNaN;
  const double lr = std::log(sizes.back() / sizes.front());
  e.evidence.push_back({"z_ref_m", z_ref});
  e.evidence.push_back({"trials", static_cast<long>(y.size())});
  e.evidence.push_back({"size_p_value", pv});
  e.evidence.push_back({"p_value_threshold", opt.p_value});
  e.evidence.push_back({"trial_scatter_ln_p", reg.sigma});
  e.parameters.push_back(interval("size_exponent", reg.c1, reg.se1, tq));
  e.parameters.push_back({"pressure_ratio_largest_to_smallest", std::exp(reg.c1 * lr),
                          std::exp((reg.c1 - tq * reg.se1) * lr), std::exp((reg.c1 + tq * reg.se1) * lr), true});

  // Bekker p = (kc/b + kphi) z^n and Reece (as the paper prints Eq. 3, b = plate radius)
  // k b^n = A + B b, both on the trials' k at the shared exponent.
  double ns = 0;
  for (double v : nloc) ns += v;
  ns /= static_cast<double>(nloc.size());
  std::vector<double> k(y.size()), inv_r(y.size()), kbn(y.size());
  for (size_t j = 0; j < y.size(); ++j) {
    k[j] = std::exp(y[j] - ns * std::log(z_ref));
    inv_r[j] = 1.0 / r[j];
    kbn[j] = k[j] * std::pow(r[j], ns);
  }
  const LinReg bek = linear_regression(inv_r, k);
  const LinReg ree = linear_regression(r, kbn);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(y.size()), 2);
  for (size_t j = 0; j < y.size(); ++j) {
    A(static_cast<Eigen::Index>(j), 0) = inv_r[j];
    A(static_cast<Eigen::Index>(j), 1) = 1.0;
  }
  const double cond = condition_number(A);
  double sse_b = 0, sse_r = 0;
  for (size_t j = 0; j < y.size(); ++j) {
    sse_b += std::pow(k[j] - (bek.c0 + bek.c1 * inv_r[j]), 2);
    sse_r += std::pow(k[j] - (ree.c0 + ree.c1 * r[j]) / std::pow(r[j], ns), 2);
  }
  const int T = static_cast<int>(y.size());
  // With two plate sizes both laws pass through the two plate means: no comparison.
  const double d_aic = sizes.size() >= 3 ? aic_from_sse(sse_b, T, 2) - aic_from_sse(sse_r, T, 2) : kNaN;
  const Estimate kc = interval("bekker_kc_kN_per_m_n1", bek.c1 / 1e3, bek.se1 / 1e3, tq);
  const Estimate kphi = interval("bekker_kphi_kN_per_m_n2", bek.c0 / 1e3, bek.se0 / 1e3, tq);
  const bool ill = !testable || cond > 100 || !(kc.lo > 0) || !(kphi.lo > 0);
  e.parameters.push_back(kc);
  e.parameters.push_back(kphi);
  e.parameters.push_back({"bekker_n", ns, ns, ns, false});
  e.evidence.push_back({"bekker_condition_number", cond});
  e.evidence.push_back({"bekker_ill_posed", ill});
  e.evidence.push_back({"bekker_reason",
                        std::string(!ill ? "kc and kphi positive with intervals clear of zero"
                                    : !testable ? (bek.c1 < 0 ? "one curve per plate (no intervals); kc < 0: larger plate stiffer"
                                                              : "one curve per plate: no intervals")
                                    : cond > 100 ? "plate sizes too close: condition number > 100"
                                    : bek.c1 < 0 ? "kc < 0: larger plate stiffer (Reece-type), not Bekker physics"
                                                 : "kc or kphi interval includes zero")});
  e.evidence.push_back({"delta_aic_bekker_minus_reece", d_aic});
  e.evidence.push_back({"law_preferred",
                        std::string(sizes.size() < 3 ? "undecidable with two plate sizes"
                                    : d_aic > 2 ? "reece" : d_aic < -2 ? "bekker" : "neither (|dAIC| <= 2)")});
  e.evidence.push_back({"form", std::string(reg.c1 > 0 ? "larger plate stiffer (Reece-type, frictional)"
                                                       : "smaller plate stiffer (Bekker kc/b > 0, cohesive)")});
  e.detected = testable && pv < opt.p_value;
  // Gain: spread of the plate means of ln p(z_ref) about a size-independent level vs about the
  // fitted size law.
  double before = 0, after = 0, gm = 0;
  for (double v : y) gm += v;
  gm /= static_cast<double>(y.size());
  for (double b : sizes) {
    double s = 0;
    int cnt = 0;
    for (size_t j = 0; j < y.size(); ++j)
      if (std::abs(2 * r[j] - b) < 5e-5) { s += y[j]; ++cnt; }
    if (!cnt) continue;
    s /= cnt;
    before += (s - gm) * (s - gm);
    after += std::pow(s - (reg.c0 + reg.c1 * std::log(b)), 2);
  }
  e.gain_metric = "rms_ln_p_plate_means_at_z_ref";
  e.error_before = std::sqrt(before / static_cast<double>(sizes.size()));
  e.error_after = std::sqrt(after / static_cast<double>(sizes.size()));
  return e;
}

Effect detect_unload_reload(Diagnosis& d, const Options& opt) {
  Effect e;
  e.id = "unload_reload";
  e.cause = "unloading is elastic: the plate rebounds along a line whose slope k0 + Au z_u "
            "grows with the sinkage z_u where unloading began (Wong)";
  e.extension = "unload cycles in the bevameter procedure; contact stiffness (EEPA k2, plasticity ratio) "
                "calibrated against k0 and Au";
  std::vector<double> zu, slope;
  long excursions = 0;
  for (const auto& t : d.trials)
    for (const auto& b : t.unloads) {
      ++excursions;
      if (b.ok) { zu.push_back(b.z_u); slope.push_back(b.slope_pa_per_m); }
    }
  e.evidence.push_back({"excursions", excursions});
  e.evidence.push_back({"branches_with_slope", static_cast<long>(zu.size())});
  e.evidence.push_back({"unload_drop_threshold", opt.unload_drop});
  if (excursions == 0) {
    e.evaluable = false;
    e.evidence.push_back({"status", std::string("not evaluable: needs unload-reload cycles in the procedure "
                                                "(no pressure drop >= 30% of the running maximum in the data)")});
    return e;
  }
  if (zu.size() < 2) {
    e.evidence.push_back({"status", std::string("fewer than two unloading branches with >= 3 points")});
    return e;
  }
  double k0 = 0, au = 0, k0_se = kNaN, au_se = kNaN, tq = 1.96;
  const LinReg reg = linear_regression(zu, slope);
  if (reg.ok && reg.dof >= 1) {
    k0 = reg.c0;
    au = reg.c1;
    k0_se = reg.se0;
    au_se = reg.se1;
    tq = student_t_quantile(0.975, reg.dof);
    e.evidence.push_back({"au_p_value", t_pvalue(reg.c1 / reg.se1, reg.dof)});
  } else {
    const MeanTest m = mean_test(slope);
    k0 = m.mean;
    e.evidence.push_back({"status", std::string("all branches at one depth: Au not identifiable, k0 = mean slope")});
  }
  d.unload_k0_pa_per_m = k0;
  d.unload_au_pa_per_m2 = au;
  e.parameters.push_back(interval("k0_kN_per_m3", k0 / 1e3, k0_se / 1e3, tq));
  e.parameters.push_back(interval("Au_kN_per_m4", au / 1e3, au_se / 1e3, tq));
  e.detected = true;
  // Gain on the unload-reload points: the virgin loading law vs Wong's line.
  double before = 0, after = 0;
  long cnt = 0;
  for (const auto& t : d.trials)
    for (const auto& b : t.unloads)
      for (size_t i = b.start + 1; i < b.end; ++i) {
        if (std::find(t.spikes.begin(), t.spikes.end(), i) != t.spikes.end()) continue;
        const double pv = t.best.predict(t.z_m[i]);
        before += std::pow(t.p_pa[i] - (std::isfinite(pv) ? pv : 0.0), 2);
        after += std::pow(t.p_pa[i] - wong_unload_p(b, t.z_m[i], k0, au), 2);
        ++cnt;
      }
  e.gain_metric = "rmse_p_kPa_on_unload_points";
  e.error_before = cnt ? 1e-3 * std::sqrt(before / cnt) : kNaN;
  e.error_after = cnt ? 1e-3 * std::sqrt(after / cnt) : kNaN;
  return e;
}

Effect detect_outliers(const Diagnosis& d, const Options& opt) {
  Effect e;
  e.id = "outliers";
  e.cause = "the displacement sensor glitches: isolated sinkage readings jump by tens to hundreds "
            "of mm and return, which no soil response can do";
  e.extension = "drop the spikes and refit robustly (Cauchy IRLS weights)";
  long spikes = 0, points = 0;
  double before = 0, after = 0;
  int with = 0;
  for (const auto& t : d.trials) {
    spikes += static_cast<long>(t.spikes.size());
    points += static_cast<long>(t.z_m.size());
    if (t.spikes.empty() || !t.naive.ok || !t.robust.ok) continue;
    double b = 0, a = 0;
    for (size_t i : t.window) {
      const double lp = std::log(t.p_pa[i]);
      b += std::pow(lp - t.naive.predict_ln(t.z_m[i]), 2);
      a += std::pow(lp - t.robust.predict_ln(t.z_m[i]), 2);
    }
    before += std::sqrt(b / static_cast<double>(t.window.size()));
    after += std::sqrt(a / static_cast<double>(t.window.size()));
    ++with;
  }
  e.evidence.push_back({"spikes", spikes});
  e.evidence.push_back({"points", points});
  e.evidence.push_back({"rule", std::string("sinkage departs from the monotone response by > max(") +
                                    std::to_string(opt.spike_sigmas) + " robust step scales, " +
                                    std::to_string(opt.spike_span_fraction) + " x sinkage span)"});
  e.parameters.push_back({"spikes", static_cast<double>(spikes), 0, 0, false});
  e.parameters.push_back({"spike_fraction", points ? static_cast<double>(spikes) / points : 0.0, 0, 0, false});
  e.detected = spikes > 0;
  e.gain_metric = "rmse_ln_p_on_clean_points";
  e.error_before = with ? before / with : kNaN;
  e.error_after = with ? after / with : kNaN;
  return e;
}

}  // namespace detail

Effect size_effect(const std::string& id, const std::vector<SizeSeries>& series, const SizeContext& ctx) {
  const bool grain = id == "particle_scale";
  Effect e = detail::not_evaluable(id, "");
  e.evidence.clear();
  const SizeSeries* pick = nullptr;
  for (const auto& s : series) {
    if (s.points.size() < 2) continue;
    if (!pick || (s.contains_best_match && !pick->contains_best_match) ||
        (s.contains_best_match == pick->contains_best_match && s.points.size() > pick->points.size()))
      pick = &s;
  }
  e.evidence.push_back({"soils", ctx.soils});
  e.evidence.push_back({grain ? "sphere_radii_m" : "box_sides_m", ctx.sizes_m});
  const std::string what = grain ? "grain" : "box";
  if (!pick) {
    e.evidence.push_back({"status", std::string("not evaluable: needs simulated results at two or more ") + what +
                                        " sizes of otherwise identical soils (the database holds no " + what +
                                        "-size series)"});
    return e;
  }
  if (ctx.measured_trials < 2 || !(ctx.measured_sd_ln_p > 0)) {
    e.evidence.push_back({"status", std::string("not evaluable: the measured resolution needs >= 2 trials on the matched plate")});
    return e;
  }
  e.evaluable = true;
  std::vector<SizePoint> pts = pick->points;
  // Most converged first: finest grains, largest boxes.
  std::sort(pts.begin(), pts.end(), [&](const SizePoint& a, const SizePoint& b) {
    return grain ? a.size_m < b.size_m : a.size_m > b.size_m;
  });
  const double change = std::abs(pts[0].ln_p_ref - pts[1].ln_p_ref);
  const double se_meas = ctx.measured_sd_ln_p / std::sqrt(static_cast<double>(ctx.measured_trials));
  const bool sim_known = std::isfinite(pts[0].se_ln_p_ref) && std::isfinite(pts[1].se_ln_p_ref);
  // Welch-Satterthwaite: the combined standard error and its degrees of freedom (measured trials - 1,
  // replicates - 1 for each soil); the 97.5 % Student-t quantile (three seeds give 2 dof: the
  // replicate sd itself is uncertain, and 1.96 would report ~3 % of converged series).
  double var = se_meas * se_meas, den = std::pow(se_meas, 4) / std::max(1, ctx.measured_trials - 1);
  if (sim_known)
    for (int i = 0; i < 2; ++i) {
      const double v = pts[i].se_ln_p_ref * pts[i].se_ln_p_ref;
      var += v;
      den += v * v / std::max(1, pts[i].replicates - 1);
    }
  const double dof = den > 0 ? var * var / den : 1e9;
  const double quantile = student_t_quantile(0.975, dof);
  const double resolution = quantile * std::sqrt(var);
  std::vector<double> x, y, sizes, ratios, lps;
  for (const auto& p : pts) {
    x.push_back(std::log(p.size_m));
    y.push_back(p.ln_p_ref);
    sizes.push_back(p.size_m);
    ratios.push_back(p.ratio);
    lps.push_back(p.ln_p_ref);
  }
  const LinReg reg = linear_regression(x, y);
  e.evidence.push_back({"series", pick->label});
  e.evidence.push_back({"series_holds_best_match", pick->contains_best_match});
  e.evidence.push_back({"plate_diameter_m", pick->plate_diameter_m});
  e.evidence.push_back({"z_ref_m", ctx.z_ref_m});
  e.evidence.push_back({grain ? "series_sphere_radii_m" : "series_box_sides_m", sizes});
  e.evidence.push_back({grain ? "plate_to_grain_diameter_ratios" : "box_to_plate_ratios", ratios});
  e.evidence.push_back({"ln_p_ref", lps});
  e.evidence.push_back({"ln_p_change_two_most_converged", change});
  e.evidence.push_back({"measured_se_ln_p", se_meas});
  e.evidence.push_back({"replicates_two_most_converged",
                        std::vector<double>{static_cast<double>(pts[0].replicates), static_cast<double>(pts[1].replicates)}});
  e.evidence.push_back({"simulated_se_ln_p_two_most_converged", std::vector<double>{pts[0].se_ln_p_ref, pts[1].se_ln_p_ref}});
  e.evidence.push_back({"simulated_scatter",
                        std::string(sim_known ? "known: replicate seeds of both soils"
                                              : "unknown: one seed per soil, left out of the threshold (a change "
                                                "may be seed scatter; run the series with seeds: [...])")});
  e.evidence.push_back({"measured_resolution_ln_p", 1.96 * se_meas});
  e.evidence.push_back({"threshold_ln_p", resolution});
  e.evidence.push_back({"threshold_dof", dof});
  e.evidence.push_back({"rule", std::string("detected when the two ") + (grain ? "finest grain sizes" : "largest boxes") +
                                    " differ at z_ref by more than t(0.975, Welch dof) x sqrt(se_measured^2 + se_sim1^2 + se_sim2^2)"});
  e.parameters.push_back({grain ? "grain_size_exponent" : "box_size_exponent", reg.ok ? reg.c1 : std::numeric_limits<double>::quiet_NaN(), 0, 0, false});
  e.parameters.push_back({grain ? "plate_to_grain_ratio_finest" : "box_to_plate_ratio_largest", pts[0].ratio, 0, 0, false});
  e.parameters.push_back({"ln_p_change", change, 0, 0, false});
  e.detected = change > resolution;
  e.gain_metric = "rmse_ln_p_vs_measured";
  e.error_before = pts.back().rmse_lnp;  // least converged (coarsest grains / smallest box)
  e.error_after = pts.front().rmse_lnp;
  return e;
}

}  // namespace soilsweep::fitting::diagnose
