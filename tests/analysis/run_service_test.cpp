// The analysis library through its own API: the extension runs go to the RunService the caller
// plugs in (the library writes no job state itself), a failed or submitted run is reported, a done
// one is scored, and errors come back as values naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../common/synth.hpp"
#include "db_helpers.hpp"
#include "../common/processes.hpp"
#include "soilsweep/analysis/diagnose.hpp"
#include "soilsweep/analysis/reproduce.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::diagnose_test {
namespace {

using test::TempDir;

// A database of simulated soils on the 0.08 m plate: the tiny preset at three frictions, each curve
// factor x the synthetic soil's population curve on 0..40 mm.
void write_db(const std::string& path, const Synth& s) {
  auto d = db::Database::open(path, {db::OpenMode::ReadWrite});
  const std::vector<double> factors{0.5, 1.0, 2.0};
  std::vector<db::NewJob> jobs;
  for (std::size_t i = 0; i < factors.size(); ++i) {
    v1::SimSpec sp = spec::load_sim_spec(SOILSWEEP_SOURCE_DIR "/presets/tiny.textproto");
    sp.mutable_material()->set_static_friction(0.2 + 0.2 * static_cast<double>(i));
    sp.mutable_bevameter()->set_diameter_m(0.08);
    db::NewJob j;
    j.spec_text = spec::canonical_text(sp);
    j.job_key = spec::job_key(sp, "synthetic");
    j.static_friction = sp.material().static_friction();
    j.diameter_m = 0.08;
    j.engine_version = "synthetic";
    jobs.push_back(j);
  }
  db::submit_sweep(d, {"grid", "test", "", ""}, jobs, 1.0);
  for (std::size_t i = 0; i < factors.size(); ++i)
    store_synthetic_result(d, jobs[i].job_key, [&](double z) { return factors[i] * s.population(z, 0.08); });
}

// Records what it is asked and answers with a fixed kind; a Done run returns the base curve x 0.9.
class FakeRuns final : public analysis::RunService {
 public:
  explicit FakeRuns(analysis::RunReply::Kind kind, const Synth& s) : kind_(kind), synth_(s) {}
  std::string engine_version() const override { return "fake-engine"; }
  analysis::Result<analysis::RunReply> run(db::Database&, const analysis::RunRequest& req) override {
    asked.push_back(req);
    analysis::RunReply rep;
    rep.kind = kind_;
    if (kind_ == analysis::RunReply::Kind::Failed) rep.message = req.effect + ": boom";
    if (kind_ == analysis::RunReply::Kind::Submitted) rep.message = "submitted " + req.sweep_name;
    if (kind_ == analysis::RunReply::Kind::Done) {
      rep.job = "fake-" + std::to_string(asked.size());
      for (int k = 1; k <= 80; ++k) {
        auto* t = rep.result.add_trace();
        t->set_sinkage_m(0.0005 * k);
        t->set_pressure_pa(0.9 * synth_.population(0.0005 * k, 0.08));
      }
      rep.result.mutable_fit()->set_k_si(1e6);
      rep.result.mutable_fit()->set_n(1.0);
    }
    return rep;
  }
  std::vector<analysis::RunRequest> asked;

 private:
  analysis::RunReply::Kind kind_;
  const Synth& synth_;
};

class AnalysisRuns : public ::testing::Test {
 protected:
  void SetUp() override {
    SynthOptions o;
    o.plant = Plant::seating_offset;
    o.diameters_m = {0.08};
    synth = make_synthetic(o, 11);
    csv = dir / "measured.csv";
    write_csv(synth, csv);
    db = dir / "soils.db";
    write_db(db, synth);
  }
  int diagnose_jobs() {
    auto d = db::Database::open(db, {db::OpenMode::ReadOnly});
    int n = 0;
    for (const auto& s : db::sweep_counts(d))
      if (s.name.rfind("diagnose-", 0) == 0) n += static_cast<int>(s.total);
    return n;
  }
  TempDir dir{"analysis-runs"};
  Synth synth;
  std::string csv, db;
};

TEST_F(AnalysisRuns, ExtensionRunsGoToTheServiceAndTheLibraryWritesNoJobState) {
  FakeRuns runs(analysis::RunReply::Kind::Failed, synth);
  auto res = analysis::diagnose({{csv}, db, "local"}, &runs);
  ASSERT_TRUE(res) << res.error().message;
  ASSERT_TRUE(res->diagnosis.effect("seating_offset").detected);
  // The loose-top extension of the best soil: a bed of two layers, the top one without pre-compression.
  bool loose_top = false;
  for (const auto& r : runs.asked) {
    EXPECT_EQ(r.job_key, spec::job_key(r.spec, "fake-engine"));
    EXPECT_EQ(r.sweep_name.rfind("diagnose-" + r.effect + "-", 0), 0u) << r.sweep_name;
    if (r.effect == "seating_offset") loose_top = r.spec.bed().layers_size() == 2;
  }
  EXPECT_TRUE(loose_top);
  EXPECT_EQ(res->gain.reason, "partly evaluated: a run failed");
  EXPECT_TRUE(res->gain.rows.empty());
  bool noted = false;
  for (const auto& n : res->gain.notes) noted |= n == "seating_offset: boom";
  EXPECT_TRUE(noted);
  EXPECT_EQ(diagnose_jobs(), 0);  // job state is the service's to write
}

TEST_F(AnalysisRuns, ADoneRunIsScoredAndASubmittedOneIsReportedAsPending) {
  FakeRuns done(analysis::RunReply::Kind::Done, synth);
  auto res = analysis::diagnose({{csv}, db, "local"}, &done);
  ASSERT_TRUE(res) << res.error().message;
  ASSERT_FALSE(res->gain.rows.empty());
  const auto& row = res->gain.rows.front();
  EXPECT_EQ(row.effect, "seating_offset");
  EXPECT_EQ(row.job, "fake-1");
  EXPECT_TRUE(std::isfinite(row.rmse_lnp_before));
  EXPECT_TRUE(std::isfinite(row.rmse_lnp_after));
  EXPECT_NE(row.rmse_lnp_before, row.rmse_lnp_after);

  FakeRuns later(analysis::RunReply::Kind::Submitted, synth);
  auto sub = analysis::diagnose({{csv}, db, "submit"}, &later);
  ASSERT_TRUE(sub) << sub.error().message;
  EXPECT_EQ(sub->gain.reason, "partly evaluated: submitted runs are not done yet");
  EXPECT_FALSE(later.asked.empty());
}

TEST_F(AnalysisRuns, ErrorsAreValuesNamingTheOption) {
  auto no_db = analysis::diagnose({{csv}, dir / "missing-dir/x.db", "none"}, nullptr);
  ASSERT_FALSE(no_db);
  EXPECT_EQ(no_db.error().message.rfind("--db ", 0), 0u) << no_db.error().message;
  auto no_runs = analysis::diagnose({{csv}, db, "local"}, nullptr);
  ASSERT_FALSE(no_runs);
  EXPECT_NE(no_runs.error().message.find("--extend local"), std::string::npos);
  analysis::reproduce::Request rq;
  rq.db = dir / "none.db";
  auto rep = analysis::reproduce::reproduce(rq);
  ASSERT_FALSE(rep);
  EXPECT_EQ(rep.error().code, 1);
  EXPECT_NE(rep.error().message.find("no such file"), std::string::npos) << rep.error().message;
}

}  // namespace
}  // namespace soilsweep::diagnose_test
