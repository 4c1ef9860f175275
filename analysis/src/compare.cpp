// The database half of `soilsweep diagnose` (diagnose.hpp): best simulated soils by Eq. 6 and L2
// (fitting's matcher over db's results), what no simulated soil produces, and the measured target
// the size detectors (sizes.cpp) and the gain step (gain.cpp) share.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "soilsweep/analysis/diagnose.hpp"
#include "soilsweep/fitting/match.hpp"

namespace soilsweep::analysis {
namespace dg = fitting::diagnose;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

Target measured_target(const dg::Diagnosis& d, double diameter) {
  Target t;
  t.diameter_m = diameter;
  std::vector<const dg::ShapeFit*> fits;
  std::vector<double> los, his;
  for (const auto& tr : d.trials) {
    if (std::abs(tr.plate_diameter_m - diameter) > 5e-5) continue;
    const dg::ShapeFit& f = tr.robust.ok ? tr.robust : tr.best;
    if (!f.ok) continue;
    fits.push_back(&f);
    los.push_back(f.z_lo);
    his.push_back(f.z_hi);
  }
  if (fits.empty()) return t;
  // The range covered by at least half of the trials (median start to median end); at each depth
  // the mean over the trials that reach it.
  std::sort(los.begin(), los.end());
  std::sort(his.begin(), his.end());
  t.lo = los[los.size() / 2];
  t.hi = his[(his.size() - 1) / 2];
  if (!(t.hi > t.lo && t.lo > 0)) return t;
  const int m = 40;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i <= m; ++i) {
    const double z = t.lo * std::pow(t.hi / t.lo, static_cast<double>(i) / m);
    double s = 0;
    int c = 0;
    for (const auto* f : fits)
      if (z >= f->z_lo && z <= f->z_hi) { s += f->predict_ln(z); ++c; }
    if (c == 0) continue;
    const double y = s / c;
    t.z.push_back(z);
    t.lp.push_back(y);
    const double x = std::log(z);
    sx += x; sy += y; sxx += x * x; sxy += x * y;
  }
  const double nn = static_cast<double>(t.z.size());
  t.n = (nn * sxy - sx * sy) / (nn * sxx - sx * sx);
  t.k = std::exp((sy - t.n * sx) / nn);
  // Trial scatter at the reference depth (each trial's model, also slightly outside its range).
  const double zr = std::sqrt(t.lo * t.hi);
  double s = 0, ss = 0;
  int c = 0;
  for (const auto* f : fits) {
    const double v = f->predict_ln(zr);
    if (!std::isfinite(v)) continue;
    s += v;
    ss += v * v;
    ++c;
  }
  t.trials = c;
  t.sd_ln_p_ref = c >= 2 ? std::sqrt(std::max(0.0, (ss - s * s / c) / (c - 1))) : 0.0;
  return t;
}

double rmse_lnp(const Target& t, const Curve& c, double lo, double hi) {
  double s = 0;
  int n = 0;
  for (size_t i = 0; i < t.z.size(); ++i) {
    if (t.z[i] < lo || t.z[i] > hi) continue;
    const double v = c.ln_p(t.z[i]);
    if (!std::isfinite(v)) continue;
    s += std::pow(t.lp[i] - v, 2);
    ++n;
  }
  return n >= 2 ? std::sqrt(s / n) : kNaN;
}

double eq6_rel(const Target& t, double k, double n) {
  const double a = fitting::power_law_integral(t.k, t.n, t.lo, t.hi);
  return std::abs(a - fitting::power_law_integral(k, n, t.lo, t.hi)) / a;
}

namespace {

double closest_diameter(const std::vector<SimSoil>& soils, double d) {
  double best = 0;
  for (const auto& s : soils)
    if (best == 0 || std::abs(std::log(s.diameter_m / d)) < std::abs(std::log(best / d))) best = s.diameter_m;
  return best;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

Status compare_with_database(dg::Diagnosis& d, const std::string& db_path, dg::SimulationReport& sim) {
  sim.database = db_path;
  auto dbh = open_db("--db", db_path, db::OpenMode::ReadOnly);
  if (!dbh) return dbh.error();
  std::vector<SimSoil> soils;
  try {
    soils = load_soils(*dbh);
  } catch (const db::Error& e) {
    return Error{"--db " + db_path + ": " + e.what()};
  }
  if (soils.empty()) {
    sim.reason = "not evaluated: the database holds no fitted simulated soils";
    return {};
  }
  const auto plates = [&] {
    std::set<double> s;
    for (const auto& t : d.trials) s.insert(t.plate_diameter_m);
    return s;
  }();
  const Target t = measured_target(d, *plates.rbegin());
  if (t.z.empty()) {
    sim.reason = "not evaluated: the measured trials have no usable loading range";
    return {};
  }
  const double ds = closest_diameter(soils, t.diameter_m);
  std::vector<fitting::Candidate> cands;
  std::vector<const SimSoil*> by_cand;
  sim.db_n_min = sim.db_k_min = std::numeric_limits<double>::infinity();
  sim.db_n_max = sim.db_k_max = -std::numeric_limits<double>::infinity();
  for (const auto& s : soils) {
    sim.db_n_min = std::min(sim.db_n_min, s.n);
    sim.db_n_max = std::max(sim.db_n_max, s.n);
    sim.db_k_min = std::min(sim.db_k_min, s.k);
    sim.db_k_max = std::max(sim.db_k_max, s.k);
    if (std::abs(s.diameter_m - ds) > 1e-9) continue;
    cands.push_back({std::to_string(s.job), s.label, s.diameter_m, s.k, s.n, s.z, s.p});
    by_cand.push_back(&s);
  }
  sim.evaluated = true;
  sim.soils = static_cast<long>(soils.size());
  sim.measured_k = t.k;
  sim.measured_n = t.n;
  sim.match_diameter_m = ds;
  sim.z_lo_m = t.lo;
  sim.z_hi_m = t.hi;
  fitting::MatchTarget mt{t.k, t.n, t.z, {}};
  for (double v : t.lp) mt.p_pa.push_back(std::exp(v));
  for (const auto rule : {fitting::MatchRule::eq6, fitting::MatchRule::l2_log}) {
    fitting::MatchOptions o;
    o.rule = rule;
    o.z_lo_m = t.lo;
    o.z_hi_m = t.hi;
    o.diameter_m = ds;
    o.top = 5;
    const fitting::MatchResult r = fitting::match(mt, cands, o);
    if (!r.ok) continue;
    for (const auto& s : r.ranked) {
      const auto& c = cands[s.index];
      (rule == fitting::MatchRule::eq6 ? sim.best_eq6 : sim.best_l2)
          .push_back({c.id, c.label, c.diameter_m, c.k, c.n, s.eq6_rel, s.l2_log});
    }
  }
  if (!sim.best_l2.empty()) {
    const SimSoil* best = nullptr;
    for (const auto* s : by_cand)
      if (std::to_string(s->job) == sim.best_l2[0].job) best = s;
    for (int i = 0; best && i <= 8; ++i) {
      const double z = t.lo * std::pow(t.hi / t.lo, i / 8.0);
      double tl = 0;
      for (size_t j = 0; j + 1 < t.z.size(); ++j)
        if (t.z[j] <= z && z <= t.z[j + 1]) tl = t.lp[j] + (t.lp[j + 1] - t.lp[j]) * (z - t.z[j]) / (t.z[j + 1] - t.z[j]);
      if (i == 8) tl = t.lp.back();
      sim.profile_z_m.push_back(z);
      sim.profile_ln_ratio.push_back(tl - soil_ln_p(*best, z));
    }
  }
  // Measured features that no simulated soil produces.
  if (t.n > sim.db_n_max + 0.05 || t.n < sim.db_n_min - 0.05)
    sim.unreachable.push_back(fmt("measured n = %.3g; the database spans n = %.3g..%.3g", t.n, sim.db_n_min, sim.db_n_max));
  const double zr = std::sqrt(t.lo * t.hi);
  double pmin = std::numeric_limits<double>::infinity(), pmax = 0;
  for (const auto* s : by_cand) {
    const double v = soil_ln_p(*s, zr);
    pmin = std::min(pmin, std::exp(v));
    pmax = std::max(pmax, std::exp(v));
  }
  const double pm = std::exp(t.lp[t.lp.size() / 2]);
  if (pm > 1.2 * pmax || pm < pmin / 1.2)
    sim.unreachable.push_back(fmt("measured p(%.3g mm) = %.4g kPa; the simulated soils span %.4g", zr * 1e3, pm / 1e3, pmin / 1e3) +
                              fmt("..%.4g kPa at that sinkage", pmax / 1e3));
  // Shape effects of the measurement that the best simulated soils do not show.
  std::vector<dg::Trial> best_sims;
  for (size_t i = 0; i < sim.best_l2.size() && i < 3; ++i)
    for (const auto* s : by_cand)
      if (std::to_string(s->job) == sim.best_l2[i].job) best_sims.push_back({"job " + sim.best_l2[i].job, s->diameter_m, s->z, s->p});
  for (const char* id : {"seating_offset", "layered_bed", "depth_gradient"}) {
    if (!d.effect(id).detected || best_sims.empty()) continue;
    int shows = 0;
    for (const auto& tr : best_sims) shows += dg::diagnose_measured({tr}).effect(id).detected;
    if (shows == 0)
      sim.unreachable.push_back(std::string(id) + " of the measurement: none of the " + std::to_string(best_sims.size()) +
                                " best simulated soils (L2) shows it");
  }
  size_effects(d, soils, t, ds, sim.best_l2.empty() ? std::string() : sim.best_l2[0].job);
  return {};
}

}  // namespace soilsweep::analysis
