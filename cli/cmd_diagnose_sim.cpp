// The database half of `soilsweep diagnose` (diagnose_sim.hpp): best simulated soils by Eq. 6
// and L2 (fitting's matcher over db's results), what no simulated soil produces, and the extended
// simulations (two-layer, loose-top and graded beds) run locally or submitted, with their gain.
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common.hpp"
#include "diagnose_sim.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep::cli {
namespace {

namespace dg = fitting::diagnose;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A simulated curve as a function: recording order, points that deepen the sinkage, p > 0.
struct Curve {
  std::vector<double> z, lp;
  double ln_p(double zz) const {
    if (z.size() < 2 || zz < z.front() || zz > z.back()) return kNaN;
    const auto it = std::upper_bound(z.begin(), z.end(), zz);
    const size_t i = std::min<size_t>(static_cast<size_t>(it - z.begin()), z.size() - 1);
    const size_t j = i == 0 ? 0 : i - 1;
    if (i == j) return lp[i];
    const double w = (zz - z[j]) / (z[i] - z[j]);
    return lp[j] + w * (lp[i] - lp[j]);
  }
};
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

struct SimSoil {
  std::int64_t job = 0;
  std::string label;
  double diameter_m = 0, k = 0, n = 0;
  std::vector<double> z, p;
  Curve curve;
};

std::vector<SimSoil> load_soils(db::Database& d) {
  std::vector<SimSoil> out;
  for (const auto& r : db::query_results(d)) {
    if (!r.fit_ok || !(r.k_si > 0)) continue;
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
    s.curve = make_curve(s.z, s.p);
    out.push_back(std::move(s));
  }
  return out;
}

// The measured curve of one plate: mean over its trials of ln p of their chosen (robust) shape
// model on a log grid over the depth range those trials share, and its Bernstein law.
struct Target {
  double diameter_m = 0, lo = 0, hi = 0, k = 0, n = 0;
  std::vector<double> z, lp;
};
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
  return t;
}

// RMS of ln p (target - simulated) over the target grid inside [lo, hi] and the curve's range.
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

db::Database open_db(const std::string& path, db::OpenMode mode) {
  try {
    return db::Database::open(path, {mode});
  } catch (const db::Error& e) {
    throw ExitCode{fail("--db " + path + ": " + e.what())};
  }
}

const dg::Estimate* find_param(const dg::Effect& e, const std::string& name) {
  for (const auto& p : e.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace

void compare_with_database(const dg::Diagnosis& d, const std::string& db_path, dg::SimulationReport& sim) {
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
      double sl = best->curve.ln_p(z);
      if (!std::isfinite(sl)) sl = std::log(best->k) + best->n * std::log(z);
      sim.profile_z_m.push_back(z);
      sim.profile_ln_ratio.push_back(tl - sl);
    }
  }
  // Measured features that no simulated soil produces.
  if (t.n > sim.db_n_max + 0.05 || t.n < sim.db_n_min - 0.05)
    sim.unreachable.push_back(fmt("measured n = %.3g; the database spans n = %.3g..%.3g", t.n, sim.db_n_min, sim.db_n_max));
  const double zr = std::sqrt(t.lo * t.hi);
  double pmin = std::numeric_limits<double>::infinity(), pmax = 0;
  for (const auto* s : by_cand) {
    double v = s->curve.ln_p(zr);
    if (!std::isfinite(v)) v = std::log(s->k) + s->n * std::log(zr);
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
}

void run_extensions(const dg::Diagnosis& d, const std::string& db_path, const std::string& mode,
                    const std::string& scheduler, int threads, const dg::SimulationReport& sim, dg::GainReport& gain) {
  if (!sim.evaluated) {
    gain.reason = "not evaluated: " + sim.reason;
    return;
  }
  if (sim.best_l2.empty()) {
    gain.reason = "not evaluated: no simulated soil matched by L2";
    return;
  }
  auto dbh = open_db(db_path, db::OpenMode::ReadWrite);
  std::vector<SimSoil> soils = load_soils(dbh);
  std::set<double> plates;
  for (const auto& t : d.trials) plates.insert(t.plate_diameter_m);
  const Target t = measured_target(d, *plates.rbegin());
  auto spec_of = [&](std::int64_t job) {
    const auto row = db::find_job(dbh, job);
    v1::SimSpec s;
    if (!row || !google::protobuf::TextFormat::ParseFromString(row->spec_text, &s))
      throw ExitCode{fail("--db " + db_path + ": job " + std::to_string(job) + " has no readable spec")};
    return s;
  };
  const SimSoil* base_soil = nullptr;
  for (const auto& s : soils)
    if (std::to_string(s.job) == sim.best_l2[0].job) base_soil = &s;
  if (!base_soil) {
    gain.reason = "not evaluated: best match vanished from the database";
    return;
  }
  // The soil whose curve fits a depth window of the measurement best (same plate diameter).
  auto best_on = [&](double lo, double hi) -> const SimSoil* {
    const SimSoil* b = nullptr;
    double be = std::numeric_limits<double>::infinity();
    for (const auto& s : soils) {
      if (std::abs(s.diameter_m - base_soil->diameter_m) > 1e-9) continue;
      const double e = rmse_lnp(t, s.curve, lo, hi);
      if (std::isfinite(e) && e < be) { be = e; b = &s; }
    }
    return b;
  };
  struct Ext {
    std::string effect, extension;
    v1::SimSpec spec;
  };
  std::vector<Ext> exts;
  const v1::SimSpec base = spec_of(base_soil->job);
  const double top = base.bed().top_layer_height_m();
  if (d.effect("layered_bed").detected) {
    const double H = find_param(d.effect("layered_bed"), "interface_depth_m")->value;
    const SimSoil* upper = best_on(t.lo, H);
    const SimSoil* lower = best_on(H, t.hi);
    if (upper && lower && H < top) {
      const v1::SimSpec su = spec_of(upper->job), sl = spec_of(lower->job);
      v1::SimSpec s = su;
      s.set_name(su.name() + "-two-layer");
      s.mutable_bed()->clear_layers();
      auto* bottom = s.mutable_bed()->add_layers();
      bottom->set_thickness_m(top - H);
      *bottom->mutable_material() = sl.material();
      bottom->set_precompression_m(sl.bed().precompression_m());
      auto* upper_layer = s.mutable_bed()->add_layers();
      upper_layer->set_thickness_m(H);
      *upper_layer->mutable_material() = su.material();
      exts.push_back({"layered_bed", fmt("two-layer bed: top %.3g m as job ", H) + std::to_string(upper->job) +
                                         ", below as job " + std::to_string(lower->job), s});
    } else {
      gain.notes.push_back("layered_bed: no simulated soil covers both sides of the interface depth");
    }
  }
  if (d.effect("seating_offset").detected) {
    const double off = find_param(d.effect("seating_offset"), "offset_mm")->value * 1e-3;
    const double loose = std::max(2 * off, 2 * base.particle().sphere_radius_m());
    v1::SimSpec s = base;
    s.set_name(base.name() + "-loose-top");
    s.mutable_bed()->clear_layers();
    auto* b = s.mutable_bed()->add_layers();
    b->set_thickness_m(top - loose);
    b->set_precompression_m(base.bed().precompression_m());
    s.mutable_bed()->add_layers()->set_thickness_m(loose);
    s.mutable_bed()->set_precompression_m(0);
    exts.push_back({"seating_offset", fmt("loose top layer %.3g m (no pre-compression)", loose), s});
  }
  if (d.effect("depth_gradient").detected) {
    v1::SimSpec s = base;
    s.set_name(base.name() + "-graded");
    s.mutable_bed()->clear_layers();
    const double P = std::max(base.bed().precompression_m(), 0.1 * top);
    for (int i = 0; i < 3; ++i) {
      auto* l = s.mutable_bed()->add_layers();
      l->set_thickness_m(top / 3);
      l->set_precompression_m(P * (2 - i) / 2.0);
    }
    s.mutable_bed()->set_precompression_m(0);
    exts.push_back({"depth_gradient", fmt("graded bed: 3 layers, pre-compression %.3g..0 m with height", P), s});
  }
  if (d.effect("plate_size_effect").detected)
    gain.notes.push_back("plate_size_effect: extension = the base soil at plate diameters x0.5 and x2 (ratio >= 2) "
                         "and the Reece form; not run here (compares simulated plates, not the measurement)");
  if (exts.empty()) {
    gain.reason = "no detected effect has a simulation extension";
    return;
  }
  // The engine logs its stages; keep stdout for the report (--json).
  spdlog::set_default_logger(spdlog::stderr_color_mt("diagnose-extend"));
  worker::DemJobRunner runner;
  const std::string engine = runner.engine_version();
  gain.evaluated = mode == "local";
  for (auto& e : exts) {
    const std::string key = spec::job_key(e.spec, engine);
    const std::string sweep_name = "diagnose-" + e.effect + "-" + key.substr(0, 10);
    if (mode == "submit") {
      v1::ClientRequest req;
      auto* sub = req.mutable_submit();
      sub->mutable_sweep()->set_name(sweep_name);
      sub->mutable_sweep()->set_description("soilsweep diagnose extension: " + e.extension);
      *sub->mutable_sweep()->mutable_base() = e.spec;
      sub->set_source_text(spec::canonical_text(e.spec));
      try {
        const v1::ClientReply rep = scheduler::call_scheduler(scheduler, req);
        gain.notes.push_back("submitted sweep " + sweep_name + " (" + e.extension + ", " +
                             std::to_string(rep.submit().jobs_total()) + " job); rerun with --extend local once it is "
                             "done to report the gain (the stored result is reused)");
      } catch (const scheduler::ClientError& ex) {
        throw ExitCode{fail(std::string("--extend submit: ") + ex.what())};
      }
      continue;
    }
    db::NewJob nj;
    nj.job_key = key;
    nj.static_friction = e.spec.material().static_friction();
    nj.pull_off_force_n = e.spec.material().eepa().pull_off_force_n();
    nj.precompression_m = e.spec.bed().precompression_m();
    nj.diameter_m = e.spec.bevameter().diameter_m();
    nj.seed = e.spec.numerics().seed();
    nj.spec_text = spec::canonical_text(e.spec);
    nj.engine_version = engine;
    const auto counts = db::submit_sweep(dbh, {sweep_name, "soilsweep diagnose --extend local", "", nj.spec_text}, {nj},
                                         db::now_unix_s());
    auto job = db::find_job(dbh, key);
    if (!job) throw ExitCode{fail("--db " + db_path + ": extension job not stored")};
    std::vector<double> z, p;
    double k = 0, n = 0;
    if (counts.reused > 0 || job->state == db::JobState::Done) {
      for (const auto& c : db::curve(dbh, job->id)) { z.push_back(c.sinkage_m); p.push_back(c.pressure_pa); }
      if (const auto r = db::stored_result(dbh, job->id)) { k = r->fit().k_si(); n = r->fit().n(); }
      gain.notes.push_back(e.effect + ": result of job " + std::to_string(job->id) + " reused from the database");
    } else {
      std::fprintf(stderr, "diagnose: running %s (%s) locally, job %lld\n", e.effect.c_str(), e.extension.c_str(),
                   static_cast<long long>(job->id));
      v1::JobSpec js;
      js.set_job_key(key);
      js.set_sweep_name(sweep_name);
      *js.mutable_spec() = e.spec;
      worker::RunContext ctx;
      ctx.threads = threads;
      const worker::RunOutcome out = runner.run(js, ctx);
      const double now = db::now_unix_s();
      db::Transaction tx(dbh);
      job->attempts += 1;
      job->lease_token = 1;
      job->finished_at = now;
      if (job->started_at == 0) job->started_at = now;
      if (out.kind != worker::RunOutcome::Kind::Done) {
        job->state = db::JobState::Failed;
        job->last_error = out.error;
        db::write_job(dbh, *job);
        db::refresh_sweep_states(dbh, now);
        tx.commit();
        gain.notes.push_back(e.effect + ": extension run failed: " + out.error);
        continue;
      }
      db::insert_result(dbh, job->id, 1, "diagnose-local", out.result, now);
      job->state = db::JobState::Done;
      job->worker_id = "diagnose-local";
      db::write_job(dbh, *job);
      db::refresh_sweep_states(dbh, now);
      tx.commit();
      for (const auto& tp : out.result.trace()) { z.push_back(tp.sinkage_m()); p.push_back(tp.pressure_pa()); }
      k = out.result.fit().k_si();
      n = out.result.fit().n();
    }
    dg::GainRow row;
    row.effect = e.effect;
    row.extension = e.extension;
    row.spec_name = e.spec.name();
    row.job = std::to_string(job->id);
    row.rmse_lnp_before = rmse_lnp(t, base_soil->curve, t.lo, t.hi);
    row.rmse_lnp_after = rmse_lnp(t, make_curve(z, p), t.lo, t.hi);
    row.eq6_before = eq6_rel(t, base_soil->k, base_soil->n);
    row.eq6_after = k > 0 ? eq6_rel(t, k, n) : kNaN;
    gain.rows.push_back(row);
  }
}

}  // namespace soilsweep::cli
