// JSON and Markdown renderings of a diagnosis (schema: docs/diagnosis.md, "JSON output").
#include <cmath>
#include <cstdio>
#include <sstream>

#include "diagnose_internal.hpp"

namespace soilsweep::fitting::diagnose {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

std::string vec(const std::vector<double>& v) {
  std::string o = "[";
  for (size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + num(v[i]);
  return o + "]";
}

std::string value(const Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return num(*d);
  if (const auto* l = std::get_if<long>(&v)) return std::to_string(*l);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* s = std::get_if<std::string>(&v)) return str(*s);
  return vec(std::get<std::vector<double>>(v));
}

std::string value_text(const Value& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return value(v);
}

std::string effect_json(const Effect& e, const std::string& ind) {
  std::ostringstream o;
  o << ind << "{\"id\": " << str(e.id) << ", \"detected\": " << (e.detected ? "true" : "false")
    << ", \"evaluable\": " << (e.evaluable ? "true" : "false") << ",\n";
  o << ind << " \"evidence\": {";
  for (size_t i = 0; i < e.evidence.size(); ++i)
    o << (i ? ", " : "") << str(e.evidence[i].key) << ": " << value(e.evidence[i].value);
  o << "},\n" << ind << " \"parameters\": {";
  for (size_t i = 0; i < e.parameters.size(); ++i) {
    const Estimate& p = e.parameters[i];
    o << (i ? ", " : "") << str(p.name) << ": {\"value\": " << num(p.value);
    if (p.has_interval) o << ", \"ci95\": [" << num(p.lo) << ", " << num(p.hi) << "]";
    o << "}";
  }
  o << "},\n" << ind << " \"cause\": " << str(e.cause) << ",\n"
    << ind << " \"extension\": " << str(e.extension) << ",\n"
    << ind << " \"analysis_gain\": {\"metric\": " << str(e.gain_metric)
    << ", \"before\": " << (e.gain_metric.empty() ? "null" : num(e.error_before))
    << ", \"after\": " << (e.gain_metric.empty() ? "null" : num(e.error_after)) << "}}";
  return o.str();
}

std::string match_json(const std::vector<SimMatch>& v) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < v.size(); ++i)
    o << (i ? ", " : "") << "{\"job\": " << str(v[i].job) << ", \"label\": " << str(v[i].label)
      << ", \"diameter_m\": " << num(v[i].diameter_m) << ", \"k_kN_per_m_n2\": " << num(v[i].k / 1e3)
      << ", \"n\": " << num(v[i].n) << ", \"eq6_rel\": " << num(v[i].eq6_rel)
      << ", \"l2_log\": " << num(v[i].l2_log) << "}";
  return o.str() + "]";
}

}  // namespace

std::string to_json(const Diagnosis& d, const std::vector<std::string>& files,
                    const SimulationReport& sim, const GainReport& gain) {
  std::ostringstream o;
  long points = 0;
  for (const auto& t : d.trials) points += static_cast<long>(t.z_m.size());
  o << "{\n  \"schema\": \"soilsweep.diagnose/1\",\n  \"input\": {\"files\": [";
  for (size_t i = 0; i < files.size(); ++i) o << (i ? ", " : "") << str(files[i]);
  o << "], \"trials\": " << d.trials.size() << ", \"points\": " << points
    << ", \"plate_diameters_m\": " << vec(detail::plate_sizes(d.trials)) << "},\n";
  o << "  \"measured\": {\"best_model\": " << str(d.best_model)
    << ", \"shared_depth_range_m\": [" << num(d.shared_z_lo_m) << ", " << num(d.shared_z_hi_m) << "]"
    << ", \"rmse_ln_p_bernstein\": " << num(d.rmse_lnp_baseline)
    << ", \"rmse_ln_p_extended\": " << num(d.rmse_lnp_extended) << "},\n";
  o << "  \"effects\": [\n";
  for (size_t i = 0; i < d.effects.size(); ++i)
    o << effect_json(d.effects[i], "    ") << (i + 1 < d.effects.size() ? ",\n" : "\n");
  o << "  ],\n  \"simulation\": {\"evaluated\": " << (sim.evaluated ? "true" : "false");
  if (!sim.evaluated) {
    o << ", \"reason\": " << str(sim.reason) << "},\n";
  } else {
    o << ", \"database\": " << str(sim.database) << ", \"soils\": " << sim.soils
      << ", \"diameter_m\": " << num(sim.match_diameter_m)
      << ", \"depth_range_m\": [" << num(sim.z_lo_m) << ", " << num(sim.z_hi_m) << "]"
      << ",\n    \"measured_law\": {\"k_kN_per_m_n2\": " << num(sim.measured_k / 1e3)
      << ", \"n\": " << num(sim.measured_n) << "}"
      << ",\n    \"best_eq6\": " << match_json(sim.best_eq6)
      << ",\n    \"best_l2\": " << match_json(sim.best_l2)
      << ",\n    \"remaining_error\": {\"z_m\": " << vec(sim.profile_z_m)
      << ", \"ln_p_measured_over_simulated\": " << vec(sim.profile_ln_ratio) << "}"
      << ",\n    \"database_ranges\": {\"n\": [" << num(sim.db_n_min) << ", " << num(sim.db_n_max)
      << "], \"k_kN_per_m_n2\": [" << num(sim.db_k_min / 1e3) << ", " << num(sim.db_k_max / 1e3) << "]}"
      << ",\n    \"unreachable\": [";
    for (size_t i = 0; i < sim.unreachable.size(); ++i) o << (i ? ", " : "") << str(sim.unreachable[i]);
    o << "]},\n";
  }
  o << "  \"gain\": {\"evaluated\": " << (gain.evaluated ? "true" : "false")
    << ", \"mode\": " << str(gain.mode.empty() ? "none" : gain.mode);
  if (!gain.reason.empty()) o << ", \"reason\": " << str(gain.reason);
  o << ", \"rows\": [";
  for (size_t i = 0; i < gain.rows.size(); ++i) {
    const GainRow& r = gain.rows[i];
    o << (i ? ", " : "") << "\n    {\"effect\": " << str(r.effect) << ", \"extension\": " << str(r.extension)
      << ", \"spec\": " << str(r.spec_name) << ", \"job\": " << str(r.job)
      << ", \"replicates\": " << r.replicates
      << ", \"rmse_ln_p_before\": " << num(r.rmse_lnp_before) << ", \"rmse_ln_p_after\": " << num(r.rmse_lnp_after)
      << ", \"eq6_rel_before\": " << num(r.eq6_before) << ", \"eq6_rel_after\": " << num(r.eq6_after)
      << ", \"heldout_plate_diameter_m\": " << num(r.heldout_diameter_m)
      << ", \"heldout_rmse_ln_p_before\": " << num(r.heldout_before)
      << ", \"heldout_rmse_ln_p_after\": " << num(r.heldout_after) << "}";
  }
  o << "], \"notes\": [";
  for (size_t i = 0; i < gain.notes.size(); ++i) o << (i ? ", " : "") << str(gain.notes[i]);
  o << "]}\n}\n";
  return o.str();
}

std::string to_markdown(const Diagnosis& d, const std::vector<std::string>& files,
                        const SimulationReport& sim, const GainReport& gain) {
  std::ostringstream o;
  o << "# soilsweep diagnosis\n\nInput: ";
  for (size_t i = 0; i < files.size(); ++i) o << (i ? ", " : "") << "`" << files[i] << "`";
  o << " (" << d.trials.size() << " trials, plates";
  for (double b : detail::plate_sizes(d.trials)) o << " " << num(b) << " m";
  o << ").\n\nShape model chosen by summed BIC: **" << d.best_model << "**; RMSE of ln p "
    << num(d.rmse_lnp_baseline) << " (Bernstein, spikes in) -> " << num(d.rmse_lnp_extended)
    << " (extended, robust).\n\n";
  o << "| effect | detected | parameters (95% CI) | analysis gain |\n|---|---|---|---|\n";
  for (const auto& e : d.effects) {
    o << "| `" << e.id << "` | " << (e.detected ? "**yes**" : e.evaluable ? "no" : "not evaluable") << " | ";
    for (size_t i = 0; i < e.parameters.size(); ++i) {
      const auto& p = e.parameters[i];
      o << (i ? "; " : "") << p.name << " = " << num(p.value);
      if (p.has_interval) o << " [" << num(p.lo) << ", " << num(p.hi) << "]";
    }
    o << " | ";
    if (!e.gain_metric.empty()) o << e.gain_metric << ": " << num(e.error_before) << " -> " << num(e.error_after);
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
      << num(sim.measured_k / 1e3) << " kN/m^(n+2), n = " << num(sim.measured_n) << " (plate "
      << num(sim.match_diameter_m) << " m, depths " << num(sim.z_lo_m) << ".." << num(sim.z_hi_m) << " m).\n\n";
    o << "| rule | job | k (kN/m^(n+2)) | n | Eq. 6 rel | L2 ln p |\n|---|---|---|---|---|---|\n";
    for (const auto& m : sim.best_eq6)
      o << "| Eq. 6 | " << m.job << " | " << num(m.k / 1e3) << " | " << num(m.n) << " | " << num(m.eq6_rel) << " | " << num(m.l2_log) << " |\n";
    for (const auto& m : sim.best_l2)
      o << "| L2 | " << m.job << " | " << num(m.k / 1e3) << " | " << num(m.n) << " | " << num(m.eq6_rel) << " | " << num(m.l2_log) << " |\n";
    o << "\nRemaining error of the best L2 match, ln(p_measured/p_simulated):";
    for (size_t i = 0; i < sim.profile_z_m.size(); ++i)
      o << " " << num(sim.profile_z_m[i] * 1e3) << " mm: " << num(sim.profile_ln_ratio[i]) << ";";
    o << "\n\nWhat no simulated soil produces:\n";
    for (const auto& u : sim.unreachable) o << "- " << u << "\n";
    if (sim.unreachable.empty()) o << "- nothing: the measured law lies inside the database's ranges\n";
  }
  o << "\n## Gain of the extended simulations\n\n";
  if (!gain.evaluated) o << (gain.reason.empty() ? "not run (`--extend none`)" : gain.reason) << "\n";
  for (const auto& r : gain.rows)
    o << "- `" << r.effect << "` (" << r.extension << ", job " << r.job
      << (r.replicates > 1 ? ", mean of " + std::to_string(r.replicates) + " seeds" : std::string()) << "): RMSE ln p " << num(r.rmse_lnp_before)
      << " -> " << num(r.rmse_lnp_after) << ", Eq. 6 " << num(r.eq6_before) << " -> " << num(r.eq6_after)
      << "; held-out plate " << num(r.heldout_diameter_m) << " m: RMSE ln p " << num(r.heldout_before) << " -> "
      << num(r.heldout_after) << "\n";
  for (const auto& n : gain.notes) o << "- note: " << n << "\n";
  return o.str();
}

}  // namespace soilsweep::fitting::diagnose
