// The database half of `soilsweep diagnose` (diagnose_sim.hpp): best simulated soils by Eq. 6
// and L2 (fitting's matcher over db's results), what no simulated soil produces, and the helpers the
// size detectors (cmd_diagnose_sizes.cpp) and the extensions (cmd_diagnose_extend.cpp) share.
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "common.hpp"
#include "diagnose_sim.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::cli {
namespace dg = fitting::diagnose;

namespace diag {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

double Curve::ln_p(double zz) const {
  if (z.size() < 2 || zz < z.front() || zz > z.back()) return kNaN;
  const auto it = std::upper_bound(z.begin(), z.end(), zz);
  const size_t i = std::min<size_t>(static_cast<size_t>(it - z.begin()), z.size() - 1);
  const size_t j = i == 0 ? 0 : i - 1;
  if (i == j) return lp[i];
  const double w = (zz - z[j]) / (z[i] - z[j]);
  return lp[j] + w * (lp[i] - lp[j]);
}

Curve make_curve(const std::vector<double>& z, const std::vector<double>& p) {
  Curve c;
  double zmax = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < z.size() && i < p.size(); ++i)
    if (z[i] > zmax && z[i] > 0 && p[i] > 0) {
      zmax = z[i];
      c.z.push_back(z[i]);
      c.lp.push_back(std::log(p[i]));
    }
  return c;
}

void replicate_mean(const std::vector<std::vector<double>>& zs, const std::vector<std::vector<double>>& ps,
                    std::vector<double>& z, std::vector<double>& p) {
  z.clear();
  p.clear();
  if (zs.size() == 1) {
    z = zs[0];
    p = ps[0];
    return;
  }
  std::vector<Curve> cs;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < zs.size(); ++i) {
    cs.push_back(make_curve(zs[i], ps[i]));
    if (cs.back().z.size() < 2) return;  // a replicate without a loading curve: no common range
    lo = std::max(lo, cs.back().z.front());
    hi = std::min(hi, cs.back().z.back());
  }
  std::vector<double> grid;
  for (const auto& c : cs)
    for (double v : c.z)
      if (v >= lo && v <= hi) grid.push_back(v);
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  for (double v : grid) {
    double s = 0;
    for (const auto& c : cs) s += c.ln_p(v);
    z.push_back(v);
    p.push_back(std::exp(s / static_cast<double>(cs.size())));
  }
}

std::vector<SimSoil> load_soils(db::Database& d) {
  std::vector<SimSoil> jobs;
  for (const auto& r : db::query_results(d)) {
    if (!r.fit_ok || !(r.k_si > 0)) continue;
    // Extended models run by diagnose are not database soils: matching them would make the next
    // run's base soil the previous run's extension (and its gain a different comparison).
    if (db::job_origin(d, r.job_id).sweep_name.rfind("diagnose-", 0) == 0) continue;
    SimSoil s;
    s.job = r.job_id;
    char buf[160];
    std::snprintf(buf, sizeof buf, "friction %.3g, pull-off %.3g N, pre-compression %.3g m, D %.3g m",
                  r.static_friction, r.pull_off_force_n, r.precompression_m, r.diameter_m);
    s.label = buf;
    s.diameter_m = r.diameter_m;
    s.k = r.k_si;
    s.n = r.n;
    for (const auto& p : db::curve(d, r.job_id)) {
      s.z.push_back(p.sinkage_m);
      s.p.push_back(p.pressure_pa);
    }
    if (const auto row = db::find_job(d, r.job_id))
      s.has_spec = google::protobuf::TextFormat::ParseFromString(row->spec_text, &s.spec);
    if (s.has_spec) {  // the grain size is a database axis too (finer-particle extensions, layered beds)
      std::snprintf(buf, sizeof buf, ", grains r %.3g m", s.spec.particle().sphere_radius_m());
      s.label += buf;
    }
    jobs.push_back(std::move(s));
  }
  // Replicates (specs equal but for the seed) become one soil, in the query's order of their first
  // result; within a soil, by job id.
  std::vector<SimSoil> out;
  std::map<std::string, std::vector<size_t>> groups;
  std::vector<std::string> order;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const std::string key = jobs[i].has_spec ? soil_key(jobs[i].spec, false, false, false)
                                             : "job " + std::to_string(jobs[i].job);
    if (groups.find(key) == groups.end()) order.push_back(key);
    groups[key].push_back(i);
  }
  for (const auto& key : order) {
    auto& idx = groups[key];
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return jobs[a].job < jobs[b].job; });
    SimSoil s = jobs[idx[0]];
    std::vector<std::vector<double>> zs, ps;
    double lk = 0, n = 0;
    for (size_t i : idx) {
      s.replicate_fits.push_back({make_curve(jobs[i].z, jobs[i].p), jobs[i].k, jobs[i].n});
      s.replicates.push_back(jobs[i].job);
      s.seeds.push_back(jobs[i].has_spec ? jobs[i].spec.numerics().seed() : 0);
      zs.push_back(jobs[i].z);
      ps.push_back(jobs[i].p);
      lk += std::log(jobs[i].k);
      n += jobs[i].n;
    }
    if (idx.size() > 1) {
      replicate_mean(zs, ps, s.z, s.p);
      s.k = std::exp(lk / static_cast<double>(idx.size()));
      s.n = n / static_cast<double>(idx.size());
      s.label += ", mean of " + std::to_string(idx.size()) + " seeds";
    }
    s.curve = make_curve(s.z, s.p);
    out.push_back(std::move(s));
  }
  return out;
}

double soil_ln_p(const SimSoil& s, double z) {
  const double v = s.curve.ln_p(z);
  return std::isfinite(v) ? v : std::log(s.k) + s.n * std::log(z);
}

double soil_se_ln_p(const SimSoil& s, double z) {
  const size_t n = s.replicate_fits.size();
  if (n < 2) return kNaN;
  double sum = 0, sq = 0;
  for (const auto& r : s.replicate_fits) {
    const double c = r.curve.ln_p(z);
    const double v = std::isfinite(c) ? c : std::log(r.k) + r.n * std::log(z);
    sum += v;
    sq += v * v;
  }
  const double var = std::max(0.0, (sq - sum * sum / static_cast<double>(n)) / static_cast<double>(n - 1));
  return std::sqrt(var / static_cast<double>(n));
}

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

std::string soil_key(v1::SimSpec s, bool clear_diameter, bool clear_grain, bool clear_box) {
  s.clear_name();
  s.mutable_numerics()->clear_seed();
  if (clear_diameter) s.mutable_bevameter()->clear_diameter_m();
  if (clear_grain) {
    s.mutable_particle()->clear_sphere_radius_m();
    s.mutable_particle()->clear_sphere_spacing_m();
    s.mutable_numerics()->clear_skin_m();  // scales with the grain
  }
  if (clear_box) {
    s.mutable_bed()->clear_box_length_x_m();
    s.mutable_bed()->clear_box_length_y_m();
  }
  return spec::canonical_text(s);
}

db::Database open_db(const std::string& path, db::OpenMode mode) {
  try {
    return db::Database::open(path, {mode});
  } catch (const db::Error& e) {
    throw ExitCode{fail("--db " + path + ": " + e.what())};
  }
}

}  // namespace diag

namespace {
using namespace diag;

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

void compare_with_database(dg::Diagnosis& d, const std::string& db_path, dg::SimulationReport& sim) {
  sim.database = db_path;
  auto dbh = open_db(db_path, db::OpenMode::ReadOnly);
  std::vector<SimSoil> soils;
  try {
    soils = load_soils(dbh);
  } catch (const db::Error& e) {
    throw ExitCode{fail("--db " + db_path + ": " + e.what())};
  }
  if (soils.empty()) {
    sim.reason = "not evaluated: the database holds no fitted simulated soils";
    return;
  }
  const auto plates = [&] {
    std::set<double> s;
    for (const auto& t : d.trials) s.insert(t.plate_diameter_m);
    return s;
  }();
  const Target t = measured_target(d, *plates.rbegin());
  if (t.z.empty()) {
    sim.reason = "not evaluated: the measured trials have no usable loading range";
    return;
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
}

}  // namespace soilsweep::cli
