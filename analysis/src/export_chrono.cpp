// export-soil --format chrono-scm (export_soil.hpp, docs/export.md): a Chrono SCM soil parameter set.
// Bekker kc, kphi, n are the joint fit over the soil's stored curves at every plate diameter, computed as
// `soilsweep fit CURVES.csv --law bekker` computes it (default preprocessing and options: each trial
// fitted, combined over trials, fitting/trials.hpp) on the curves of soil_curves(); when that fit is
// ill-posed or has one plate, the Bernstein law of the job's plate with kc = 0, kphi = k.
#include <cmath>
#include <string>
#include <vector>

#include "export_common.hpp"
#include "soilsweep/analysis/export_soil.hpp"
#include "soilsweep/fitting/preprocess.hpp"
#include "soilsweep/fitting/trials.hpp"

namespace soilsweep::analysis {
namespace {

using exportfmt::num;

Json number(double v) { return json_number(v); }
Json interval(const fitting::Param& p) { return json_numbers({p.lo, p.hi}); }

constexpr const char* kShearNote = "needs the shear response (not simulated yet)";

}  // namespace

SoilExport chrono_scm(const StoredSoil& soil) {
  SoilExport out;
  const db::ResultView& job = soil.job.row;
  // The fit of `soilsweep fit --law bekker` (cli/cmd_fit.cpp with its defaults).
  const std::vector<fitting::PlateData> plates =
      fitting::prepare_plates(soil_curves(soil), fitting::PreprocessOptions{});
  const fitting::FitOptions opt;
  std::vector<fitting::CombinedFit> combined;
  for (const auto& p : plates) {
    combined.push_back(fitting::combine_trials(p.trials, opt));
    combined.back().plate_diameter_m = p.diameter_m;
  }
  const fitting::BekkerFit b = fitting::combine_bekker(combined, opt);
  const bool bekker = b.ok && !b.ill_posed;

  double kc = NAN, kphi = NAN, n = NAN;
  Json fit = Json::object();
  Json warnings = Json::array();
  fit["bekker"] = {{"ok", b.ok}};
  Json& bj = fit["bekker"];
  if (b.ok) {
    Json diameters = Json::array();
    for (double radius : b.plate_radii_m) diameters.push_back(number(2 * radius));
    bj["ill_posed"] = b.ill_posed;
    bj["reason"] = b.reason;
    bj["kc_N_per_m_n1"] = number(b.kc.value);
    bj["kc_ci95"] = interval(b.kc);
    bj["kphi_N_per_m_n2"] = number(b.kphi.value);
    bj["kphi_ci95"] = interval(b.kphi);
    bj["n"] = number(b.n.value);
    bj["n_ci95"] = interval(b.n);
    bj["plate_diameters_m"] = std::move(diameters);
    bj["condition_number"] = number(b.condition_number);
    bj["points"] = b.fit.points;
    bj["r2"] = number(b.fit.r2);
  } else {
    bj["message"] = b.message;
  }
  if (bekker) {
    kc = b.kc.value;
    kphi = b.kphi.value;
    n = b.n.value;
    fit["law"] = "bekker";
  } else {
    const std::string why = "Bekker fit: " + (b.ok ? b.reason : b.message);
    const fitting::CombinedFit* own = nullptr;
    for (const auto& c : combined)
      if (std::abs(c.plate_diameter_m - job.diameter_m) < 1e-9 && c.ok) own = &c;
    std::string instead;
    if (own) {
      kc = 0;
      kphi = own->k.value;
      n = own->n.value;
      fit["law"] = "bernstein";
      fit["bernstein"] = {{"plate_diameter_m", number(own->plate_diameter_m)},
                          {"k_N_per_m_n2", number(own->k.value)},
                          {"k_ci95", interval(own->k)},
                          {"n", number(own->n.value)},
                          {"n_ci95", interval(own->n)},
                          {"trials", own->trials},
                          {"r2", number(own->r2)}};
      instead = "the Bernstein law of the " + num(job.diameter_m) + " m plate is given instead (kc = 0, kphi = k)";
    } else if (job.fit_ok) {
      kc = 0;
      kphi = job.k_si;
      n = job.n;
      fit["law"] = "bernstein (stored fit)";
      instead = "no trial of the " + num(job.diameter_m) +
                " m plate could be fitted again; the job's stored "
                "Bernstein law is given instead (kc = 0, kphi = k)";
    } else {
      fit["law"] = nullptr;
      instead = "no law could be fitted to the job's plate; the Bekker keys are null";
    }
    out.warnings.push_back("chrono-scm: " + why + "; " + instead);
    warnings.push_back(why + "; " + instead);
  }
  fit["method"] =
      "soilsweep fit --law bekker on the soil's stored curves (each trial fitted, combined over trials; "
      "zero rule estimate); b = plate radius";
  fit["trials"] = soil.runs.size();

  Json j;
  // SCMTerrain::SetSoilParameters, in its order (SI: Pa, m, degrees).
  j["Bekker_Kphi_N_per_m_n2"] = number(kphi);
  j["Bekker_Kc_N_per_m_n1"] = number(kc);
  j["Bekker_n"] = number(n);
  j["Mohr_cohesion_Pa"] = nullptr;
  j["Mohr_friction_deg"] = nullptr;
  j["Janosi_shear_m"] = nullptr;
  j["elastic_K_Pa_per_m"] = number(4e8);
  j["damping_R_Pa_s_per_m"] = number(0);
  j["notes"] = {
      {"Bekker_Kphi_N_per_m_n2", "p = (Kc / b + Kphi) z^n; N/m^(n+2) = Pa/m^n, SetSoilParameters' Bekker_Kphi"},
      {"Bekker_Kc_N_per_m_n1",
       "N/m^(n+1) = Pa/m^(n-1); b is the plate radius here, as Chrono SCM's b = 2 area / "
       "perimeter of a contact patch (the radius of a circle)"},
      {"Mohr_cohesion_Pa", kShearNote},
      {"Mohr_friction_deg", kShearNote},
      {"Janosi_shear_m", kShearNote},
      {"elastic_K_Pa_per_m",
       "default, not fitted: the stored curves are loading branches only; a stiff K with R = 0 "
       "is the original SCM (Bekker loading). Chrono raises K to at least Kphi; its demos use "
       "4e7 to 4e8"},
      {"damping_R_Pa_s_per_m",
       "default, not fitted: 0 = the original SCM (no vertical damping); Chrono's demos use 3e4"}};
  j["warnings"] = std::move(warnings);
  j["fit"] = std::move(fit);
  Json runs = Json::array();
  for (const auto& r : soil.runs)
    runs.push_back(
        {{"job", std::to_string(r.row.job_id)}, {"plate_diameter_m", number(r.row.diameter_m)}, {"seed", r.row.seed}});
  j["source"] = {{"format", "soilsweep export-soil --format chrono-scm"},
                 {"database", soil.source},
                 {"job", std::to_string(job.job_id)},
                 {"job_key", job.job_key},
                 {"soilsweep_version", SOILSWEEP_VERSION},
                 {"engine_version", job.engine_version},
                 {"k_kN_per_m_n2", number(job.k_si * 1e-3)},
                 {"n", number(job.n)},
                 {"porosity", number(job.porosity)},
                 {"plate_diameter_m", number(job.diameter_m)},
                 {"runs", std::move(runs)}};
  out.text = j.dump(2) + "\n";
  return out;
}

}  // namespace soilsweep::analysis
