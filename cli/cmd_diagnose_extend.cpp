// The extended simulations of `soilsweep diagnose --extend` (diagnose_sim.hpp): two-layer, loose-top
// and graded beds built from the best-matching simulated soil, run locally (the worker's job code)
// or submitted to a scheduler, stored in the database, and their gain against the measured data
// on the matched plate and on the held-out plate.
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <variant>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common.hpp"
#include "diagnose_sim.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/scheduler/job_book.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep::cli {
namespace {

namespace dg = fitting::diagnose;
using namespace diag;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(const char* f, double a) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

const dg::Estimate* find_param(const dg::Effect& e, const std::string& name) {
  for (const auto& p : e.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

// A numeric entry of an effect's evidence (NaN when absent or not a number).
double evidence_number(const dg::Effect& e, const std::string& key) {
  for (const auto& ev : e.evidence)
    if (ev.key == key && std::holds_alternative<double>(ev.value)) return std::get<double>(ev.value);
  return kNaN;
}

// A simulated curve obtained for a spec: from the database, from a local run, or not yet (submitted).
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

// Runs or submits specs and stores local runs in the database, reusing stored results.
class Runner {
 public:
  Runner(db::Database& dbh, std::string db_path, std::string mode, std::string scheduler, int threads,
         dg::GainReport& gain)
      : dbh_(dbh), db_path_(std::move(db_path)), mode_(std::move(mode)), scheduler_(std::move(scheduler)),
        threads_(threads), gain_(gain), engine_(runner_.engine_version()) {}

  // `spec` once per seed of `seeds` (the base soil's replicates; empty or one: the spec's own seed),
  // reduced to the replicate mean curve and the law of the mean ln p. Not ok unless every replicate is.
  Obtained obtain(const v1::SimSpec& spec, const std::vector<std::uint64_t>& seeds, const std::string& effect,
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
      const Obtained r = obtain_one(s, effect, what + ", seed " + std::to_string(seed));
      if (!r.ok) { o.ok = false; continue; }  // run (or submit) the others all the same
      if (o.job.empty()) o.job = r.job;
      o.raw.insert(o.raw.end(), r.raw.begin(), r.raw.end());
      zs.push_back(r.z);
      ps.push_back(r.p);
      lk += std::log(r.k);
      n += r.n;
    }
    if (!o.ok) return o;
    replicate_mean(zs, ps, o.z, o.p);
    o.k = std::exp(lk / static_cast<double>(seeds.size()));
    o.n = n / static_cast<double>(seeds.size());
    return o;
  }

 private:
  Obtained obtain_one(const v1::SimSpec& spec, const std::string& effect, const std::string& what) {
    Obtained o;
    const std::string key = spec::job_key(spec, engine_);
    const std::string sweep_name = "diagnose-" + effect + "-" + key.substr(0, 10);
    auto job = db::find_job(dbh_, key);
    if (job && job->state == db::JobState::Done) return stored(*job, effect + " (" + what + ")");
    if (mode_ == "submit") {
      v1::ClientRequest req;
      auto* sub = req.mutable_submit();
      sub->mutable_sweep()->set_name(sweep_name);
      sub->mutable_sweep()->set_description("soilsweep diagnose extension: " + what);
      *sub->mutable_sweep()->mutable_base() = spec;
      sub->set_source_text(spec::canonical_text(spec));
      try {
        const v1::ClientReply rep = scheduler::call_scheduler(scheduler_, req);
        gain_.notes.push_back("submitted sweep " + sweep_name + " (" + effect + ": " + what + ", " +
                              std::to_string(rep.submit().jobs_total()) + " job); rerun once it is done to report "
                              "the gain (the stored result is reused)");
      } catch (const scheduler::ClientError& ex) {
        throw ExitCode{fail(std::string("--extend submit: ") + ex.what())};
      }
      return o;
    }
    const db::NewJob nj = scheduler::job_row(spec, key, engine_);
    db::submit_sweep(dbh_, {sweep_name, "soilsweep diagnose --extend local", "", nj.spec_text}, {nj}, db::now_unix_s());
    job = db::find_job(dbh_, key);
    if (!job) throw ExitCode{fail("--db " + db_path_ + ": extension job not stored")};
    if (job->state == db::JobState::Done) return stored(*job, effect + " (" + what + ")");
    if (!logger_set_) {  // the engine logs its stages; keep stdout for the report (--json)
      spdlog::set_default_logger(spdlog::stderr_color_mt("diagnose-extend"));
      logger_set_ = true;
    }
    std::fprintf(stderr, "diagnose: running %s (%s) locally, job %lld\n", effect.c_str(), what.c_str(),
                 static_cast<long long>(job->id));
    v1::JobSpec js;
    js.set_job_key(key);
    js.set_sweep_name(sweep_name);
    *js.mutable_spec() = spec;
    worker::RunContext ctx;
    ctx.threads = threads_;
    const worker::RunOutcome out = runner_.run(js, ctx);
    const double now = db::now_unix_s();
    db::Transaction tx(dbh_);
    job->attempts += 1;
    job->lease_token = 1;
    job->finished_at = now;
    if (job->started_at == 0) job->started_at = now;
    if (out.kind != worker::RunOutcome::Kind::Done) {
      job->state = db::JobState::Failed;
      job->last_error = out.error;
      db::write_job(dbh_, *job);
      db::refresh_sweep_states(dbh_, now);
      tx.commit();
      gain_.notes.push_back(effect + " (" + what + "): extension run failed: " + out.error);
      return o;
    }
    db::insert_result(dbh_, job->id, 1, "diagnose-local", out.result, now);
    job->state = db::JobState::Done;
    job->worker_id = "diagnose-local";
    db::write_job(dbh_, *job);
    db::refresh_sweep_states(dbh_, now);
    tx.commit();
    o.ok = true;
    o.job = std::to_string(job->id);
    for (const auto& tp : out.result.trace()) { o.z.push_back(tp.sinkage_m()); o.p.push_back(tp.pressure_pa()); }
    o.raw.push_back({o.z, o.p});
    o.k = out.result.fit().k_si();
    o.n = out.result.fit().n();
    return o;
  }

  Obtained stored(const db::JobRow& job, const std::string& what) {
    Obtained o;
    o.ok = true;
    o.job = std::to_string(job.id);
    for (const auto& c : db::curve(dbh_, job.id)) { o.z.push_back(c.sinkage_m); o.p.push_back(c.pressure_pa); }
    o.raw.push_back({o.z, o.p});
    if (const auto r = db::stored_result(dbh_, job.id)) { o.k = r->fit().k_si(); o.n = r->fit().n(); }
    gain_.notes.push_back(what + ": result of job " + o.job + " reused from the database");
    return o;
  }

  db::Database& dbh_;
  std::string db_path_, mode_, scheduler_;
  int threads_;
  dg::GainReport& gain_;
  worker::DemJobRunner runner_;
  std::string engine_;
  bool logger_set_ = false;
};

struct Ext {
  std::string effect, extension;
  v1::SimSpec spec;
  // Alternatives to `spec` (layer thicknesses): each is run on the matched plate and the one with the
  // lowest RMSE of ln p there becomes the extension; the held-out plate is run for that one only.
  std::vector<std::pair<std::string, v1::SimSpec>> candidates;
};

}  // namespace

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
  // Matched on the largest plate; the smallest is held out (never used to choose or build a spec).
  const Target t = measured_target(d, *plates.rbegin());
  const std::optional<Target> held =
      plates.size() >= 2 ? std::optional<Target>(measured_target(d, *plates.begin())) : std::nullopt;
  auto spec_of = [&](const SimSoil& s) {
    if (!s.has_spec) throw ExitCode{fail("--db " + db_path + ": job " + std::to_string(s.job) + " has no readable spec")};
    return s.spec;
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
  std::vector<Ext> exts;
  const v1::SimSpec base = spec_of(*base_soil);
  const double top = base.bed().top_layer_height_m();
  if (d.effect("layered_bed").detected) {
    const double H = find_param(d.effect("layered_bed"), "interface_depth_m")->value;
    const SimSoil* upper = best_on(t.lo, H);
    const SimSoil* lower = best_on(H, t.hi);
    if (upper && lower && upper == lower) {
      // Both sides of the knee match one soil best: a two-layer bed of it is that soil again.
      gain.notes.push_back("layered_bed: job " + std::to_string(upper->job) +
                           " matches best both above and below the interface depth: the database does "
                           "not resolve the layers (add soils that differ in the swept axes)");
    } else if (upper && lower && H < top) {
      const v1::SimSpec su = spec_of(*upper), sl = spec_of(*lower);
      // Each layer takes the material, the particles (grain size) and the compaction of its soil. The
      // knee is the sinkage at which the plate starts to feel the stiffer layer; the layer itself may
      // lie up to about one plate diameter below it (the pressure bulb: under a circular load the
      // vertical stress is still ~65 % of the surface pressure 0.5 D below the plate, ~28 % at 1 D).
      // Top-layer thicknesses H, H + D/4, H + D/2 and H + 3D/4 (those leaving two coarse grains
      // below) are run on the matched plate and the best one is the extension (docs/diagnosis.md).
      // Compaction: a catalogue soil was pre-compressed by P over its bed height T, a vertical strain
      // P / T; the bottom layer gets that strain (filled to L / (1 - P/T) and compressed to L, so it
      // ends near the thickness asked for), the top layer its soil's strain as a whole-bed
      // pre-compression of its thickness. Engine 1.1 gave the bottom layer the soil's P whatever its
      // thickness, and a lower layer's own pre-compression shortens it (the top one grows by as much).
      const double two_grains = 4 * std::max(su.particle().sphere_radius_m(), sl.particle().sphere_radius_m());
      auto strain_of = [](const v1::SimSpec& x) {
        const double T = x.bed().top_layer_height_m();
        return T > 0 ? std::clamp(x.bed().precompression_m() / T, 0.0, 0.9) : 0.0;
      };
      const double eu = strain_of(su), el = strain_of(sl);
      Ext e{"layered_bed", "", {}, {}};
      for (double c : {0.0, 0.25, 0.5, 0.75}) {
        const double h = H + c * t.diameter_m;
        if (c > 0 && h > top - two_grains) break;
        v1::SimSpec s = su;
        s.set_name(su.name() + "-two-layer");
        s.mutable_bed()->clear_layers();
        auto* bottom = s.mutable_bed()->add_layers();
        const double fill = (top - h) / (1 - el);
        bottom->set_thickness_m(fill);
        *bottom->mutable_material() = sl.material();
        *bottom->mutable_particle() = sl.particle();
        bottom->set_precompression_m(fill - (top - h));
        auto* upper_layer = s.mutable_bed()->add_layers();
        upper_layer->set_thickness_m(h);
        *upper_layer->mutable_material() = su.material();
        *upper_layer->mutable_particle() = su.particle();
        s.mutable_bed()->set_precompression_m(eu * h);
        e.candidates.push_back({fmt("two-layer bed: top %.3g m as job ", h) + std::to_string(upper->job) +
                                    ", below as job " + std::to_string(lower->job),
                                s});
      }
      e.extension = e.candidates.front().first;
      e.spec = e.candidates.front().second;
      exts.push_back(std::move(e));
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
    exts.push_back({"seating_offset", fmt("loose top layer %.3g m (no pre-compression)", loose), s, {}});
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
    char buf[160];
    std::snprintf(buf, sizeof buf, "graded bed: 3 layers, pre-compression %.3g..0 m with height", P);
    exts.push_back({"depth_gradient", buf, s, {}});
  }
  // unload_reload: the base soil with unload-reload cycles at the measured unload depths (clusters
  // of the matched plate's branch depths, those inside the base soil's simulated stroke) down to the
  // measured unload fraction (median of p_bottom / p_u); the simulated branches give k0 and Au.
  if (d.effect("unload_reload").detected) {
    std::vector<double> zu, frac;
    for (int pass = 0; pass < 2 && zu.empty(); ++pass)
      for (const auto& tr : d.trials) {
        if (pass == 0 && std::abs(tr.plate_diameter_m - t.diameter_m) > 5e-5) continue;
        for (const auto& b : tr.unloads)
          if (b.ok && b.p_u > 0 && b.bottom < tr.p_pa.size()) {
            zu.push_back(b.z_u);
            frac.push_back(std::clamp(tr.p_pa[b.bottom] / b.p_u, 0.0, 0.9));
          }
      }
    std::sort(zu.begin(), zu.end());
    std::sort(frac.begin(), frac.end());
    std::vector<double> depths;
    for (size_t i = 0; i < zu.size();) {  // a cluster: depths within 25 % of its shallowest
      size_t j = i;
      double sum = 0;
      while (j < zu.size() && zu[j] <= 1.25 * zu[i]) sum += zu[j++];
      depths.push_back(sum / static_cast<double>(j - i));
      i = j;
    }
    const double stroke = base_soil->curve.z.empty() ? 0 : base_soil->curve.z.back();
    std::string list;
    v1::SimSpec s = base;
    s.set_name(base.name() + "-unload");
    s.mutable_bevameter()->clear_unload_at_sinkage_m();
    for (double z : depths)
      if (z < 0.95 * stroke) {
        s.mutable_bevameter()->add_unload_at_sinkage_m(z);
        list += (list.empty() ? "" : ", ") + fmt("%.3g", z * 1e3);
      }
    const double f = frac.empty() ? 0.0 : frac[frac.size() / 2];
    s.mutable_bevameter()->set_unload_fraction(f);
    // Each cycle travels up and down again: up to ~0.3 z_u each way at these fractions (the `tiny`
    // bed rebounds 4 mm from 13 mm at 0.1), so the penetration time grows to keep the stroke; and the
    // trace gets >= ~10 points over a rebound of 0.2 z_u of the shallowest cycle.
    const double speed = std::max(s.bevameter().speed_m_s(), 1e-9);
    double extra = 0, zmin = std::numeric_limits<double>::infinity();
    for (double z : s.bevameter().unload_at_sinkage_m()) { extra += 2 * 0.3 * z; zmin = std::min(zmin, z); }
    s.mutable_bevameter()->set_duration_s(s.bevameter().duration_s() + extra / speed);
    if (std::isfinite(zmin))
      s.mutable_bevameter()->set_save_interval_s(std::min(s.bevameter().save_interval_s(), 0.02 * zmin / speed));
    if (s.bevameter().unload_at_sinkage_m_size() >= 2)
      exts.push_back({"unload_reload", "unload-reload cycles at " + list + fmt(" mm of sinkage, down to %.2g of the force", f),
                      s, {}});
    else
      gain.notes.push_back("unload_reload: fewer than two measured unload depths lie inside the simulated stroke (" +
                           fmt("%.3g mm): no extension", stroke * 1e3));
  }
  // particle_scale: the two finest simulated grain sizes still disagree, so the next step of the
  // convergence study: the base soil with grains 2/3 of the finest simulated (every size of the
  // particle template, layers included, and the neighbour skin scaled alike). container_effect: the
  // base soil in a box 1.5 x the largest simulated. The convergence check (ln p at z_ref against
  // the previous step, and the measured resolution) is a note.
  auto series_extreme = [&](bool grain) {
    const std::string want = soil_key(base, true, grain, !grain);
    double v = grain ? base.particle().sphere_radius_m() : std::max(base.bed().box_length_x_m(), base.bed().box_length_y_m());
    const SimSoil* at = base_soil;
    for (const auto& s : soils) {
      if (!s.has_spec || soil_key(s.spec, true, grain, !grain) != want) continue;
      const double x = grain ? s.spec.particle().sphere_radius_m()
                             : std::max(s.spec.bed().box_length_x_m(), s.spec.bed().box_length_y_m());
      if (grain ? x < v : x > v) { v = x; at = &s; }
    }
    return std::make_pair(v, at);
  };
  std::vector<std::pair<std::string, const SimSoil*>> convergence;  // effect -> the previous step's soil
  if (d.effect("particle_scale").detected) {
    const auto [finest, at] = series_extreme(true);
    const double f = (2.0 / 3.0) * finest / base.particle().sphere_radius_m();
    v1::SimSpec s = base;
    s.set_name(base.name() + "-finer");
    auto scale = [f](v1::Particle* p) {
      p->set_sphere_radius_m(p->sphere_radius_m() * f);
      p->set_sphere_spacing_m(p->sphere_spacing_m() * f);
    };
    scale(s.mutable_particle());
    for (auto& l : *s.mutable_bed()->mutable_layers())
      if (l.has_particle()) scale(l.mutable_particle());
    s.mutable_numerics()->set_skin_m(s.numerics().skin_m() * f);
    exts.push_back({"particle_scale",
                    fmt("finer grains: sphere radius %.3g m", s.particle().sphere_radius_m()) +
                        fmt(" (2/3 of the finest simulated, %.3g m)", finest),
                    s, {}});
    convergence.push_back({"particle_scale", at});
  }
  if (d.effect("container_effect").detected) {
    const auto [largest, at] = series_extreme(false);
    v1::SimSpec s = base;
    s.set_name(base.name() + "-larger-box");
    s.mutable_bed()->set_box_length_x_m(1.5 * largest);
    s.mutable_bed()->set_box_length_y_m(1.5 * largest);
    exts.push_back({"container_effect", fmt("larger box: %.3g m square (1.5 x the largest simulated)", 1.5 * largest), s, {}});
    convergence.push_back({"container_effect", at});
  }
  // plate_size_effect: the base soil at every measured plate diameter, and at 0.5 x the smallest and
  // 2 x the largest when the measured plates are fewer than three or span a ratio below 2.
  std::vector<double> size_plates;
  if (d.effect("plate_size_effect").detected) {
    size_plates.assign(plates.begin(), plates.end());
    if (size_plates.size() < 3 || size_plates.back() / size_plates.front() < 2) {
      size_plates.insert(size_plates.begin(), 0.5 * size_plates.front());
      size_plates.push_back(2 * size_plates.back());
    }
  }
  if (exts.empty() && size_plates.empty()) {
    gain.reason = "no detected effect has a simulation extension";
    return;
  }
  Runner run(dbh, db_path, mode, scheduler, threads, gain);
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
      const Obtained o = run.obtain(b, seeds, "heldout", fmt("base soil at the held-out plate %.3g m", held_d));
      if (o.ok) held_before = make_curve(o.z, o.p);
    }
  }
  bool all = true;
  for (auto& e : exts) {
    std::optional<Obtained> chosen;  // the matched-plate run of the kept candidate
    if (e.candidates.size() > 1) {  // choose on the matched plate
      double best = std::numeric_limits<double>::infinity();
      std::string tried;
      for (const auto& [what, spec] : e.candidates) {
        Obtained c = run.obtain(spec, seeds, e.effect, what);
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
    const Obtained o = chosen ? *chosen : run.obtain(e.spec, seeds, e.effect, e.extension);
    std::optional<Obtained> oh;
    if (held_d > 0) {
      v1::SimSpec h = e.spec;
      h.mutable_bevameter()->set_diameter_m(held_d);
      oh = run.obtain(h, seeds, e.effect, e.extension + fmt(", held-out plate %.3g m", held_d));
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
    if (e.effect == "unload_reload") {
      // Wong's k0 and Au of the simulated branches (every replicate a trial) against the measured.
      std::vector<dg::Trial> sim;
      for (size_t i = 0; i < o.raw.size(); ++i)
        sim.push_back({"extension replicate " + std::to_string(i + 1), e.spec.bevameter().diameter_m(), o.raw[i].first,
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
      gain.notes.push_back(buf);
    }
    for (const auto& [id, prev] : convergence) {
      if (id != e.effect || !prev) continue;
      const dg::Effect& eff = d.effect(id);
      const double zr = evidence_number(eff, "z_ref_m"), res = evidence_number(eff, "measured_resolution_ln_p");
      if (!std::isfinite(zr)) continue;
      const Curve after = make_curve(o.z, o.p);
      const double change = std::abs(after.ln_p(zr) - soil_ln_p(*prev, zr));  // NaN outside the extension's curve
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "%s convergence: ln p at z_ref %.3g mm changes by %.3g from job %lld to the extension (job %s); "
                    "the measured resolution is %.3g: %s",
                    id.c_str(), zr * 1e3, change, static_cast<long long>(prev->job), o.job.c_str(), res,
                    !std::isfinite(change) ? "not evaluable (outside the extension's curve)"
                    : change <= res        ? "converged at this step"
                                           : "not converged yet: a further step is needed");
      gain.notes.push_back(buf);
    }
    gain.rows.push_back(row);
  }
  if (!size_plates.empty()) {
    const dg::Effect& eff = d.effect("plate_size_effect");
    const double z_ref = evidence_number(eff, "z_ref_m");
    const std::string want = soil_key(base, true, false, false);
    std::vector<double> lnd, lnp;
    std::map<double, Curve> at_plate;
    std::string first_job, list;
    int reps = 1;
    bool done = true;
    for (const double dp : size_plates) {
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
        const Obtained o = run.obtain(b, seeds, "plate_size_effect", fmt("base soil at plate %.3g m", dp));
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
  if (!all) gain.reason = mode == "submit" ? "partly evaluated: submitted runs are not done yet" : "partly evaluated: a run failed";
}

}  // namespace soilsweep::cli
