// JSON and Markdown renderings of a diagnosis (schema: docs/diagnosis.md, "JSON output"). Numbers
// of the JSON have 6 significant digits (kDiagnoseDigits), as the Markdown prints them.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "soilsweep/analysis/diagnose.hpp"
#include "soilsweep/analysis/json.hpp"

namespace soilsweep::analysis {
namespace {

namespace dg = fitting::diagnose;

Json num(double v) { return json_number(v, kDiagnoseDigits); }
Json nums(const std::vector<double>& v) { return json_numbers(v, kDiagnoseDigits); }
Json strings(const std::vector<std::string>& v) {
  Json a = Json::array();
  for (const auto& s : v) a.push_back(s);
  return a;
}

Json value_json(const dg::Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return num(*d);
  if (const auto* l = std::get_if<long>(&v)) return *l;
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return nums(std::get<std::vector<double>>(v));
}

Json effect_json(const dg::Effect& e) {
  Json j;
  j["id"] = e.id;
  j["detected"] = e.detected;
  j["evaluable"] = e.evaluable;
  Json& ev = j["evidence"] = Json::object();
  for (const auto& en : e.evidence) ev[en.key] = value_json(en.value);
  Json& ps = j["parameters"] = Json::object();
  for (const auto& p : e.parameters) {
    Json& pj = ps[p.name];
    pj["value"] = num(p.value);
    if (p.has_interval) pj["ci95"] = nums({p.lo, p.hi});
  }
  j["cause"] = e.cause;
  j["extension"] = e.extension;
  const bool gain = !e.gain_metric.empty();
  j["analysis_gain"] = {{"metric", e.gain_metric},
                        {"before", gain ? num(e.error_before) : Json()},
                        {"after", gain ? num(e.error_after) : Json()}};
  return j;
}

Json matches_json(const std::vector<dg::SimMatch>& v) {
  Json a = Json::array();
  for (const auto& m : v)
    a.push_back({{"job", m.job}, {"label", m.label}, {"diameter_m", num(m.diameter_m)},
                 {"k_kN_per_m_n2", num(m.k / 1e3)}, {"n", num(m.n)}, {"eq6_rel", num(m.eq6_rel)},
                 {"l2_log", num(m.l2_log)}});
  return a;
}

Json simulation_json(const dg::SimulationReport& sim) {
  Json j;
  j["evaluated"] = sim.evaluated;
  if (!sim.evaluated) {
    j["reason"] = sim.reason;
    return j;
  }
  j["database"] = sim.database;
  j["soils"] = sim.soils;
  j["diameter_m"] = num(sim.match_diameter_m);
  j["depth_range_m"] = nums({sim.z_lo_m, sim.z_hi_m});
  j["measured_law"] = {{"k_kN_per_m_n2", num(sim.measured_k / 1e3)}, {"n", num(sim.measured_n)}};
  j["best_eq6"] = matches_json(sim.best_eq6);
  j["best_l2"] = matches_json(sim.best_l2);
  j["remaining_error"] = {{"z_m", nums(sim.profile_z_m)}, {"ln_p_measured_over_simulated", nums(sim.profile_ln_ratio)}};
  j["database_ranges"] = {{"n", nums({sim.db_n_min, sim.db_n_max})},
                          {"k_kN_per_m_n2", nums({sim.db_k_min / 1e3, sim.db_k_max / 1e3})}};
  j["unreachable"] = strings(sim.unreachable);
  return j;
}

Json gain_json(const dg::GainReport& gain) {
  Json j;
  j["evaluated"] = gain.evaluated;
  j["mode"] = gain.mode.empty() ? "none" : gain.mode;
  if (!gain.reason.empty()) j["reason"] = gain.reason;
  Json& rows = j["rows"] = Json::array();
  for (const auto& r : gain.rows)
    rows.push_back({{"effect", r.effect}, {"extension", r.extension}, {"spec", r.spec_name}, {"job", r.job},
                    {"replicates", r.replicates}, {"rmse_ln_p_before", num(r.rmse_lnp_before)},
                    {"rmse_ln_p_after", num(r.rmse_lnp_after)}, {"eq6_rel_before", num(r.eq6_before)},
                    {"eq6_rel_after", num(r.eq6_after)}, {"heldout_plate_diameter_m", num(r.heldout_diameter_m)},
                    {"heldout_rmse_ln_p_before", num(r.heldout_before)},
                    {"heldout_rmse_ln_p_after", num(r.heldout_after)}});
  j["notes"] = strings(gain.notes);
  return j;
}

// Markdown text of a number (6 significant digits, "null" when not finite) and of an evidence value.
std::string g6(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string value_text(const dg::Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return g6(*d);
  if (const auto* l = std::get_if<long>(&v)) return std::to_string(*l);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  std::string o = "[";
  const auto& xs = std::get<std::vector<double>>(v);
  for (size_t i = 0; i < xs.size(); ++i) o += (i ? ", " : "") + g6(xs[i]);
  return o + "]";
}

}  // namespace

Json diagnosis_json(const DiagnoseOutcome& out, const std::vector<std::string>& files) {
  const dg::Diagnosis& d = out.diagnosis;
  long points = 0;
  for (const auto& t : d.trials) points += static_cast<long>(t.z_m.size());
  Json j;
  j["schema"] = "soilsweep.diagnose/1";
  j["input"] = {{"files", strings(files)}, {"trials", d.trials.size()}, {"points", points},
                {"plate_diameters_m", nums(dg::plate_sizes(d.trials))}};
  j["measured"] = {{"best_model", d.best_model}, {"shared_depth_range_m", nums({d.shared_z_lo_m, d.shared_z_hi_m})},
                   {"rmse_ln_p_bernstein", num(d.rmse_lnp_baseline)}, {"rmse_ln_p_extended", num(d.rmse_lnp_extended)}};
  Json& effects = j["effects"] = Json::array();
  for (const auto& e : d.effects) effects.push_back(effect_json(e));
  j["simulation"] = simulation_json(out.sim);
  j["gain"] = gain_json(out.gain);
  return j;
}

std::string diagnosis_markdown(const DiagnoseOutcome& out, const std::vector<std::string>& files) {
  const dg::Diagnosis& d = out.diagnosis;
  const dg::SimulationReport& sim = out.sim;
  const dg::GainReport& gain = out.gain;
  std::ostringstream o;
  o << "# soilsweep diagnosis\n\nInput: ";
  for (size_t i = 0; i < files.size(); ++i) o << (i ? ", " : "") << "`" << files[i] << "`";
  o << " (" << d.trials.size() << " trials, plates";
  for (double b : dg::plate_sizes(d.trials)) o << " " << g6(b) << " m";
  o << ").\n\nShape model chosen by summed BIC: **" << d.best_model << "**; RMSE of ln p "
    << g6(d.rmse_lnp_baseline) << " (Bernstein, spikes in) -> " << g6(d.rmse_lnp_extended)
    << " (extended, robust).\n\n";
  o << "| effect | detected | parameters (95% CI) | analysis gain |\n|---|---|---|---|\n";
  for (const auto& e : d.effects) {
    o << "| `" << e.id << "` | " << (e.detected ? "**yes**" : e.evaluable ? "no" : "not evaluable") << " | ";
    for (size_t i = 0; i < e.parameters.size(); ++i) {
      const auto& p = e.parameters[i];
      o << (i ? "; " : "") << p.name << " = " << g6(p.value);
      if (p.has_interval) o << " [" << g6(p.lo) << ", " << g6(p.hi) << "]";
    }
    o << " | ";
    if (!e.gain_metric.empty()) o << e.gain_metric << ": " << g6(e.error_before) << " -> " << g6(e.error_after);
    o << " |\n";
  }
  o << "\n## Evidence, cause and extension\n";
  for (const auto& e : d.effects) {
    o << "\n### `" << e.id << "`\n\n- cause: " << e.cause << "\n- extension: " << e.extension << "\n- evidence:";
    for (const auto& en : e.evidence) o << " " << en.key << " = " << value_text(en.value) << ";";
    o << "\n";
  }
  o << "\n## Against the simulated database\n\n";
  if (!sim.evaluated) {
    o << sim.reason << "\n";
  } else {
    o << "Database `" << sim.database << "`, " << sim.soils << " simulated soils; measured law k = "
      << g6(sim.measured_k / 1e3) << " kN/m^(n+2), n = " << g6(sim.measured_n) << " (plate "
      << g6(sim.match_diameter_m) << " m, depths " << g6(sim.z_lo_m) << ".." << g6(sim.z_hi_m) << " m).\n\n";
    o << "| rule | job | k (kN/m^(n+2)) | n | Eq. 6 rel | L2 ln p |\n|---|---|---|---|---|---|\n";
    for (const auto& m : sim.best_eq6)
      o << "| Eq. 6 | " << m.job << " | " << g6(m.k / 1e3) << " | " << g6(m.n) << " | " << g6(m.eq6_rel) << " | " << g6(m.l2_log) << " |\n";
    for (const auto& m : sim.best_l2)
      o << "| L2 | " << m.job << " | " << g6(m.k / 1e3) << " | " << g6(m.n) << " | " << g6(m.eq6_rel) << " | " << g6(m.l2_log) << " |\n";
    o << "\nRemaining error of the best L2 match, ln(p_measured/p_simulated):";
    for (size_t i = 0; i < sim.profile_z_m.size(); ++i)
      o << " " << g6(sim.profile_z_m[i] * 1e3) << " mm: " << g6(sim.profile_ln_ratio[i]) << ";";
    o << "\n\nWhat no simulated soil produces:\n";
    for (const auto& u : sim.unreachable) o << "- " << u << "\n";
    if (sim.unreachable.empty()) o << "- nothing: the measured law lies inside the database's ranges\n";
  }
  o << "\n## Gain of the extended simulations\n\n";
  if (!gain.evaluated) o << (gain.reason.empty() ? "not run (`--extend none`)" : gain.reason) << "\n";
  for (const auto& r : gain.rows)
    o << "- `" << r.effect << "` (" << r.extension << ", job " << r.job
      << (r.replicates > 1 ? ", mean of " + std::to_string(r.replicates) + " seeds" : std::string()) << "): RMSE ln p " << g6(r.rmse_lnp_before)
      << " -> " << g6(r.rmse_lnp_after) << ", Eq. 6 " << g6(r.eq6_before) << " -> " << g6(r.eq6_after)
      << "; held-out plate " << g6(r.heldout_diameter_m) << " m: RMSE ln p " << g6(r.heldout_before) << " -> "
      << g6(r.heldout_after) << "\n";
  for (const auto& n : gain.notes) o << "- note: " << n << "\n";
  return o.str();
}

}  // namespace soilsweep::analysis
