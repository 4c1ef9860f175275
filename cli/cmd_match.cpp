// soilsweep match --db FILE (--k K --n N | --measured CURVE.csv) [--diameter D] [--rule eq6|l2|l2-linear]
//                 [--top 5] [--zmin Z] [--zmax Z] [--json]
// Ranks the simulated soils of a database against a given law or a measured curve by the paper's
// Eq. 6 (integral difference) or by the L2 distance between curves; both scores are always shown.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "fit_common.hpp"
#include "soilsweep/analysis/json.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/fitting/trials.hpp"

namespace soilsweep::cli {
namespace {

using fitcmd::kKilo;
using namespace soilsweep::fitting;

struct MatchArgs {
  std::string db, measured, rule = "eq6";
  std::optional<double> k_kn, n, diameter, zmin, zmax;
  int top = 5;
  bool json = false, no_curves = false;
};

struct Target {
  MatchTarget t;
  std::string source;
  double plate_m = 0;  // measured plate used (0 for --k/--n)
  double z_hi = 0;     // deepest sinkage of the measured curve
};

Target target_from(const MatchArgs& a) {
  Target out;
  if (!a.measured.empty()) {
    const MeasuredData data = fitcmd::read_curve_file(a.measured);
    const std::vector<PlateData> plates = prepare_plates(data);
    // The measured plate closest to --diameter (the largest without it).
    const PlateData* best = nullptr;
    for (const auto& p : plates)
      if (!best || (a.diameter ? std::abs(p.diameter_m - *a.diameter) < std::abs(best->diameter_m - *a.diameter)
                               : p.diameter_m > best->diameter_m))
        best = &p;
    if (!best) throw ExitCode{fail(a.measured + ": no curve in the file")};
    // The plate's law combined over its trials (trials.hpp), as `fit` reports it.
    const CombinedFit f = combine_trials(best->trials);
    if (!f.ok) throw ExitCode{fail(a.measured + ": Bernstein fit failed: " + f.message)};
    out.t.k = f.k.value;
    out.t.n = f.n.value;
    out.t.z_m = best->averaged.z_mean_m;
    out.t.p_pa = best->averaged.p_pa;
    out.source = a.measured;
    out.plate_m = best->diameter_m;
    out.z_hi = f.z_max_m;
    return out;
  }
  if (!a.k_kn || !a.n) throw ExitCode{fail("give either --k and --n, or --measured CURVE.csv")};
  if (!(*a.k_kn > 0)) throw ExitCode{fail("--k: expected k > 0 in kN/m^(n+2)")};
  out.t.k = *a.k_kn / kKilo;
  out.t.n = *a.n;
  out.source = "--k/--n";
  return out;
}

}  // namespace

void register_match(CLI::App& app) {
  auto a = std::make_shared<MatchArgs>();
  auto* cmd = app.add_subcommand("match", "Rank simulated soils against a law or a measured curve (Eq. 6 and L2)");
  cmd->add_option("--db", a->db, "SQLite soil-response database")->required();
  auto* k = cmd->add_option("--k", a->k_kn, "Target k, kN/m^(n+2)");
  auto* n = cmd->add_option("--n", a->n, "Target n");
  auto* m = cmd->add_option("--measured", a->measured, "Measured curve CSV (its Bernstein fit and averaged curve)");
  k->needs(n);
  n->needs(k);
  m->excludes(k)->excludes(n);
  cmd->add_option("--diameter", a->diameter, "Simulated plate diameter to compare with, m");
  cmd->add_option("--rule", a->rule, "Ranking rule: eq6 (paper) | l2 (log pressure) | l2-linear")
      ->check(CLI::IsMember({"eq6", "l2", "l2-log", "l2-linear"}));
  cmd->add_option("--top", a->top, "How many to list (0 = all)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--zmin", a->zmin, "Depth range start, m (default 0)");
  cmd->add_option("--zmax", a->zmax, "Depth range end, m (default: 0.1, or the measured curve's deepest point)");
  cmd->add_flag("--no-curves", a->no_curves, "Compare fitted laws only (do not read the stored curves)");
  cmd->add_flag("--json", a->json, "JSON output (schema in docs/fitting.md)");
  cmd->callback([a] {
    const Target tg = target_from(*a);
    MatchOptions o;
    o.rule = *parse_match_rule(a->rule);
    o.diameter_m = a->diameter;
    o.top = a->top;
    o.z_lo_m = a->zmin.value_or(0.0);
    o.z_hi_m = a->zmax.value_or(tg.z_hi > 0 ? tg.z_hi : 0.1);
    o.use_curves = !a->no_curves;
    std::vector<Candidate> cands;
    std::vector<analysis::StoredRun> runs;
    try {
      auto d = db::Database::open(a->db, {db::OpenMode::ReadOnly});
      db::ResultFilter f;
      f.diameter_m = a->diameter;
      analysis::LoadOptions lo;
      lo.with_curve = o.use_curves;
      runs = analysis::load_runs(d, f, lo);
    } catch (const db::Error& e) {
      throw ExitCode{fail("--db " + a->db + ": " + e.what())};
    }
    for (const auto& r : runs)
      cands.push_back({std::to_string(r.row.job_id), r.row.job_key, r.row.diameter_m, r.row.k_si, r.row.n,
                       analysis::sinkages(r.trace), analysis::pressures(r.trace)});
    const MatchResult res = match(tg.t, cands, o);
    if (!res.ok) throw ExitCode{fail(res.message)};
    auto porosity_of = [&](const Candidate& c) -> double {
      for (const auto& r : runs)
        if (std::to_string(r.row.job_id) == c.id) return r.row.porosity;
      return NAN;
    };
    if (a->json) {
      auto num = [](double v) { return analysis::json_number(v, analysis::kFitDigits); };
      auto pair = [](double lo, double hi) { return analysis::json_numbers({lo, hi}, analysis::kFitDigits); };
      analysis::Json j = {{"rule", match_rule_name(o.rule)}, {"source", tg.source}};
      j["target"] = {{"k_kN_per_m_n2", num(tg.t.k * kKilo)}, {"n", num(tg.t.n)}};
      if (tg.plate_m > 0) j["target"]["measured_plate_diameter_m"] = num(tg.plate_m);
      j["depth_range_m"] = pair(o.z_lo_m, o.z_hi_m);
      if (o.diameter_m) j["diameter_m"] = num(*o.diameter_m);
      j["target_area_kPa_m"] = num(res.target_area_pa_m * kKilo);
      j["considered"] = res.considered;
      j["matches"] = analysis::Json::array();
      int rank = 0;
      for (const auto& s : res.ranked) {
        const Candidate& c = cands[s.index];
        j["matches"].push_back({{"rank", ++rank}, {"job_id", c.id}, {"job", c.label}, {"diameter_m", num(c.diameter_m)},
                                {"k_kN_per_m_n2", num(c.k * kKilo)}, {"n", num(c.n)}, {"porosity", num(porosity_of(c))},
                                {"eq6_abs_kPa_m", num(s.eq6_abs_pa_m * kKilo)}, {"eq6_rel", num(s.eq6_rel)},
                                {"l2_log", num(s.l2_log)}, {"l2_linear_kPa", num(s.l2_linear_pa * kKilo)},
                                {"shared_range_m", pair(s.shared_lo_m, s.shared_hi_m)}, {"curves_used", s.curves_used}});
      }
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("target %s: k = %.6g kN/m^(n+2), n = %.4g", tg.source.c_str(), tg.t.k * kKilo, tg.t.n);
    if (tg.plate_m > 0) std::printf(" (measured plate %.4g m)", tg.plate_m);
    char plate[48] = "";
    if (o.diameter_m && std::isfinite(*o.diameter_m)) std::snprintf(plate, sizeof plate, ", plate %.10g m", *o.diameter_m);
    else if (o.diameter_m) std::snprintf(plate, sizeof plate, ", plate null m");
    std::printf("\nrule %s over z = %.4g-%.4g m%s; %zu candidate(s)\n", match_rule_name(o.rule), o.z_lo_m, o.z_hi_m,
                plate, res.considered);
    std::printf("%4s %8s %-28s %8s %12s %7s %9s %9s %8s %11s\n", "rank", "job_id", "job", "diam_m", "k_kN/m^n+2", "n",
                "porosity", "eq6_rel", "l2_log", "l2_lin_kPa");
    int rank = 0;
    for (const auto& s : res.ranked) {
      const Candidate& c = cands[s.index];
      std::printf("%4d %8s %-28s %8.4g %12.6g %7.4f %9.4f %9.4f %8.4f %11.4g%s\n", ++rank, c.id.c_str(),
                  c.label.substr(0, 28).c_str(), c.diameter_m, c.k * kKilo, c.n, porosity_of(c), s.eq6_rel, s.l2_log,
                  s.l2_linear_pa * kKilo, s.curves_used ? "" : " (laws)");
    }
    if (!res.message.empty()) std::printf("%s\n", res.message.c_str());
  });
}

}  // namespace soilsweep::cli
