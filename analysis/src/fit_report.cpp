// The report of `soilsweep fit` (fit_report.hpp): the fits of each law, as JSON and as text.
#include "soilsweep/analysis/fit_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "appendf.hpp"
#include "soilsweep/fitting/bekker.hpp"
#include "soilsweep/fitting/offset.hpp"
#include "soilsweep/fitting/reece.hpp"
#include "soilsweep/fitting/stats.hpp"
#include "soilsweep/fitting/trials.hpp"
#include "soilsweep/fitting/two_segment.hpp"

namespace soilsweep::analysis {
namespace {

using namespace soilsweep::fitting;

constexpr double kKilo = 1e-3;  // N -> kN, Pa -> kPa

Json num(double v) { return json_number(v, kFitDigits); }
Json pair(double a, double b) { return json_numbers({a, b}, kFitDigits); }


// Cluster ids for a plate's pooled points when it has enough trials (see preprocess.hpp).
std::vector<int> clusters_of(const PlateData& p) {
  if (static_cast<int>(p.pooled.trials) >= kMinTrialsForClusterIntervals) return p.pooled.trial;
  return {};
}

// The contact corrections of a plate's trials: how many by each rule and the z0 range (m).
struct ContactSummary {
  int trials = 0, bracket = 0, seating = 0, file_zero = 0;
  double mean_m = 0, min_m = 0, max_m = 0;
};
ContactSummary contact_summary(const PlateData& p) {
  ContactSummary s;
  for (const auto& t : p.trials) {
    if (!t.touched) continue;
    const double z0 = t.contact.z0_m;
    s.min_m = s.trials ? std::min(s.min_m, z0) : z0;
    s.max_m = s.trials ? std::max(s.max_m, z0) : z0;
    s.mean_m += z0;
    ++s.trials;
    s.bracket += t.contact.how == "bracket";
    s.seating += t.contact.how == "seating offset";
    s.file_zero += t.contact.how == "file zero";
  }
  if (s.trials) s.mean_m /= s.trials;
  return s;
}

// "contact_correction_mm": the sinkage subtracted from the file's to put z = 0 at contact, over the
// plate's trials.
Json contact_json(const PlateData& p) {
  const ContactSummary s = contact_summary(p);
  return {{"mean", num(s.mean_m * 1e3)}, {"min", num(s.min_m * 1e3)},      {"max", num(s.max_m * 1e3)},
          {"bracket", s.bracket},        {"seating_offset", s.seating},    {"file_zero", s.file_zero}};
}

void contact_text(std::string& t, const PlateData& p) {
  const ContactSummary s = contact_summary(p);
  appendf(t, "  contact correction %.3g mm (%.3g to %.3g over %d trial(s): %d estimated before the first loaded "
          "sample, %d seating offset, %d file zero)\n",
          s.mean_m * 1e3, s.min_m * 1e3, s.max_m * 1e3, s.trials, s.bracket, s.seating, s.file_zero);
}

void param_text(std::string& t, const Param& p, double factor, const char* unit) {
  appendf(t, "  %-6s = %-12.6g 95%% [%.6g, %.6g] %s\n", p.name.c_str(), p.value * factor, p.lo * factor,
          p.hi * factor, unit);
}

// The per-plate combination of a Bernstein fit over trials (absent for pooled fits).
using Combined = std::vector<const CombinedFit*>;

void common_json(Json& j, const PlateData& p, const ModelFit& f, const CombinedFit* c) {
  j["r2"] = num(f.r2);
  j["rmse_kPa"] = num(f.rmse_pa * kKilo);
  j["points"] = f.points;
  j["trials"] = p.pooled.trials;
  j["z_min_m"] = num(f.z_min_m);
  j["z_max_m"] = num(f.z_max_m);
  j["aic"] = num(f.aic);
  j["bic"] = num(f.bic);
  j["condition_number"] = num(f.condition_number);
  j["intervals"] = c ? c->intervals : clusters_of(p).empty() ? "independent points" : "cluster-robust over trials";
  j["contact_correction_mm"] = contact_json(p);
  if (!c) {
    j["combined"] = "pooled points";
    return;
  }
  j["combined"] = "mean over trials";
  j["trials_fitted"] = c->trials;
  j["n_sd"] = num(c->n_sd);
  j["n_range"] = pair(c->n_min, c->n_max);
  j["ln_k_sd"] = num(c->ln_k_sd);
  Json& fits = j["trial_fits"] = Json::array();
  for (const auto& t : c->trial_fits) {
    Json tj = {{"trial", t.name}, {"ok", t.ok}};
    if (t.ok) {
      tj["trial_k_kN_per_m_n2"] = num(t.k * kKilo);
      tj["trial_n"] = num(t.n);
      tj["trial_points"] = t.points;
    } else {
      tj["message"] = t.message;
    }
    tj["contact_mm"] = num(t.contact_m * 1e3);
    fits.push_back(std::move(tj));
  }
}

// The parameters of a law: value, 95% interval and standard error, k in kN.
void params_json(Json& j, const ModelFit& f) {
  for (const auto& p : f.params) {
    const bool is_k = p.name == "k";
    const double fac = is_k ? kKilo : 1.0;
    std::string key = is_k ? "k_kN_per_m_n2" : (p.name == "z0" || p.name == "zb") ? p.name + "_m" : p.name;
    if (is_k && f.model == "two-segment") key = "k_kN_per_m_n1_2";
    const std::string base = is_k ? "k" : key;
    j[key] = num(p.value * fac);
    j[base + "_ci95"] = pair(p.lo * fac, p.hi * fac);
    j[base + "_se"] = num(p.se * fac);
  }
}

FitReport report_single(const FitRequest& a, const std::vector<PlateData>& plates, const std::vector<ModelFit>& fits,
                        const Combined& comb) {
  auto comb_of = [&](size_t i) { return i < comb.size() ? comb[i] : nullptr; };
  FitReport r;
  r.json = {{"law", a.law}, {"source", a.source}, {"zero_rule", a.zero}, {"fits", Json::array()}};
  for (size_t i = 0; i < plates.size(); ++i) {
    Json j = {{"plate_diameter_m", num(plates[i].diameter_m)}, {"ok", fits[i].ok}};
    if (fits[i].ok) {
      params_json(j, fits[i]);
      common_json(j, plates[i], fits[i], comb_of(i));
    } else {
      j["message"] = fits[i].message;
    }
    r.json["fits"].push_back(std::move(j));
  }
  std::string& t = r.text;
  appendf(t, "%s law fits of %s (k in kN/m^(n+2), 95%% intervals; %s; zero rule %s)\n", a.law.c_str(),
          a.source.c_str(), comb.empty() ? "all trial points pooled" : "each trial fitted, combined over trials",
          a.zero.c_str());
  for (size_t i = 0; i < plates.size(); ++i) {
    const ModelFit& f = fits[i];
    appendf(t, "plate %.4g m, %d trial(s):", plates[i].diameter_m, plates[i].pooled.trials);
    if (!f.ok) {
      appendf(t, " fit failed: %s\n", f.message.c_str());
      continue;
    }
    appendf(t, " %d points, z %.4g-%.4g mm, R2 %.4f, RMSE %.4g kPa, AIC %.2f, BIC %.2f\n", f.points,
            f.z_min_m * 1e3, f.z_max_m * 1e3, f.r2, f.rmse_pa * kKilo, f.aic, f.bic);
    for (const auto& p : f.params) {
      if (p.name == "k") param_text(t, p, kKilo, f.model == "two-segment" ? "kN/m^(n1+2)" : "kN/m^(n+2)");
      else if (p.name == "z0" || p.name == "zb") param_text(t, p, 1e3, "mm");
      else param_text(t, p, 1.0, "");
    }
    if (const CombinedFit* c = comb_of(i); c && c->trials > 1)
      appendf(t, "  between trials (%d fitted, %s): n sd %.3g (range %.4g-%.4g), k sd %.0f%% at n = %.4g\n",
              c->trials, c->intervals.c_str(), c->n_sd, c->n_min, c->n_max, 100 * c->ln_k_sd, c->n.value);
    contact_text(t, plates[i]);
  }
  return r;
}

FitReport report_compare(const FitRequest& a, const std::vector<PlateData>& plates) {
  FitReport r;
  r.json = {{"law", "compare"}, {"source", a.source}, {"plates", Json::array()}};
  appendf(r.text, "model comparison on %s (lower AIC/BIC is better)\n", a.source.c_str());
  for (const auto& p : plates) {
    FitOptions o = a.fit;
    o.clusters = clusters_of(p);
    const std::vector<ModelFit> fits{fit_bernstein_model(p.pooled.z_m, p.pooled.p_pa, o),
                                     fit_offset(p.pooled.z_m, p.pooled.p_pa, o),
                                     fit_two_segment(p.pooled.z_m, p.pooled.p_pa, o)};
    const ModelComparison cmp = compare_models(fits);
    Json models = Json::array();
    for (const auto& m : cmp.ranks)
      models.push_back({{"model", m.model}, {"aic", num(m.aic)}, {"bic", num(m.bic)}, {"delta_aic", num(m.delta_aic)},
                        {"delta_bic", num(m.delta_bic)}, {"aic_weight", num(m.aic_weight)}});
    r.json["plates"].push_back({{"plate_diameter_m", num(p.diameter_m)}, {"best_aic", cmp.best_aic},
                                {"best_bic", cmp.best_bic}, {"models", std::move(models)}});
    appendf(r.text, "plate %.4g m: best by AIC %s, by BIC %s\n", p.diameter_m, cmp.best_aic.c_str(), cmp.best_bic.c_str());
    for (const auto& m : cmp.ranks)
      appendf(r.text, "  %-12s AIC %10.2f (d %8.2f, weight %.3f)  BIC %10.2f (d %8.2f)\n", m.model.c_str(), m.aic,
              m.delta_aic, m.aic_weight, m.bic, m.delta_bic);
    for (const auto& f : fits)
      if (!f.ok) appendf(r.text, "  %-12s failed: %s\n", f.model.c_str(), f.message.c_str());
  }
  return r;
}

// The combined Bernstein law of each plate as a ModelFit (for the common report).
ModelFit as_model_fit(const CombinedFit& c) {
  ModelFit f;
  f.model = "bernstein";
  f.ok = c.ok;
  f.message = c.message;
  f.params = {c.k, c.n};
  f.points = c.points;
  f.z_min_m = c.z_min_m;
  f.z_max_m = c.z_max_m;
  f.r2 = c.r2;
  f.rmse_pa = c.rmse_pa;
  f.sse = c.rmse_pa * c.rmse_pa * c.points;
  f.aic = aic_from_sse(f.sse, c.points, 2);
  f.bic = bic_from_sse(f.sse, c.points, 2);
  f.condition_number = NAN;
  return f;
}

std::vector<CombinedFit> combine_plates(const std::vector<PlateData>& plates, const FitOptions& o) {
  std::vector<CombinedFit> out;
  for (const auto& p : plates) {
    out.push_back(combine_trials(p.trials, o));
    out.back().plate_diameter_m = p.diameter_m;
  }
  return out;
}

std::vector<PlateCurve> plate_curves(const std::vector<PlateData>& plates) {
  std::vector<PlateCurve> curves;
  int trials = 0;
  for (const auto& p : plates) trials = std::min(trials == 0 ? p.pooled.trials : trials, p.pooled.trials);
  for (const auto& p : plates)
    curves.push_back(PlateCurve{p.diameter_m, p.pooled.z_m, p.pooled.p_pa,
                                trials >= kMinTrialsForClusterIntervals ? p.pooled.trial : std::vector<int>{}});
  return curves;
}

Result<FitReport> report_bekker(const FitRequest& a, const std::vector<PlateData>& plates) {
  const FitOptions& o = a.fit;
  const BekkerFit b = a.pool ? fit_bekker(plate_curves(plates), o) : combine_bekker(combine_plates(plates, o), o);
  if (!b.ok) return Error{a.source + ": Bekker fit: " + b.message};
  FitReport r;
  Json diameters = Json::array();
  for (double radius : b.plate_radii_m) diameters.push_back(num(2 * radius));
  r.json = {{"law", "bekker"}, {"source", a.source}, {"b", "plate radius"},
            {"combined", a.pool ? "pooled points" : "mean over trials"}, {"zero_rule", a.zero},
            {"kc_kN_per_m_n1", num(b.kc.value * kKilo)}, {"kphi_kN_per_m_n2", num(b.kphi.value * kKilo)},
            {"n", num(b.n.value)}, {"kc_ci95", pair(b.kc.lo * kKilo, b.kc.hi * kKilo)},
            {"kphi_ci95", pair(b.kphi.lo * kKilo, b.kphi.hi * kKilo)}, {"n_ci95", pair(b.n.lo, b.n.hi)},
            {"condition_number", num(b.condition_number)}, {"ill_posed", b.ill_posed}, {"reason", b.reason},
            {"plate_diameters_m", std::move(diameters)},
            {"jacobian_condition_number", num(b.fit.condition_number)}, {"points", b.fit.points},
            {"r2", num(b.fit.r2)}, {"rmse_kPa", num(b.fit.rmse_pa * kKilo)}};
  std::string& t = r.text;
  appendf(t, "Bekker p = (kc/b + kphi) z^n over %zu plate sizes of %s (b = plate radius; %s; zero rule %s)\n",
          b.plate_radii_m.size(), a.source.c_str(),
          a.pool ? "all trial points pooled" : "n the mean over trials, kc and kphi over trials", a.zero.c_str());
  if (b.ill_posed) {
    const std::string why = b.reason.rfind("ill-posed: ", 0) == 0 ? b.reason.substr(11) : b.reason;
    appendf(t, "ILL-POSED decomposition: %s\n", why.c_str());
    appendf(t, "values below are what the least squares returns, NOT soil properties:\n");
  } else {
    appendf(t, "%s\n", b.reason.c_str());
  }
  param_text(t, b.kc, kKilo, "kN/m^(n+1)");
  param_text(t, b.kphi, kKilo, "kN/m^(n+2)");
  param_text(t, b.n, 1.0, "");
  appendf(t, "  plate-system condition number %.1f; %d points, R2 %.4f, RMSE %.4g kPa\n", b.condition_number,
          b.fit.points, b.fit.r2, b.fit.rmse_pa * kKilo);
  return r;
}

Result<FitReport> report_reece(const FitRequest& a, const std::vector<PlateData>& plates) {
  if (!a.c_kpa || !a.gamma_kn_m3)
    return Error{"--law reece needs --c-kpa (cohesion, kPa) and --gamma-kn-m3 (unit weight, kN/m^3)"};
  const FitOptions& o = a.fit;
  const double c = *a.c_kpa * 1e3, g = *a.gamma_kn_m3 * 1e3;
  const ReeceFit rf = a.pool ? fit_reece(plate_curves(plates), c, g, o) : combine_reece(combine_plates(plates, o), c, g, o);
  if (!rf.ok) return Error{a.source + ": Reece fit: " + rf.message};
  FitReport r;
  Json& j = r.json;
  j = {{"law", "reece"}, {"source", a.source}, {"b", "plate diameter (Eq. 3 as printed)"},
       {"combined", a.pool ? "pooled points" : "mean over trials"}, {"zero_rule", a.zero},
       {"c_kPa", num(*a.c_kpa)}, {"gamma_kN_per_m3", num(*a.gamma_kn_m3)}};
  for (const auto& p : rf.fit.params) {
    j[p.name] = num(p.value);
    j[p.name + "_ci95"] = pair(p.lo, p.hi);
  }
  j["condition_number"] = num(rf.fit.condition_number);
  j["points"] = rf.fit.points;
  j["r2"] = num(rf.fit.r2);
  j["rmse_kPa"] = num(rf.fit.rmse_pa * kKilo);
  appendf(r.text, "Reece p = (c kc' + gamma (b/2) kphi') (z/b)^n (Eq. 3 as printed; b = plate diameter), c = %g kPa, "
          "gamma = %g kN/m^3\n", *a.c_kpa, *a.gamma_kn_m3);
  for (const auto& p : rf.fit.params) param_text(r.text, p, 1.0, "");
  appendf(r.text, "  %d points, R2 %.4f, RMSE %.4g kPa\n", rf.fit.points, rf.fit.r2, rf.fit.rmse_pa * kKilo);
  return r;
}

}  // namespace

Result<FitReport> fit_report(const FitRequest& a, const std::vector<PlateData>& plates) {
  if (a.law == "bekker") return report_bekker(a, plates);
  if (a.law == "reece") return report_reece(a, plates);
  if (a.law == "compare") return report_compare(a, plates);
  std::vector<ModelFit> fits;
  if (a.law == "bernstein" && !a.pool) {
    const std::vector<CombinedFit> comb = combine_plates(plates, a.fit);
    Combined ptr;
    for (const auto& c : comb) {
      fits.push_back(as_model_fit(c));
      ptr.push_back(&c);
    }
    return report_single(a, plates, fits, ptr);
  }
  for (const auto& p : plates) {
    FitOptions po = a.fit;
    po.clusters = clusters_of(p);
    if (a.law == "bernstein") fits.push_back(fit_bernstein_model(p.pooled.z_m, p.pooled.p_pa, po));
    else if (a.law == "offset") fits.push_back(fit_offset(p.pooled.z_m, p.pooled.p_pa, po));
    else if (a.law == "two-segment") fits.push_back(fit_two_segment(p.pooled.z_m, p.pooled.p_pa, po));
    else return Error{"--law " + a.law + ": expected bernstein, bekker, reece, offset, two-segment or compare", 2};
  }
  return report_single(a, plates, fits, {});
}

}  // namespace soilsweep::analysis
