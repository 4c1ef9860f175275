// The gain step of `soilsweep diagnose --extend` (diagnose.hpp): the extensions the builders plan
// (extensions.cpp) are obtained — from the database when stored, else through the RunService —
// with the base soil's replicate seeds, and scored against the measured data on the matched plate
// and on the held-out plate.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "extensions.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis {
namespace {

namespace dg = fitting::diagnose;
using extend::evidence_number;
using extend::find_param;
using extend::fmt;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A simulated curve obtained for a spec: from the database, from a run, or not yet (submitted).
struct Obtained {
  bool ok = false;
  std::string job;  // the first replicate's
  int replicates = 1;
  std::vector<double> z, p;
  double k = 0, n = 0;
  // Each replicate's trace as recorded (unload-reload branches included; z, p above are the
  // loading curve's replicate mean).
  std::vector<std::pair<std::vector<double>, std::vector<double>>> raw;
};

// Obtains the curves of specs: stored results are reused, the others go to the RunService.
class Obtainer {
 public:
  Obtainer(db::Database& dbh, RunService& runs, dg::GainReport& gain)
      : dbh_(dbh), runs_(runs), gain_(gain), engine_(runs.engine_version()) {}

  // `spec` once per seed of `seeds` (the base soil's replicates; empty or one: the spec's own seed),
  // reduced to the replicate mean curve and the law of the mean ln p. Not ok unless every replicate is.
  Result<Obtained> obtain(const v1::SimSpec& spec, const std::vector<std::uint64_t>& seeds, const std::string& effect,
                          const std::string& what) {
    if (seeds.size() <= 1) return obtain_one(spec, effect, what);
    Obtained o;
    o.ok = true;
    o.replicates = static_cast<int>(seeds.size());
    std::vector<std::vector<double>> zs, ps;
    double lk = 0, n = 0;
    for (const std::uint64_t seed : seeds) {
      v1::SimSpec s = spec;
      s.mutable_numerics()->set_seed(seed);
      auto r = obtain_one(s, effect, what + ", seed " + std::to_string(seed));
      if (!r) return r.error();
      if (!r->ok) { o.ok = false; continue; }  // run (or submit) the others all the same
      if (o.job.empty()) o.job = r->job;
      o.raw.insert(o.raw.end(), r->raw.begin(), r->raw.end());
      zs.push_back(r->z);
      ps.push_back(r->p);
      lk += std::log(r->k);
      n += r->n;
    }
    if (!o.ok) return o;
    replicate_mean(zs, ps, o.z, o.p);
    o.k = std::exp(lk / static_cast<double>(seeds.size()));
    o.n = n / static_cast<double>(seeds.size());
    return o;
  }

 private:
  Result<Obtained> obtain_one(const v1::SimSpec& spec, const std::string& effect, const std::string& what) {
    RunRequest req;
    req.spec = spec;
    req.job_key = spec::job_key(spec, engine_);
    req.sweep_name = "diagnose-" + effect + "-" + req.job_key.substr(0, 10);
    req.description = "soilsweep diagnose extension: " + what;
    req.effect = effect;
    req.what = what;
    const auto job = db::find_job(dbh_, req.job_key);
    if (job && job->state == db::JobState::Done) return stored(*job, effect + " (" + what + ")");
    auto rep = runs_.run(dbh_, req);
    if (!rep) return rep.error();
    Obtained o;
    switch (rep->kind) {
      case RunReply::Kind::Submitted:
      case RunReply::Kind::Failed:
        gain_.notes.push_back(rep->message);
        return o;
      case RunReply::Kind::Done:
        break;
    }
    o.ok = true;
    o.job = rep->job;
    for (const auto& tp : rep->result.trace()) { o.z.push_back(tp.sinkage_m()); o.p.push_back(tp.pressure_pa()); }
    o.raw.push_back({o.z, o.p});
    o.k = rep->result.fit().k_si();
    o.n = rep->result.fit().n();
    return o;
  }

  Obtained stored(const db::JobRow& job, const std::string& what) {
    Obtained o;
    o.ok = true;
    o.job = std::to_string(job.id);
    for (const auto& c : db::curve(dbh_, job.id)) { o.z.push_back(c.sinkage_m()); o.p.push_back(c.pressure_pa()); }
    o.raw.push_back({o.z, o.p});
    if (const auto r = db::stored_result(dbh_, job.id)) { o.k = r->fit().k_si(); o.n = r->fit().n(); }
    gain_.notes.push_back(what + ": result of job " + o.job + " reused from the database");
    return o;
  }

  db::Database& dbh_;
  RunService& runs_;
  dg::GainReport& gain_;
  std::string engine_;
};

// The unload_reload note: Wong's k0 and Au of the simulated branches (every replicate a trial)
// against the measured.
std::string unload_note(const dg::Diagnosis& d, const v1::SimSpec& spec, const Obtained& o) {
  std::vector<dg::Trial> sim;
  for (size_t i = 0; i < o.raw.size(); ++i)
    sim.push_back({"extension replicate " + std::to_string(i + 1), spec.bevameter().diameter_m(), o.raw[i].first,
                   o.raw[i].second});
  const dg::Effect se = dg::diagnose_measured(sim).effect("unload_reload");
  const dg::Effect& me = d.effect("unload_reload");
  const dg::Estimate *sk = find_param(se, "k0_kN_per_m3"), *sa = find_param(se, "Au_kN_per_m4");
  const dg::Estimate *mk = find_param(me, "k0_kN_per_m3"), *ma = find_param(me, "Au_kN_per_m4");
  char buf[400];
  if (se.detected && sk && sa && mk && ma)
    std::snprintf(buf, sizeof buf,
                  "unload_reload: simulated k0 %.4g kN/m^3, Au %.4g kN/m^4 (%zu replicate trace(s)); measured k0 %.4g "
                  "[%.4g, %.4g], Au %.4g [%.4g, %.4g]: the simulated unloading is %s (calibrate the EEPA "
                  "plasticity ratio / unloading stiffness on k0 and Au)",
                  sk->value, sa->value, o.raw.size(), mk->value, mk->lo, mk->hi, ma->value, ma->lo, ma->hi,
                  sk->value >= mk->lo && sk->value <= mk->hi ? "as stiff as measured (k0 inside its interval)"
                  : sk->value > mk->hi                       ? "stiffer than measured"
                                                             : "softer than measured");
  else
    std::snprintf(buf, sizeof buf, "unload_reload: the simulated traces show no two unload branches with a slope");
  return buf;
}

// The convergence note of particle_scale / container_effect: ln p at z_ref against the previous step.
std::optional<std::string> convergence_note(const dg::Diagnosis& d, const std::string& id, const SimSoil& prev,
                                            const Obtained& o) {
  const dg::Effect& eff = d.effect(id);
  const double zr = evidence_number(eff, "z_ref_m"), res = evidence_number(eff, "measured_resolution_ln_p");
  if (!std::isfinite(zr)) return std::nullopt;
  const Curve after = make_curve(o.z, o.p);
  const double change = std::abs(after.ln_p(zr) - soil_ln_p(prev, zr));  // NaN outside the extension's curve
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%s convergence: ln p at z_ref %.3g mm changes by %.3g from job %lld to the extension (job %s); "
                "the measured resolution is %.3g: %s",
                id.c_str(), zr * 1e3, change, static_cast<long long>(prev.job), o.job.c_str(), res,
                !std::isfinite(change) ? "not evaluable (outside the extension's curve)"
                : change <= res        ? "converged at this step"
                                       : "not converged yet: a further step is needed");
  return std::string(buf);
}

}  // namespace

Status run_extensions(const dg::Diagnosis& d, const std::string& db_path, RunService& runs,
                      const dg::SimulationReport& sim, dg::GainReport& gain) {
  if (!sim.evaluated) {
    gain.reason = "not evaluated: " + sim.reason;
    return {};
  }
  if (sim.best_l2.empty()) {
    gain.reason = "not evaluated: no simulated soil matched by L2";
    return {};
  }
  auto opened = open_db("--db", db_path, db::OpenMode::ReadWrite);
  if (!opened) return opened.error();
  db::Database& dbh = *opened;
  std::vector<SimSoil> soils;
  try {
    soils = load_soils(dbh);
  } catch (const db::Error& e) {
    return Error{"--db " + db_path + ": " + e.what()};
  }
  std::set<double> plate_set;
  for (const auto& t : d.trials) plate_set.insert(t.plate_diameter_m);
  const std::vector<double> plates(plate_set.begin(), plate_set.end());
  // Matched on the largest plate; the smallest is held out (never used to choose or build a spec).
  const Target t = measured_target(d, plates.back());
  const std::optional<Target> held =
      plates.size() >= 2 ? std::optional<Target>(measured_target(d, plates.front())) : std::nullopt;
  const SimSoil* base_soil = nullptr;
  for (const auto& s : soils)
    if (std::to_string(s.job) == sim.best_l2[0].job) base_soil = &s;
  if (!base_soil) {
    gain.reason = "not evaluated: best match vanished from the database";
    return {};
  }
  if (!base_soil->has_spec)
    return Error{"--db " + db_path + ": job " + std::to_string(base_soil->job) + " has no readable spec"};
  const v1::SimSpec base = base_soil->spec;
  extend::Plan plan;
  const extend::Context ctx{d, t, soils, *base_soil, base, plates, db_path};
  for (const auto& row : extend::builders()) {
    if (!d.effect(row.effect).detected) continue;
    if (const Status st = row.build(ctx, plan)) return st;
  }
  gain.notes.insert(gain.notes.end(), plan.notes.begin(), plan.notes.end());
  std::vector<extend::Ext>& exts = plan.exts;
  if (exts.empty() && plan.size_plates.empty()) {
    gain.reason = "no detected effect has a simulation extension";
    return {};
  }
  Obtainer run(dbh, runs, gain);
  // Every extension (and the base soil at the held-out plate, when the database lacks it) is run with
  // the base soil's replicate seeds and compared as a replicate mean, like the base soil.
  const std::vector<std::uint64_t> seeds = base_soil->seeds;
  // Held-out plate: the simulated diameter closest to it; the base soil there (same spec but the
  // plate: from the database, else run or submitted like an extension).
  double held_d = 0;
  if (held && !exts.empty()) {
    for (const auto& s : soils)
      if (held_d == 0 || std::abs(std::log(s.diameter_m / held->diameter_m)) < std::abs(std::log(held_d / held->diameter_m)))
        held_d = s.diameter_m;
    if (std::abs(held_d - base_soil->diameter_m) < 1e-9) {
      held_d = 0;
      gain.notes.push_back("held-out plate: the database has no simulated plate closer to it than the matched one");
    }
  }
  std::optional<Curve> held_before;
  if (held_d > 0) {
    const std::string want = soil_key(base, true, false, false);
    for (const auto& s : soils)
      if (s.has_spec && std::abs(s.diameter_m - held_d) < 1e-9 && soil_key(s.spec, true, false, false) == want)
        held_before = s.curve;
    if (!held_before) {
      v1::SimSpec b = base;
      b.mutable_bevameter()->set_diameter_m(held_d);
      auto o = run.obtain(b, seeds, "heldout", fmt("base soil at the held-out plate %.3g m", held_d));
      if (!o) return o.error();
      if (o->ok) held_before = make_curve(o->z, o->p);
    }
  }
  bool all = true;
  for (auto& e : exts) {
    std::optional<Obtained> chosen;  // the matched-plate run of the kept candidate
    if (e.candidates.size() > 1) {  // choose on the matched plate
      double best = std::numeric_limits<double>::infinity();
      std::string tried;
      for (const auto& [what, spec] : e.candidates) {
        auto got = run.obtain(spec, seeds, e.effect, what);
        if (!got) return got.error();
        Obtained& c = *got;
        const double err = c.ok ? rmse_lnp(t, make_curve(c.z, c.p), t.lo, t.hi) : kNaN;
        if (c.ok && !std::isfinite(err)) {
          const Curve cc = make_curve(c.z, c.p);
          const std::string range = fmt("the measured range is %.3g", t.lo * 1e3) + fmt("..%.3g mm", t.hi * 1e3);
          gain.notes.push_back(e.effect + " (" + what + "): " +
                               (cc.z.size() < 2 ? "its replicates share no sinkage range (" + range + ")"
                                                : fmt("its curve (%.3g", cc.z.front() * 1e3) + fmt("..%.3g mm", cc.z.back() * 1e3) +
                                                      (c.replicates > 1 ? ", the range all replicates cover" : "") +
                                                      ") does not overlap enough of it (" + range + ")"));
        }
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s%.3g", tried.empty() ? "" : " / ", err);
        tried += buf;
        if (std::isfinite(err) && err < best) {
          best = err;
          e.extension = what;
          e.spec = spec;
          chosen = std::move(c);
        }
      }
      if (!std::isfinite(best)) {  // none done yet (submitted, or failed): a rerun chooses
        all = false;
        continue;
      }
      e.extension += " (chosen on the matched plate; RMSE ln p of the " + std::to_string(e.candidates.size()) +
                     " top-layer thicknesses tried: " + tried + ")";
    }
    Obtained o;
    if (chosen) {
      o = *chosen;
    } else {
      auto got = run.obtain(e.spec, seeds, e.effect, e.extension);
      if (!got) return got.error();
      o = std::move(*got);
    }
    std::optional<Obtained> oh;
    if (held_d > 0) {
      v1::SimSpec h = e.spec;
      h.mutable_bevameter()->set_diameter_m(held_d);
      auto got = run.obtain(h, seeds, e.effect, e.extension + fmt(", held-out plate %.3g m", held_d));
      if (!got) return got.error();
      oh = std::move(*got);
    }
    if (!o.ok || (oh && !oh->ok)) all = false;
    if (!o.ok) continue;
    dg::GainRow row;
    row.effect = e.effect;
    row.extension = e.extension;
    row.spec_name = e.spec.name();
    row.job = o.job;
    row.replicates = o.replicates;
    row.rmse_lnp_before = rmse_lnp(t, base_soil->curve, t.lo, t.hi);
    row.rmse_lnp_after = rmse_lnp(t, make_curve(o.z, o.p), t.lo, t.hi);
    row.eq6_before = eq6_rel(t, base_soil->k, base_soil->n);
    row.eq6_after = o.k > 0 ? eq6_rel(t, o.k, o.n) : kNaN;
    if (held_d > 0) {
      row.heldout_diameter_m = held->diameter_m;
      if (held_before) row.heldout_before = rmse_lnp(*held, *held_before, held->lo, held->hi);
      if (oh->ok) row.heldout_after = rmse_lnp(*held, make_curve(oh->z, oh->p), held->lo, held->hi);
    }
    if (e.effect == "unload_reload") gain.notes.push_back(unload_note(d, e.spec, o));
    for (const auto& [id, prev] : plan.convergence) {
      if (id != e.effect || !prev) continue;
      if (auto note = convergence_note(d, id, *prev, o)) gain.notes.push_back(*note);
    }
    gain.rows.push_back(row);
  }
  if (!plan.size_plates.empty()) {
    const dg::Effect& eff = d.effect("plate_size_effect");
    const double z_ref = evidence_number(eff, "z_ref_m");
    const std::string want = soil_key(base, true, false, false);
    std::vector<double> lnd, lnp;
    std::map<double, Curve> at_plate;
    std::string first_job, list;
    int reps = 1;
    bool done = true;
    for (const double dp : plan.size_plates) {
      Curve c;
      double k = 0, n = 0;
      bool have = false;
      for (const auto& so : soils)
        if (so.has_spec && std::abs(so.diameter_m - dp) < 1e-9 && soil_key(so.spec, true, false, false) == want) {
          c = so.curve, k = so.k, n = so.n, have = true;
          if (first_job.empty()) first_job = std::to_string(so.job);
          reps = static_cast<int>(so.replicates.size());
        }
      if (!have) {
        v1::SimSpec b = base;
        b.mutable_bevameter()->set_diameter_m(dp);
        auto got = run.obtain(b, seeds, "plate_size_effect", fmt("base soil at plate %.3g m", dp));
        if (!got) return got.error();
        const Obtained& o = *got;
        if (!o.ok) { done = false; continue; }
        c = make_curve(o.z, o.p), k = o.k, n = o.n;
        if (first_job.empty()) first_job = o.job;
        reps = o.replicates;
      }
      at_plate[dp] = c;
      const double v = c.ln_p(z_ref);
      lnd.push_back(std::log(dp));
      lnp.push_back(std::isfinite(v) ? v : std::log(k) + n * std::log(z_ref));
      list += (list.empty() ? "" : ", ") + fmt("%.3g", dp);
    }
    if (!done) {
      all = false;
    } else if (std::isfinite(z_ref)) {
      // Before: the base soil's one simulated plate stands for every measured plate; after: each
      // measured plate against the simulation at its own diameter. RMS over the measured plates.
      double sb = 0, sa = 0;
      int nb = 0, na = 0;
      for (const double dm : plates) {
        const Target tm = measured_target(d, dm);
        const double b = rmse_lnp(tm, base_soil->curve, tm.lo, tm.hi), a = rmse_lnp(tm, at_plate[dm], tm.lo, tm.hi);
        if (std::isfinite(b)) { sb += b * b; ++nb; }
        if (std::isfinite(a)) { sa += a * a; ++na; }
      }
      const dg::LinReg reg = dg::linear_regression(lnd, lnp);
      const double sim_beta = reg.ok ? reg.c1 : kNaN;
      const dg::Estimate* mb = find_param(eff, "size_exponent");
      dg::GainRow row;
      row.effect = "plate_size_effect";
      row.extension = "the base soil simulated at plates " + list + " m (RMSE ln p over all measured plates: before, the " +
                      fmt("%.3g m plate for every one; after, each at its own diameter)", base_soil->diameter_m);
      row.spec_name = base.name();
      row.job = first_job;
      row.replicates = reps;
      row.rmse_lnp_before = nb ? std::sqrt(sb / nb) : kNaN;
      row.rmse_lnp_after = na ? std::sqrt(sa / na) : kNaN;
      row.eq6_before = row.eq6_after = kNaN;
      gain.rows.push_back(row);
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "plate_size_effect: simulated size exponent d ln p / d ln D = %.3g at z_ref %.3g mm over plates %s m; "
                    "measured %.3g [%.3g, %.3g]: %s",
                    sim_beta, z_ref * 1e3, list.c_str(), mb ? mb->value : kNaN, mb ? mb->lo : kNaN, mb ? mb->hi : kNaN,
                    !mb || !std::isfinite(sim_beta) ? "not compared"
                    : sim_beta >= mb->lo && sim_beta <= mb->hi
                        ? "the simulated soil reproduces the measured size effect"
                        : "the simulated soil does not reproduce the measured size effect (calibrate on several plates)");
      gain.notes.push_back(buf);
    }
  }
  gain.evaluated = !gain.rows.empty();
  if (!all) gain.reason = gain.mode == "submit" ? "partly evaluated: submitted runs are not done yet" : "partly evaluated: a run failed";
  return {};
}

}  // namespace soilsweep::analysis
