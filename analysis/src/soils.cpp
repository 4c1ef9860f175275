// The one loader of stored runs and the one replicate rule (soils.hpp).
#include "soilsweep/analysis/soils.hpp"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

Result<db::Database> open_db(const std::string& option, const std::string& path, db::OpenMode mode) {
  try {
    return db::Database::open(path, {mode});
  } catch (const db::Error& e) {
    return Error{option + " " + path + ": " + e.what()};
  }
}

std::vector<StoredRun> load_runs(db::Database& d, const db::ResultFilter& f, const LoadOptions& o) {
  std::vector<StoredRun> out;
  for (const auto& r : db::query_results(d, f)) {
    if (o.fitted_only && !r.fit_ok) continue;  // db decided it when the result was stored
    if (!o.job_ids.empty() && std::find(o.job_ids.begin(), o.job_ids.end(), r.job_id) == o.job_ids.end()) continue;
    // Extended models run by diagnose are not database soils: matching them would make the next
    // run's base soil the previous run's extension (and its gain a different comparison).
    if (o.skip_diagnose_extensions && db::job_origin(d, r.job_id).sweep_name.rfind("diagnose-", 0) == 0) continue;
    StoredRun s;
    s.row = r;
    if (auto row = db::find_job(d, r.job_id)) {
      s.job = std::move(*row);
      s.has_spec = google::protobuf::TextFormat::ParseFromString(s.job.spec_text, &s.spec);
    }
    if (o.with_result) s.result = db::stored_result(d, r.job_id);
    if (o.with_curve) s.trace = db::curve(d, r.job_id);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<double> sinkages(const std::vector<v1::TracePoint>& trace) {
  std::vector<double> v;
  v.reserve(trace.size());
  for (const auto& t : trace) v.push_back(t.sinkage_m());
  return v;
}

std::vector<double> pressures(const std::vector<v1::TracePoint>& trace) {
  std::vector<double> v;
  v.reserve(trace.size());
  for (const auto& t : trace) v.push_back(t.pressure_pa());
  return v;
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

std::vector<std::vector<std::size_t>> replicate_groups(const std::vector<std::string>& keys) {
  std::vector<std::vector<std::size_t>> out;
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto [it, fresh] = at.emplace(keys[i], out.size());
    if (fresh) out.emplace_back();
    out[it->second].push_back(i);
  }
  return out;
}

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
  LoadOptions lo;
  lo.skip_diagnose_extensions = true;
  const std::vector<StoredRun> runs = load_runs(d, {}, lo);
  std::vector<SimSoil> jobs;
  for (const auto& run : runs) {
    const auto& r = run.row;
    SimSoil s;
    s.job = r.job_id;
    char buf[160];
    std::snprintf(buf, sizeof buf, "friction %.3g, pull-off %.3g N, pre-compression %.3g m, D %.3g m",
                  r.static_friction, r.pull_off_force_n, r.precompression_m, r.diameter_m);
    s.label = buf;
    s.diameter_m = r.diameter_m;
    s.k = r.k_si;
    s.n = r.n;
    s.z = sinkages(run.trace);
    s.p = pressures(run.trace);
    s.has_spec = run.has_spec;
    if (s.has_spec) {  // the grain size is a database axis too (finer-particle extensions, layered beds)
      s.spec = run.spec;
      std::snprintf(buf, sizeof buf, ", grains r %.3g m", s.spec.particle().sphere_radius_m());
      s.label += buf;
    }
    jobs.push_back(std::move(s));
  }
  // Replicates become one soil, in the query's order of their first result; within a soil, by job id.
  std::vector<std::string> keys;
  for (const auto& j : jobs) keys.push_back(j.has_spec ? soil_key(j.spec) : "job " + std::to_string(j.job));
  std::vector<SimSoil> out;
  for (auto idx : replicate_groups(keys)) {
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

}  // namespace soilsweep::analysis
