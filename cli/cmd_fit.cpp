// soilsweep fit CURVE.csv [--law bernstein|bekker|reece|offset|two-segment|compare] [--zmax Z] [--json]
// Fits a pressure-sinkage law to a measured (or exported simulated) curve file, one fit per plate
// size (Bekker and Reece: one joint fit over the plates). Bernstein, Bekker and Reece fit each
// trial and combine over trials (--pool: one fit of all points); the sinkage zero is estimated
// from the data (--zero paper|file: the paper's rule, the file's zero). JSON schema: docs/fitting.md.
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "fit_common.hpp"
#include "soilsweep/fitting/bekker.hpp"
#include "soilsweep/fitting/offset.hpp"
#include "soilsweep/fitting/reece.hpp"
#include "soilsweep/fitting/stats.hpp"
#include "soilsweep/fitting/trials.hpp"
#include "soilsweep/fitting/two_segment.hpp"

namespace soilsweep::cli {
namespace {

using fitcmd::Json;
using fitcmd::kKilo;
using namespace soilsweep::fitting;

struct FitArgs {
  std::string file;
  std::string law = "bernstein";
  double zmax = 0;
  bool json = false;
  std::string errors = "absolute";
  std::string robust = "none";
  double threshold_kpa = 0.1;
  bool keep_zero = false;
  std::string zero = "estimate";
  bool pool = false;
  std::optional<double> c_kpa, gamma_kn_m3;
};

// The per-plate combination of a Bernstein fit over trials (absent for pooled fits).
using Combined = std::vector<const CombinedFit*>;

void common_json(Json& j, const PlateData& p, const ModelFit& f, const CombinedFit* c) {
  j.num("r2", f.r2).num("rmse_kPa", f.rmse_pa * kKilo).integer("points", f.points);
  j.integer("trials", p.pooled.trials).num("z_min_m", f.z_min_m).num("z_max_m", f.z_max_m);
  j.num("aic", f.aic).num("bic", f.bic).num("condition_number", f.condition_number);
  if (c) j.str("intervals", c->intervals);
  else j.str("intervals", fitcmd::clusters_of(p).empty() ? "independent points" : "cluster-robust over trials");
  fitcmd::contact_json(j, p);
  if (!c) {
    j.str("combined", "pooled points");
    return;
  }
  j.str("combined", "mean over trials").integer("trials_fitted", c->trials);
  j.num("n_sd", c->n_sd).pair("n_range", c->n_min, c->n_max).num("ln_k_sd", c->ln_k_sd);
  j.begin_array("trial_fits");
  for (const auto& t : c->trial_fits) {
    j.begin_object().str("trial", t.name).boolean("ok", t.ok);
    if (t.ok) j.num("trial_k_kN_per_m_n2", t.k * kKilo).num("trial_n", t.n).integer("trial_points", t.points);
    else j.str("message", t.message);
    j.num("contact_mm", t.contact_m * 1e3).end_object();
  }
  j.end_array();
}

void print_param(const Param& p, double factor, const char* unit) {
  std::printf("  %-6s = %-12.6g 95%% [%.6g, %.6g] %s\n", p.name.c_str(), p.value * factor, p.lo * factor,
              p.hi * factor, unit);
}

void report_single(const FitArgs& a, const std::vector<PlateData>& plates, const std::vector<ModelFit>& fits,
                   const Combined& comb) {
  auto comb_of = [&](size_t i) { return i < comb.size() ? comb[i] : nullptr; };
  // Keys of the parameters of each law in JSON and the unit factor.
  auto keyed = [&](const ModelFit& f, Json& j) {
    for (const auto& p : f.params) {
      const bool is_k = p.name == "k";
      const double fac = is_k ? kKilo : 1.0;
      std::string key = is_k ? "k_kN_per_m_n2" : (p.name == "z0" || p.name == "zb") ? p.name + "_m" : p.name;
      if (is_k && f.model == "two-segment") key = "k_kN_per_m_n1_2";
      const std::string base = is_k ? "k" : key;
      j.num(key.c_str(), p.value * fac);
      j.pair((base + "_ci95").c_str(), p.lo * fac, p.hi * fac);
      j.num((base + "_se").c_str(), p.se * fac);
    }
  };
  if (a.json) {
    Json j;
    j.begin_object().str("law", a.law).str("source", a.file).str("zero_rule", a.zero).begin_array("fits");
    for (size_t i = 0; i < plates.size(); ++i) {
      j.begin_object().num("plate_diameter_m", plates[i].diameter_m).boolean("ok", fits[i].ok);
      if (fits[i].ok) {
        keyed(fits[i], j);
        common_json(j, plates[i], fits[i], comb_of(i));
      } else {
        j.str("message", fits[i].message);
      }
      j.end_object();
    }
    j.end_array().end_object();
    std::printf("%s\n", j.text().c_str());
    return;
  }
  std::printf("%s law fits of %s (k in kN/m^(n+2), 95%% intervals; %s; zero rule %s)\n", a.law.c_str(),
              a.file.c_str(), comb.empty() ? "all trial points pooled" : "each trial fitted, combined over trials",
              a.zero.c_str());
  for (size_t i = 0; i < plates.size(); ++i) {
    const ModelFit& f = fits[i];
    std::printf("plate %.4g m, %d trial(s):", plates[i].diameter_m, plates[i].pooled.trials);
    if (!f.ok) {
      std::printf(" fit failed: %s\n", f.message.c_str());
      continue;
    }
    std::printf(" %d points, z %.4g-%.4g mm, R2 %.4f, RMSE %.4g kPa, AIC %.2f, BIC %.2f\n", f.points,
                f.z_min_m * 1e3, f.z_max_m * 1e3, f.r2, f.rmse_pa * kKilo, f.aic, f.bic);
    for (const auto& p : f.params) {
      if (p.name == "k") print_param(p, kKilo, f.model == "two-segment" ? "kN/m^(n1+2)" : "kN/m^(n+2)");
      else if (p.name == "z0" || p.name == "zb") print_param(p, 1e3, "mm");
      else print_param(p, 1.0, "");
    }
    if (const CombinedFit* c = comb_of(i); c && c->trials > 1)
      std::printf("  between trials (%d fitted, %s): n sd %.3g (range %.4g-%.4g), k sd %.0f%% at n = %.4g\n",
                  c->trials, c->intervals.c_str(), c->n_sd, c->n_min, c->n_max, 100 * c->ln_k_sd, c->n.value);
    fitcmd::print_contact(plates[i]);
  }
}

void report_compare(const FitArgs& a, const std::vector<PlateData>& plates, const FitOptions& base) {
  Json j;
  if (a.json) j.begin_object().str("law", "compare").str("source", a.file).begin_array("plates");
  else std::printf("model comparison on %s (lower AIC/BIC is better)\n", a.file.c_str());
  for (const auto& p : plates) {
    FitOptions o = base;
    o.clusters = fitcmd::clusters_of(p);
    const std::vector<ModelFit> fits{fit_bernstein_model(p.pooled.z_m, p.pooled.p_pa, o),
                                     fit_offset(p.pooled.z_m, p.pooled.p_pa, o),
                                     fit_two_segment(p.pooled.z_m, p.pooled.p_pa, o)};
    const ModelComparison cmp = compare_models(fits);
    if (a.json) {
      j.begin_object().num("plate_diameter_m", p.diameter_m).str("best_aic", cmp.best_aic).str("best_bic", cmp.best_bic);
      j.begin_array("models");
      for (const auto& r : cmp.ranks)
        j.begin_object().str("model", r.model).num("aic", r.aic).num("bic", r.bic).num("delta_aic", r.delta_aic)
            .num("delta_bic", r.delta_bic).num("aic_weight", r.aic_weight).end_object();
      j.end_array().end_object();
    } else {
      std::printf("plate %.4g m: best by AIC %s, by BIC %s\n", p.diameter_m, cmp.best_aic.c_str(), cmp.best_bic.c_str());
      for (const auto& r : cmp.ranks)
        std::printf("  %-12s AIC %10.2f (d %8.2f, weight %.3f)  BIC %10.2f (d %8.2f)\n", r.model.c_str(), r.aic,
                    r.delta_aic, r.aic_weight, r.bic, r.delta_bic);
      for (const auto& f : fits)
        if (!f.ok) std::printf("  %-12s failed: %s\n", f.model.c_str(), f.message.c_str());
    }
  }
  if (a.json) {
    j.end_array().end_object();
    std::printf("%s\n", j.text().c_str());
  }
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

void report_bekker(const FitArgs& a, const std::vector<PlateData>& plates, const FitOptions& o) {
  const BekkerFit b = a.pool ? fit_bekker(plate_curves(plates), o) : combine_bekker(combine_plates(plates, o), o);
  if (!b.ok) throw ExitCode{fail(a.file + ": Bekker fit: " + b.message)};
  if (a.json) {
    Json j;
    j.begin_object().str("law", "bekker").str("source", a.file).str("b", "plate radius");
    j.str("combined", a.pool ? "pooled points" : "mean over trials").str("zero_rule", a.zero);
    j.num("kc_kN_per_m_n1", b.kc.value * kKilo).num("kphi_kN_per_m_n2", b.kphi.value * kKilo).num("n", b.n.value);
    j.pair("kc_ci95", b.kc.lo * kKilo, b.kc.hi * kKilo).pair("kphi_ci95", b.kphi.lo * kKilo, b.kphi.hi * kKilo);
    j.pair("n_ci95", b.n.lo, b.n.hi).num("condition_number", b.condition_number);
    j.boolean("ill_posed", b.ill_posed).str("reason", b.reason);
    j.begin_array("plate_diameters_m");
    for (double r : b.plate_radii_m) j.num(2 * r);
    j.end_array();
    j.num("jacobian_condition_number", b.fit.condition_number).integer("points", b.fit.points);
    j.num("r2", b.fit.r2).num("rmse_kPa", b.fit.rmse_pa * kKilo).end_object();
    std::printf("%s\n", j.text().c_str());
    return;
  }
  std::printf("Bekker p = (kc/b + kphi) z^n over %zu plate sizes of %s (b = plate radius; %s; zero rule %s)\n",
              b.plate_radii_m.size(), a.file.c_str(),
              a.pool ? "all trial points pooled" : "n the mean over trials, kc and kphi over trials", a.zero.c_str());
  if (b.ill_posed) {
    const std::string why = b.reason.rfind("ill-posed: ", 0) == 0 ? b.reason.substr(11) : b.reason;
    std::printf("ILL-POSED decomposition: %s\n", why.c_str());
    std::printf("values below are what the least squares returns, NOT soil properties:\n");
  } else {
    std::printf("%s\n", b.reason.c_str());
  }
  print_param(b.kc, kKilo, "kN/m^(n+1)");
  print_param(b.kphi, kKilo, "kN/m^(n+2)");
  print_param(b.n, 1.0, "");
  std::printf("  plate-system condition number %.1f; %d points, R2 %.4f, RMSE %.4g kPa\n", b.condition_number,
              b.fit.points, b.fit.r2, b.fit.rmse_pa * kKilo);
}

void report_reece(const FitArgs& a, const std::vector<PlateData>& plates, const FitOptions& o) {
  if (!a.c_kpa || !a.gamma_kn_m3)
    throw ExitCode{fail("--law reece needs --c-kpa (cohesion, kPa) and --gamma-kn-m3 (unit weight, kN/m^3)")};
  const double c = *a.c_kpa * 1e3, g = *a.gamma_kn_m3 * 1e3;
  const ReeceFit r = a.pool ? fit_reece(plate_curves(plates), c, g, o) : combine_reece(combine_plates(plates, o), c, g, o);
  if (!r.ok) throw ExitCode{fail(a.file + ": Reece fit: " + r.message)};
  if (a.json) {
    Json j;
    j.begin_object().str("law", "reece").str("source", a.file).str("b", "plate diameter (Eq. 3 as printed)");
    j.str("combined", a.pool ? "pooled points" : "mean over trials").str("zero_rule", a.zero);
    j.num("c_kPa", *a.c_kpa).num("gamma_kN_per_m3", *a.gamma_kn_m3);
    for (const auto& p : r.fit.params) {
      j.num(p.name.c_str(), p.value).pair((p.name + "_ci95").c_str(), p.lo, p.hi);
    }
    j.num("condition_number", r.fit.condition_number).integer("points", r.fit.points);
    j.num("r2", r.fit.r2).num("rmse_kPa", r.fit.rmse_pa * kKilo).end_object();
    std::printf("%s\n", j.text().c_str());
    return;
  }
  std::printf("Reece p = (c kc' + gamma (b/2) kphi') (z/b)^n (Eq. 3 as printed; b = plate diameter), c = %g kPa, "
              "gamma = %g kN/m^3\n", *a.c_kpa, *a.gamma_kn_m3);
  for (const auto& p : r.fit.params) print_param(p, 1.0, "");
  std::printf("  %d points, R2 %.4f, RMSE %.4g kPa\n", r.fit.points, r.fit.r2, r.fit.rmse_pa * kKilo);
}

}  // namespace

void register_fit(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  auto* cmd = app.add_subcommand("fit", "Fit a p-z law (Bernstein, Bekker, Reece, offset, two-segment) to a curve CSV");
  cmd->add_option("curve", a->file, "Curve CSV (format: shared/data/README.md)")->required();
  cmd->add_option("--law", a->law, "bernstein | bekker | reece | offset | two-segment | compare (AIC/BIC)")
      ->check(CLI::IsMember({"bernstein", "bekker", "reece", "offset", "two-segment", "compare"}));
  cmd->add_option("--zmax", a->zmax, "Use sinkage up to this depth, m (0 = all)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", a->json, "JSON output (schema in docs/fitting.md)");
  cmd->add_option("--errors", a->errors, "Noise model: absolute (least squares in Pa) | relative (in log p)")
      ->check(CLI::IsMember({"absolute", "relative"}));
  cmd->add_option("--robust", a->robust, "Robust weights against outliers: none | huber | cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_option("--threshold-kpa", a->threshold_kpa, "Non-zero pressure threshold for first contact, kPa")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--zero", a->zero,
                  "Sinkage zero: estimate (contact from the data, default) | paper (z = 0 at the first sample above "
                  "the threshold, the paper's rule for simulated traces) | file (the file's zero)")
      ->check(CLI::IsMember({"estimate", "paper", "file"}));
  cmd->add_flag("--keep-zero", a->keep_zero, "The file's sinkage zero (already-zeroed curves); same as --zero file");
  cmd->add_flag("--pool", a->pool,
                "Fit all trial points of a plate in one least squares (the earlier rule; cluster-robust intervals) "
                "instead of fitting each trial and combining over trials");
  cmd->add_option("--c-kpa", a->c_kpa, "Reece: soil cohesion c, kPa");
  cmd->add_option("--gamma-kn-m3", a->gamma_kn_m3, "Reece: soil unit weight gamma, kN/m^3");
  cmd->callback([a] {
    const MeasuredData data = fitcmd::read_curve_file(a->file);
    PreprocessOptions pre;
    pre.contact_threshold_pa = a->threshold_kpa * 1e3;
    if (a->keep_zero) a->zero = "file";
    pre.zero = fitcmd::zero_rule_of(a->zero);
    const std::vector<PlateData> plates = prepare_plates(data, pre);
    FitOptions o;
    o.z_max_m = a->zmax;
    o.errors = a->errors == "relative" ? ErrorModel::relative : ErrorModel::absolute;
    o.robust = a->robust == "huber" ? Robust::huber : a->robust == "cauchy" ? Robust::cauchy : Robust::none;
    if (a->law == "bekker") return report_bekker(*a, plates, o);
    if (a->law == "reece") return report_reece(*a, plates, o);
    if (a->law == "compare") return report_compare(*a, plates, o);
    std::vector<ModelFit> fits;
    if (a->law == "bernstein" && !a->pool) {
      const std::vector<CombinedFit> comb = combine_plates(plates, o);
      Combined ptr;
      for (const auto& c : comb) {
        fits.push_back(as_model_fit(c));
        ptr.push_back(&c);
      }
      return report_single(*a, plates, fits, ptr);
    }
    for (const auto& p : plates) {
      FitOptions po = o;
      po.clusters = fitcmd::clusters_of(p);
      if (a->law == "bernstein") fits.push_back(fit_bernstein_model(p.pooled.z_m, p.pooled.p_pa, po));
      else if (a->law == "offset") fits.push_back(fit_offset(p.pooled.z_m, p.pooled.p_pa, po));
      else fits.push_back(fit_two_segment(p.pooled.z_m, p.pooled.p_pa, po));
    }
    report_single(*a, plates, fits, {});
  });
}

}  // namespace soilsweep::cli
