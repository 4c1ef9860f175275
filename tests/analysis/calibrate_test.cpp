// The calibration search (analysis/calibrate.hpp) on an analytic soil response: every "simulation"
// of a lattice point is the curve p = k z^n of a known smooth function of the axes (with a seeded
// scatter like the DEM's), so the soil that reproduces a target is known. Planted: the target is
// one lattice soil; the search must find it in a fraction of the lattice, name an axis the response
// does not depend on as not determined (and the others as determined), respect its budget, reuse
// stored results (a rerun after an interruption runs nothing twice), stop on the tolerance, and
// refuse bad input with one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/fitting/surrogate.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis::calibrate {
namespace {

struct Response {
  bool pull_off_matters = true;
  double noise = 0.0;  // sd of ln p, per job (seeded by the job key)
  static double axis(const v1::SimSpec& s, int a) {
    return a == 0 ? s.material().static_friction() : a == 1 ? s.material().eepa().pull_off_force_n() : s.bed().precompression_m();
  }
  void law(const v1::SimSpec& s, double& k, double& n) const {
    const double f = axis(s, 0), c = axis(s, 1), pc = axis(s, 2), d = s.bevameter().diameter_m();
    // The pull-off force also sets the plate-size effect: with two plates the data hold three
    // independent features (k, n, and the k ratio of the plates), so all three axes are determined.
    const double size_exp = pull_off_matters ? 0.3 + 0.01 * c : 0.3;
    k = 8e5 * std::exp(2.0 * (f - 0.5) + (pull_off_matters ? -0.012 * c : 0.0) + 40.0 * (pc - 0.01)) *
        std::pow(0.08 / d, size_exp);
    n = 0.7 + 0.4 * (f - 0.5) - 8.0 * (pc - 0.01);
  }
  v1::JobResult run(const RunRequest& j) const {
    double k = 0, n = 0;
    law(j.spec, k, n);
    v1::JobResult r;
    r.set_job_key(j.job_key);
    fitting::SplitMix64 rng(std::hash<std::string>{}(j.job_key));
    const double u1 = std::max(rng.uniform(), 1e-12), u2 = rng.uniform();
    const double g = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
    const double shift = std::exp(noise * g);
    for (int i = 1; i <= 40; ++i) {
      auto* t = r.add_trace();
      const double z = 0.03 * i / 40;
      t->set_sinkage_m(z);
      t->set_pressure_pa(k * shift * std::pow(z, n));
    }
    r.mutable_fit()->set_k_si(k * shift);
    r.mutable_fit()->set_n(n);
    return r;
  }
};

// Runs "simulations" of the analytic response; remembers what it ran (the store).
class AnalyticRuns final : public BatchRuns {
 public:
  explicit AnalyticRuns(Response r, int slots = 4) : resp_(r), slots_(slots) {}
  std::string engine_version() const override { return "analytic-1"; }
  int free_slots() override { return slots_; }
  Result<std::vector<JobOutcome>> stored(const std::vector<RunRequest>& jobs) override {
    std::vector<JobOutcome> out;
    for (const auto& j : jobs) {
      JobOutcome o;
      auto it = store_.find(j.job_key);
      if (it != store_.end()) {
        o.state = JobOutcome::State::Done;
        o.result = it->second;
        o.own = true;  // everything in this store was run by these calibrations
      }
      out.push_back(o);
    }
    return out;
  }
  Result<std::vector<std::vector<JobOutcome>>> run(const std::vector<PointRequest>& pts,
                                                   const std::function<void(int, int)>&) override {
    if (interrupt_after >= 0 && calls_ >= interrupt_after) return Error{"interrupted", 130};
    ++calls_;
    std::vector<std::vector<JobOutcome>> out;
    for (const auto& p : pts) {
      out.emplace_back();
      for (const auto& j : p.jobs) {
        JobOutcome o;
        o.state = JobOutcome::State::Done;
        auto it = store_.find(j.job_key);
        o.reused = it != store_.end();
        if (!o.reused) {
          ++computed;
          it = store_.emplace(j.job_key, resp_.run(j)).first;
        }
        o.result = it->second;
        out.back().push_back(o);
      }
    }
    return out;
  }
  int computed = 0;
  int interrupt_after = -1;

 private:
  Response resp_;
  int slots_;
  int calls_ = 0;
  std::map<std::string, v1::JobResult> store_;
};

v1::SweepSpec sweep_of(std::vector<std::string> f, std::vector<std::string> c, std::vector<std::string> pc) {
  v1::SweepSpec sw;
  sw.set_name("calib-test");
  *sw.mutable_base() = spec::load_sim_spec("tiny");
  auto add = [&](const char* path, const std::vector<std::string>& v) {
    auto* a = sw.add_axes();
    a->set_path(path);
    for (const auto& x : v) a->add_values(x);
  };
  add("material.static_friction", f);
  add("material.eepa.pull_off_force_n", c);
  add("bed.precompression_m", pc);
  add("bevameter.diameter_m", {"0.06", "0.08"});
  return sw;
}
std::vector<std::string> steps(double lo, double step, int n) {
  std::vector<std::string> v;
  for (int i = 0; i < n; ++i) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", lo + step * i);
    v.push_back(b);
  }
  return v;
}
Space fine_space() {
  auto s = make_space(sweep_of(steps(0.2, 0.05, 13), steps(-60, 10, 7), steps(0, 0.0025, 9)), "calib-test.textproto");
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return *s;
}

// The target: the analytic soil at (friction, pull-off, pre-compression) on both plates.
Target target_at(const Response& resp, double f, double c, double pc) {
  v1::SimSpec s = spec::load_sim_spec("tiny");
  s.mutable_material()->set_static_friction(f);
  s.mutable_material()->mutable_eepa()->set_pull_off_force_n(c);
  s.mutable_bed()->set_precompression_m(pc);
  Target t;
  t.kind = "law";
  t.source = "planted";
  for (double d : {0.06, 0.08}) {
    s.mutable_bevameter()->set_diameter_m(d);
    double k = 0, n = 0;
    resp.law(s, k, n);
    auto law = target_from_law(k, n, d, 0.03);
    EXPECT_TRUE(law.ok());
    t.plates.push_back(law->plates[0]);
  }
  return t;
}

TEST(Calibrate, FindsThePlantedSoilInAFractionOfTheLattice) {
  const Response resp{true, 0.0};
  const Space s = fine_space();
  ASSERT_EQ(s.lattice_size(), 13u * 7u * 9u);
  const Target t = target_at(resp, 0.55, -30, 0.0125);
  AnalyticRuns runs(resp);
  Options o;
  o.budget = 60;  // 30 soils x 2 plates: 3.7 % of the 1638 lattice jobs
  o.sim_noise = 1e-3;  // the analytic "simulator" has no seed scatter
  auto r = calibrate(s, t, runs, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_GE(r->best, 0);
  const auto& b = r->evaluations[static_cast<size_t>(r->best)];
  if (getenv("CALIB_DEBUG")) std::printf("%s\n", report_json(*r).c_str());
  EXPECT_NEAR(b.values[0], 0.55, 1e-9);
  EXPECT_NEAR(b.values[1], -30, 1e-9);
  EXPECT_NEAR(b.values[2], 0.0125, 1e-9);
  EXPECT_LT(b.misfit, 0.005);  // the planted soil itself (the rest is the curves' sampling)
  EXPECT_LE(r->runs_new, o.budget);
  EXPECT_EQ(runs.computed, r->runs_new);
  EXPECT_EQ(r->jobs_per_point, 2);
  // Every axis matters here: the data determine each of them.
  for (const auto& v : r->axes) EXPECT_TRUE(v.determined) << v.path << " " << v.lo << ".." << v.hi;
}

TEST(Calibrate, NamesTheAxisTheDataDoNotDetermine) {
  const Response resp{false, 0.0};  // the response does not depend on the pull-off force
  const Space s = fine_space();
  const Target t = target_at(resp, 0.45, -20, 0.01);
  AnalyticRuns runs(resp);
  Options o;
  o.budget = 60;
  o.sim_noise = 1e-3;  // the analytic "simulator" has no seed scatter
  auto r = calibrate(s, t, runs, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->axes.size(), 3u);
  EXPECT_TRUE(r->axes[0].determined) << r->axes[0].lo << ".." << r->axes[0].hi;
  EXPECT_FALSE(r->axes[1].determined) << r->axes[1].lo << ".." << r->axes[1].hi;
  EXPECT_TRUE(r->axes[2].determined) << r->axes[2].lo << ".." << r->axes[2].hi;
  EXPECT_LT(r->axes[1].sensitivity, 0.02);  // the surrogate learned that pull-off does nothing
  EXPECT_GT(r->axes[0].sensitivity, 0.05);
  EXPECT_NE(report_text(*r).find("material.eepa.pull_off_force_n: -60 .. 0  NOT DETERMINED"), std::string::npos)
      << report_text(*r);
}

TEST(Calibrate, StopsWhenTheImprovementIsBelowTheScatterAndRespectsTheBudget) {
  const Response resp{true, 0.0};
  const Space s = fine_space();
  Target t = target_at(resp, 0.5, -10, 0.015);
  {
    AnalyticRuns runs(resp);
    Options o;
    o.budget = 400;
    o.tolerance = 0.3;  // a very scattered measurement: little is worth running
    auto r = calibrate(s, t, runs, o);
    ASSERT_TRUE(r.ok());
    EXPECT_NE(r->stop_reason.find("below the tolerance"), std::string::npos) << r->stop_reason;
    EXPECT_LT(r->runs_new, 40);
  }
  {
    AnalyticRuns runs(resp);
    Options o;
    o.budget = 17;  // not a multiple of the 2 jobs per soil
    o.tolerance = 0;
    auto r = calibrate(s, t, runs, o);
    ASSERT_TRUE(r.ok());
    EXPECT_LE(r->runs_new, 17);
    EXPECT_GE(r->runs_new, 16);
    EXPECT_NE(r->stop_reason.find("budget"), std::string::npos) << r->stop_reason;
  }
}

TEST(Calibrate, ReusesStoredResultsAndResumesAfterAnInterruption) {
  const Response resp{true, 0.02};
  const Space s = fine_space();
  const Target t = target_at(resp, 0.6, -40, 0.005);
  Options o;
  o.budget = 40;
  AnalyticRuns whole(resp);
  auto full = calibrate(s, t, whole, o);
  ASSERT_TRUE(full.ok());

  AnalyticRuns runs(resp);
  runs.interrupt_after = 1;  // Ctrl-C during the first batch after the initial design
  auto cut = calibrate(s, t, runs, o);
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().code, 130);
  const int before = runs.computed;
  EXPECT_GT(before, 0);
  runs.interrupt_after = -1;
  auto again = calibrate(s, t, runs, o);  // the rerun: stored soils come from the catalogue
  ASSERT_TRUE(again.ok()) << again.error().message;
  // Everything the interrupted run stored is reused, nothing runs twice, and the budget holds over
  // both invocations together (the interrupted run's soils count against it).
  EXPECT_EQ(again->runs_reused, before);
  EXPECT_EQ(again->runs_reused_own, before);
  EXPECT_EQ(runs.computed, before + again->runs_new);
  EXPECT_LE(runs.computed, o.budget);
  for (const auto& e : again->evaluations) EXPECT_EQ(e.batch == 0, e.reused);
  const auto& b1 = full->evaluations[static_cast<size_t>(full->best)];
  const auto& b2 = again->evaluations[static_cast<size_t>(again->best)];
  EXPECT_LE(b2.misfit, b1.misfit + 0.05);
  // Run once more: the budget is spent by its own stored soils; nothing runs, the same answer.
  const int total = runs.computed;
  auto third = calibrate(s, t, runs, o);
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(runs.computed, total);
  EXPECT_EQ(third->evaluations[static_cast<size_t>(third->best)].values, b2.values);
}

TEST(Calibrate, IsDeterministic) {
  const Response resp{true, 0.05};
  const Space s = fine_space();
  const Target t = target_at(resp, 0.35, -50, 0.0175);
  Options o;
  o.budget = 30;
  AnalyticRuns a(resp), b(resp);
  auto ra = calibrate(s, t, a, o), rb = calibrate(s, t, b, o);
  ASSERT_TRUE(ra.ok() && rb.ok());
  ASSERT_EQ(ra->evaluations.size(), rb->evaluations.size());
  for (size_t i = 0; i < ra->evaluations.size(); ++i) {
    EXPECT_EQ(ra->evaluations[i].point, rb->evaluations[i].point);
    EXPECT_EQ(ra->evaluations[i].misfit, rb->evaluations[i].misfit);
  }
  EXPECT_EQ(report_json(*ra), report_json(*rb));
}

TEST(Calibrate, RefusesBadInputWithOneLineErrors) {
  auto one_line = [](const std::string& m) { return !m.empty() && m.find('\n') == std::string::npos; };
  // A value outside the spec's valid range names the file, the axis and the value.
  auto bad = make_space(sweep_of({"0.2", "-0.1"}, {"0", "-20"}, {"0", "0.01"}), "c.textproto");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("c.textproto"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("static_friction"), std::string::npos) << bad.error().message;
  EXPECT_TRUE(one_line(bad.error().message));
  auto word = make_space(sweep_of({"0.2", "high"}, {"0", "-20"}, {"0", "0.01"}), "c.textproto");
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.error().message.find("'high'"), std::string::npos) << word.error().message;
  auto single = make_space(sweep_of({"0.2"}, {"0", "-20"}, {"0", "0.01"}), "c.textproto");
  ASSERT_FALSE(single.ok());
  EXPECT_NE(single.error().message.find("two distinct values"), std::string::npos);
  // Bekker on one plate cannot separate kc from kphi.
  auto bk = target_from_bekker(5e4, 8e5, 0.8, {0.2}, 0.05);
  ASSERT_FALSE(bk.ok());
  EXPECT_NE(bk.error().message.find("--plates"), std::string::npos);
  EXPECT_TRUE(one_line(bk.error().message));
  // A negative kphi that makes the larger plate's modulus negative (Table 2's fine grain pit).
  auto neg = target_from_bekker(58125.4e3, -580375e3, 1.8, {0.2, 0.4}, 0.05);
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.error().message.find("plate 0.4"), std::string::npos) << neg.error().message;
  auto law = target_from_law(-5, 0.8, 0.2, 0.05);
  ASSERT_FALSE(law.ok());
  EXPECT_NE(law.error().message.find("--k"), std::string::npos);
  // A measured plate that is not in the file.
  auto m = target_from_measured(std::string(SOILSWEEP_SHARED_DIR) + "/data/bevameter-frankiezoo/lhs1.csv", {0.5});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("--plates 0.5"), std::string::npos) << m.error().message;
}

TEST(Calibrate, MeasuredTargetCarriesItsTrialScatter) {
  auto m = target_from_measured(std::string(SOILSWEEP_SHARED_DIR) + "/data/bevameter-frankiezoo/lhs1.csv", {});
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_GE(m->plates.size(), 2u);
  for (const auto& p : m->plates) {
    EXPECT_GT(p.scatter, 0.0);
    EXPECT_LT(p.scatter, 1.0);
    EXPECT_FALSE(p.z.empty());
  }
  EXPECT_GT(m->scatter, 0.0);
}

}  // namespace
}  // namespace soilsweep::analysis::calibrate
