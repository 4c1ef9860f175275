#pragma once
// A soil-response database of planted curves, written as the scheduler stores a worker's results
// (export-soil's tests): each run is a SimSpec (plate diameter and seed set in it) and a law p(z) sampled
// on z = 0.5 .. 40 mm, its Bernstein fit stored as the worker stores it.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/proto/soilsweep.pb.h"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::test {

struct PlantedRun {
  v1::SimSpec spec;
  std::function<double(double)> p;  // pressure (Pa) at sinkage z (m)
  std::string key = "";             // the job key ("": spec::job_key of the spec)
};

// The tiny preset with the given plate diameter and seed.
inline v1::SimSpec tiny_spec(double diameter_m, std::uint64_t seed) {
  v1::SimSpec s = spec::load_sim_spec(SOILSWEEP_SOURCE_DIR "/presets/tiny.textproto");
  s.mutable_bevameter()->set_diameter_m(diameter_m);
  s.mutable_numerics()->set_seed(seed);
  return s;
}

// Bekker p = (kc / b + kphi) z^n with b the plate radius, times `factor`, and with a deterministic
// relative scatter of amplitude `noise` from point to point (phase: one pattern per run).
inline std::function<double(double)> bekker_law(double kc, double kphi, double n, double diameter_m, double factor = 1,
                                                double noise = 0, double phase = 0) {
  return [=](double z) {
    return factor * (kc / (diameter_m / 2) + kphi) * std::pow(z, n) * (1 + noise * std::sin(7919.0 * z + phase));
  };
}

// Writes the runs (one sweep, one job each) into the database at `path` (created when missing).
// Returns the job keys in the order of `runs`.
inline std::vector<std::string> store_planted_runs(const std::string& path, const std::vector<PlantedRun>& runs,
                                                   const std::string& sweep = "export-test") {
  auto d = db::Database::open(path);
  std::vector<db::NewJob> jobs;
  std::vector<std::string> keys;
  for (const auto& r : runs) {
    db::NewJob j;
    j.spec_text = spec::canonical_text(r.spec);
    j.job_key = r.key.empty() ? spec::job_key(r.spec, "synthetic") : r.key;
    j.static_friction = r.spec.material().static_friction();
    j.pull_off_force_n = r.spec.material().eepa().pull_off_force_n();
    j.precompression_m = r.spec.bed().precompression_m();
    j.diameter_m = r.spec.bevameter().diameter_m();
    j.seed = r.spec.numerics().seed();
    j.engine_version = "synthetic";
    jobs.push_back(j);
    keys.push_back(j.job_key);
  }
  db::submit_sweep(d, db::SweepRow{sweep, "", "", ""}, jobs, 1.0);
  db::Transaction tx(d);
  for (size_t i = 0; i < runs.size(); ++i) {
    auto job = db::find_job(d, keys[i]);
    v1::JobResult res;
    res.set_job_key(keys[i]);
    res.set_engine_version("synthetic");
    res.set_porosity(0.4 + 0.001 * static_cast<double>(i));
    std::vector<double> z, p;
    for (int k = 1; k <= 80; ++k) {
      auto* t = res.add_trace();
      t->set_t_s(0.01 * k);
      t->set_sinkage_m(0.0005 * k);
      t->set_pressure_pa(runs[i].p(0.0005 * k));
      t->set_force_n(t->pressure_pa() * M_PI * std::pow(job->diameter_m / 2, 2));
      z.push_back(t->sinkage_m());
      p.push_back(t->pressure_pa());
    }
    const fitting::PowerFit f = fitting::fit_bernstein(z, p);
    auto* fit = res.mutable_fit();
    fit->set_k_si(f.k);
    fit->set_n(f.n);
    fit->set_k_ci95_lo_si(f.k_lo);
    fit->set_k_ci95_hi_si(f.k_hi);
    fit->set_n_ci95_lo(f.n_lo);
    fit->set_n_ci95_hi(f.n_hi);
    fit->set_r2(f.r2);
    fit->set_points(f.points);
    job->state = db::JobState::Done;
    job->attempts = 1;
    job->lease_token = 1;
    db::write_job(d, *job);
    db::insert_result(d, job->id, 1, "synthetic", res, 2.0);
  }
  tx.commit();
  return keys;
}

}  // namespace soilsweep::test
