// `soilsweep reproduce` (reproduce.hpp): regenerates the paper reproduction (docs/reproduction.md
// and its figures) from the results of one sweep in a soil-response database: the p-z curves in the
// layout of the paper's Figures 10-13, the ranges and trends of section 6 with their statistics, the
// Figure 14 match (Eq. 6 and L2, by the fitting library's matcher), an agrees/differs table with the
// likely reasons of each difference, the measured cost with the projection of the full paper sweep,
// and (--fidelity-db) the grid points rerun with the preset's coarsenings undone one at a time.
// Every number comes from the database (and the paper preset for the projection); the paper's
// values are in paper_claims.hpp.
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "soilsweep/analysis/reproduce.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis::reproduce {
namespace {

namespace fs = std::filesystem;
using fitting::GridAxis;
using Args = Request;

// The sweep to reproduce: --sweep, or the only sweep of the database.
Result<std::string> pick_sweep(db::Database& d, const Args& a, Inputs& in) {
  const auto all = db::sweep_counts(d, a.sweep);
  if (all.empty())
    return Error{"--db " + a.db + ": " + (a.sweep.empty() ? "no sweep in the database" : "no sweep named '" + a.sweep + "'")};
  if (a.sweep.empty() && all.size() > 1) {
    std::string names;
    for (const auto& s : all) names += (names.empty() ? "" : ", ") + s.name;
    return Error{"--db " + a.db + ": several sweeps (" + names + "): choose one with --sweep NAME"};
  }
  const auto& s = all.front();
  in.total_jobs = static_cast<int>(s.total);
  in.failed_jobs = static_cast<int>(s.failed);
  in.unfinished_jobs = static_cast<int>(s.queued + s.leased);
  in.sweep_created_at = s.created_at;
  in.sweep_finished_at = s.finished_at;
  return s.name;
}

Status load(const Args& a, Inputs& in) {
  if (!fs::exists(a.db))
    return Error{"--db " + a.db + ": no such file (a soil-response database written by `soilsweep sweep` or the scheduler)"};
  try {
    auto d = db::Database::open(a.db, {db::OpenMode::ReadOnly});
    db::ReadTransaction snapshot(d);
    auto sweep = pick_sweep(d, a, in);
    if (!sweep) return sweep.error();
    in.sweep = *sweep;
    db::ResultFilter f;
    f.sweep = in.sweep;
    LoadOptions lo;  // fitted results of the sweep, with their job rows and stored results
    lo.with_result = true;
    for (auto& run : load_runs(d, f, lo)) {
      const db::ResultView& r = run.row;
      const db::JobRow* row = &run.job;
      const auto& res = run.result;
      if (row->id != r.job_id || !res) continue;
      Job j;
      j.job_id = r.job_id;
      j.job_key = r.job_key;
      j.seed = r.seed;
      j.soil.at = {r.static_friction, r.pull_off_force_n, r.precompression_m, r.diameter_m};
      j.soil.k_si = r.k_si;
      j.soil.n = r.n;
      j.soil.porosity = r.porosity;
      j.soil.r2 = r.r2;
      j.soil.fit_z_max_m = res->fit().z_max_m();
      j.soil.job_id = r.job_id;
      if (!run.has_spec) return Error{"--db " + a.db + ": job " + std::to_string(r.job_id) + ": stored spec does not parse"};
      j.spec = run.spec;
      j.soil_key = soil_key(j.spec);
      j.porosity_mass_based = res->porosity_mass_based();
      j.spheres = res->spheres();
      j.particles = res->particles();
      j.steps = res->steps();
      j.dt_s = res->dt_s();
      j.wall_s = res->timings().wall_s();
      j.sphere_steps_per_s = res->timings().sphere_steps_per_s();
      j.sphere_steps = res->sphere_steps();
      j.sphere_steps_reused = res->sphere_steps_reused();
      j.reused_bed = res->reused_bed();
      if (!(j.sphere_steps_per_s > 0) && j.wall_s > 0)
        j.sphere_steps_per_s = static_cast<double>(j.spheres) * static_cast<double>(j.steps) / j.wall_s;
      j.worker_id = r.worker_id;
      j.started_at = row->started_at;
      j.finished_at = row->finished_at;
      Curve c;
      for (auto& p : run.trace)
        if (p.sinkage_m() >= 0) c.push_back(std::move(p));
      in.curves[r.job_id] = std::move(c);
      in.jobs.push_back(std::move(j));
    }
  } catch (const db::Error& e) {
    return Error{"--db " + a.db + ": " + e.what()};
  }
  if (in.jobs.empty())
    return Error{"--db " + a.db + ": sweep '" + in.sweep + "' has no result with a fit (" + std::to_string(in.total_jobs) +
                 " jobs, " + std::to_string(in.failed_jobs) + " failed)"};
  // Expansion order for replicate averaging: by axis values, then seed.
  std::sort(in.jobs.begin(), in.jobs.end(), [](const Job& x, const Job& y) {
    return x.soil.at != y.soil.at ? x.soil.at < y.soil.at : x.seed < y.seed;
  });
  std::vector<std::string> keys;
  for (const auto& j : in.jobs) {
    in.results.push_back(j.soil);
    keys.push_back(j.soil_key);
  }
  // The one replicate rule (soils.hpp): specs equal but for the seed.
  in.soils = fitting::average_replicates(in.results, replicate_groups(keys));
  // Stiffness is compared at half the shallowest fitted depth: every fit interpolates there.
  double zmin = INFINITY;
  for (const auto& s : in.soils)
    if (s.fit_z_max_m > 0) zmin = std::min(zmin, s.fit_z_max_m);
  in.z_ref_m = std::isfinite(zmin) ? 0.5 * zmin : 0.01;
  return {};
}

// The two levels (a < b) nearest to (want_a, want_b): minimises |a - want_a| + |b - want_b|. One
// level when the axis has one.
std::vector<double> nearest_pair(const std::vector<double>& levels_in, double want_a, double want_b) {
  std::vector<double> lv = levels_in;
  std::sort(lv.begin(), lv.end());
  if (lv.size() < 2) return lv;
  std::pair<double, double> best{lv[0], lv[1]};
  double cost = INFINITY;
  for (std::size_t i = 0; i < lv.size(); ++i)
    for (std::size_t j = i + 1; j < lv.size(); ++j) {
      const double c = std::abs(lv[i] - want_a) + std::abs(lv[j] - want_b);
      if (c < cost - 1e-15) {
        cost = c;
        best = {lv[i], lv[j]};
      }
    }
  return {best.first, best.second};
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

void plan_figures(Inputs& in) {
  const auto pcs = nearest_pair(fitting::axis_levels(in.results, GridAxis::precompression),
                                fitting::paper::kFigurePrecompressionM[0], fitting::paper::kFigurePrecompressionM[1]);
  const auto ds = nearest_pair(fitting::axis_levels(in.results, GridAxis::diameter), fitting::paper::kSmallPlateM,
                               fitting::paper::kLargePlateM);
  auto fr = fitting::axis_levels(in.results, GridAxis::friction);
  auto po = fitting::axis_levels(in.results, GridAxis::pull_off);
  const bool exact = pcs.size() == 2 && ds.size() == 2 && close(pcs[0], 0.1) && close(pcs[1], 0.2) &&
                     close(ds[0], 0.2) && close(ds[1], 0.4);
  auto levels = [](const std::vector<double>& v, const char* only) {
    char b[128];
    if (v.size() == 2) std::snprintf(b, sizeof b, "%g and %g m", v[0], v[1]);
    else std::snprintf(b, sizeof b, "%g m (%s)", v.empty() ? NAN : v[0], only);
    return std::string(b);
  };
  const std::string buf = std::string("The paper shows pre-compression 0.100 and 0.200 m with plates 0.2 and 0.4 m. ") +
                          (exact ? "This sweep has them: pre-compression "
                                 : "This sweep does not have those levels; the nearest ones (the pair with the "
                                   "smallest summed distance, in order) are pre-compression ") +
                          levels(pcs, "the only level") + " and plate diameter " + levels(ds, "the only plate") + ".";
  in.figure_note = buf;
  int number = 10;
  for (std::size_t i = 0; i < pcs.size(); ++i)
    for (std::size_t k = 0; k < ds.size(); ++k) {
      Figure f;
      f.paper_number = number++;
      f.precompression_m = pcs[i];
      f.diameter_m = ds[k];
      f.paper_precompression_m = fitting::paper::kFigurePrecompressionM[i];
      f.paper_diameter_m = k == 0 ? fitting::paper::kSmallPlateM : fitting::paper::kLargePlateM;
      f.frictions = fr;
      f.pull_offs = po;
      for (double s : fr) {
        std::vector<const Job*> row;
        for (double p : po) {
          const Job* hit = nullptr;
          for (const auto& j : in.jobs)
            if (!hit && close(j.soil.value(GridAxis::friction), s) && close(j.soil.value(GridAxis::pull_off), p) &&
                close(j.soil.value(GridAxis::precompression), f.precompression_m) &&
                close(j.soil.value(GridAxis::diameter), f.diameter_m))
              hit = &j;
          row.push_back(hit);
        }
        f.panels.push_back(row);
      }
      in.figures.push_back(f);
    }
}

// Figure 14 with the fitting library's matcher: Eq. 6 and L2 (log) on the plate nearest 0.4 m,
// over 0 .. min(--zmax, shallowest fitted depth of those soils) so that no law is extrapolated.
void field_match(Inputs& in, double zmax) {
  FieldMatch& m = in.match;
  m.diameter_m = fitting::nearest_level(in.results, GridAxis::diameter, fitting::paper::kMatchDiameterM);
  std::vector<fitting::Candidate> cands;
  std::vector<const Job*> of;
  double zfit = INFINITY;
  for (const auto& j : in.jobs) {
    if (!close(j.soil.value(GridAxis::diameter), m.diameter_m)) continue;
    const Curve& c = in.curves.at(j.job_id);
    cands.push_back({std::to_string(j.job_id), "", j.soil.value(GridAxis::diameter), j.soil.k_si, j.soil.n, sinkages(c),
                     pressures(c)});
    of.push_back(&j);
    zfit = std::min(zfit, j.soil.fit_z_max_m);
  }
  m.z_lo_m = 0.0;
  m.z_hi_m = std::isfinite(zfit) && zfit > 0 ? std::min(zmax, zfit) : zmax;
  fitting::MatchTarget t;
  t.k = fitting::paper::kFieldKSi;
  t.n = fitting::paper::kFieldN;
  fitting::MatchOptions o;
  o.z_lo_m = m.z_lo_m;
  o.z_hi_m = m.z_hi_m;
  o.diameter_m = m.diameter_m;
  o.top = 0;
  o.rule = fitting::MatchRule::eq6;
  const auto e6 = fitting::match(t, cands, o);
  o.rule = fitting::MatchRule::l2_log;
  const auto l2 = fitting::match(t, cands, o);
  m.considered = e6.considered;
  if (!e6.ok || e6.ranked.empty() || !l2.ok || l2.ranked.empty()) {
    m.message = e6.ok ? l2.message : e6.message;
    return;
  }
  m.eq6 = of[e6.ranked.front().index];
  m.l2 = of[l2.ranked.front().index];
  m.eq6_rel = e6.ranked.front().eq6_rel;
  m.l2_log_of_eq6 = e6.ranked.front().l2_log;
  m.l2_log = l2.ranked.front().l2_log;
  m.eq6_rel_of_l2 = l2.ranked.front().eq6_rel;
}

// A word for a POSIX shell: quoted when it holds blanks, quotes, $ or backslashes.
std::string shell_word(const std::string& s) {
  if (s.find_first_of(" \t'\"$\\") == std::string::npos) return s;
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

}  // namespace

const Curve& curve_of(const Inputs& in, std::int64_t job_id) { return in.curves.at(job_id); }

Result<Outcome> reproduce(const Request& a) {
  Inputs in;
  in.db_path = a.db;
  in.out_path = a.out;
  in.figures_dir = a.figures;
  in.paper_preset_name = a.preset;
  in.job_threads = a.job_threads;
  if (Status st = load(a, in)) return *st;
  // The one command that regenerates the document (the sweep named even when it was the only one).
  in.command = "soilsweep reproduce --db " + shell_word(a.db) + " --sweep " + shell_word(in.sweep) + " --out " +
               shell_word(a.out) + " --figures " + shell_word(a.figures);
  if (a.preset != "paper") in.command += " --paper-preset " + shell_word(a.preset);
  if (a.job_threads > 0) in.command += " --job-threads " + std::to_string(a.job_threads);
  if (a.zmax != 0.1) in.command += " --zmax " + shell_word(std::to_string(a.zmax));
  if (!a.fidelity_db.empty()) in.command += " --fidelity-db " + shell_word(a.fidelity_db);
  if (!a.paper_job.empty()) {
    in.command += " --paper-job " + shell_word(a.paper_job);
    auto job = load_paper_job(a.paper_job);
    if (!job) return job.error();
    in.paper_job = std::move(*job);
  }
  if (!a.fidelity_db.empty()) {
    auto study = load_fidelity_study(a.fidelity_db);
    if (!study) return study.error();
    in.study = std::move(*study);
  }
  try {
    in.paper_preset = spec::load_sim_spec(a.preset);
  } catch (const spec::SpecError& e) {
    return Error{std::string("--paper-preset: ") + e.what()};
  }
  plan_figures(in);
  field_match(in, a.zmax);
  in.claims = fitting::range_claims(in.results);
  for (auto& c : fitting::trend_claims(in.soils, in.z_ref_m)) in.claims.push_back(std::move(c));
  std::optional<fitting::GridSoil> sel;
  if (in.match.eq6) {
    sel = fitting::soil_nearest(in.soils, in.match.eq6->soil.value(GridAxis::friction),
                                in.match.eq6->soil.value(GridAxis::pull_off),
                                in.match.eq6->soil.value(GridAxis::precompression),
                                in.match.eq6->soil.value(GridAxis::diameter));
    if (sel) sel->k_si = in.match.eq6->soil.k_si, sel->n = in.match.eq6->soil.n;
  }
  for (auto& c : fitting::field_match_claims(in.soils, sel)) in.claims.push_back(std::move(c));
  Outcome out;
  if (a.no_figures) {
    in.figures_problem = "figures not made (--no-figures)";
  } else {
    std::error_code ec;
    fs::create_directories(a.figures, ec);
    if (ec) return Error{"--figures " + a.figures + ": cannot create: " + ec.message()};
    in.figures_made = write_figures(in);
    if (!in.figures_made) out.exit_code = 2;
  }
  const fs::path path(a.out);
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
  }
  std::ofstream o(a.out);
  if (!o) return Error{"--out " + a.out + ": cannot write"};
  o << render_report(in);
  o.close();
  if (!o) return Error{"--out " + a.out + ": write failed"};
  for (const auto& c : in.claims) {
    if (c.verdict == fitting::Verdict::agrees) ++out.agree;
    if (c.verdict == fitting::Verdict::differs) ++out.differ;
  }
  out.sweep = in.sweep;
  out.results = in.jobs.size();
  out.figures_made = in.figures_made;
  out.figures_problem = in.figures_problem;
  return out;
}

}  // namespace soilsweep::analysis::reproduce
