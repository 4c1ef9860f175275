// Axis expansion: cartesian product order, seeds, job keys, and errors for bad axes.
#include <gtest/gtest.h>

#include <set>

#include "soilsweep/scheduler/expand.hpp"
#include "soilsweep/spec/spec.hpp"
#include "../common/test_util.hpp"

namespace soilsweep {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const spec::SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(Expand, PaperSweepIs288JobsWithDistinctKeys) {
  v1::SweepSpec sweep;
  auto jobs = scheduler::expand_sweep_file(std::string(SOILSWEEP_SOURCE_DIR) + "/sweeps/paper.textproto", "test", &sweep);
  ASSERT_EQ(jobs.size(), 288u);
  EXPECT_EQ(scheduler::job_count(sweep), 288u);
  std::set<std::string> keys;
  for (const auto& j : jobs) keys.insert(j.job_key());
  EXPECT_EQ(keys.size(), 288u);
  // First axis slowest, last fastest.
  EXPECT_DOUBLE_EQ(jobs[0].spec().material().static_friction(), 0.2);
  EXPECT_DOUBLE_EQ(jobs[0].spec().bevameter().diameter_m(), 0.2);
  EXPECT_DOUBLE_EQ(jobs[1].spec().bevameter().diameter_m(), 0.4);
  EXPECT_DOUBLE_EQ(jobs[2].spec().bed().precompression_m(), 0.025);
  EXPECT_DOUBLE_EQ(jobs[287].spec().material().static_friction(), 0.8);
  EXPECT_DOUBLE_EQ(jobs[287].spec().material().eepa().pull_off_force_n(), -60);
  EXPECT_DOUBLE_EQ(jobs[287].spec().bed().precompression_m(), 0.2);
  EXPECT_EQ(jobs[287].axis_values(2), "0.2");
  // The rest of the spec is the paper preset.
  EXPECT_DOUBLE_EQ(jobs[100].spec().numerics().time_step_s(), 3.5e-5);
  EXPECT_EQ(jobs[100].sweep_name(), "paper");
}

TEST(Expand, SeedsMultiplyAndBaseOverridesMerge) {
  test::TempDir d;
  auto f = d.file("s.textproto",
                  "name: 's' base_preset: 'tiny' base { material { static_friction: 0.3 } }\n"
                  "axes { path: 'bevameter.diameter_m' values: ['0.05', '0.08'] }\n"
                  "seeds: [1, 2, 3]\n");
  auto jobs = scheduler::expand_sweep_file(f, "test");
  ASSERT_EQ(jobs.size(), 6u);
  EXPECT_EQ(jobs[0].spec().numerics().seed(), 1u);
  EXPECT_EQ(jobs[2].spec().numerics().seed(), 3u);
  EXPECT_DOUBLE_EQ(jobs[3].spec().bevameter().diameter_m(), 0.08);
  for (const auto& j : jobs) EXPECT_DOUBLE_EQ(j.spec().material().static_friction(), 0.3);
  EXPECT_NE(jobs[0].job_key(), jobs[1].job_key());
}

TEST(Expand, SameSpecSameKeyAcrossSweeps) {
  test::TempDir d;
  auto a = d.file("a.textproto", "name: 'a' base_preset: 'tiny' axes { path: 'material.static_friction' values: ['0.2','0.4'] }");
  auto b = d.file("b.textproto", "name: 'b' base_preset: 'tiny' axes { path: 'material.static_friction' values: ['0.40','0.6'] }");
  auto ja = scheduler::expand_sweep_file(a, "v");
  auto jb = scheduler::expand_sweep_file(b, "v");
  EXPECT_EQ(ja[1].job_key(), jb[0].job_key()) << "0.4 and 0.40 are the same spec";
  EXPECT_NE(ja[0].job_key(), jb[1].job_key());
}

TEST(Expand, UnknownAxisPathNamesIt) {
  test::TempDir d;
  auto f = d.file("s.textproto", "name: 's' base_preset: 'tiny' axes { path: 'material.static_fricton' values: ['0.2'] }");
  std::string e = error_of([&] { scheduler::expand_sweep_file(f, "v"); });
  EXPECT_NE(e.find(f + ": axes[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("'material.static_fricton'"), std::string::npos) << e;
}

TEST(Expand, BadAxisValueNamesFieldAndValue) {
  test::TempDir d;
  auto f = d.file("s.textproto", "name: 's' base_preset: 'tiny' axes { path: 'bevameter.diameter_m' values: ['0.05', 'wide'] }");
  std::string e = error_of([&] { scheduler::expand_sweep_file(f, "v"); });
  EXPECT_NE(e.find("'bevameter.diameter_m' = 'wide'"), std::string::npos) << e;
}

TEST(Expand, InvalidJobNamesJobAndField) {
  test::TempDir d;
  auto f = d.file("s.textproto", "name: 's' base_preset: 'tiny' axes { path: 'material.static_friction' values: ['0.2', '-0.5'] }");
  std::string e = error_of([&] { scheduler::expand_sweep_file(f, "v"); });
  EXPECT_NE(e.find("job 1 (material.static_friction=-0.5)"), std::string::npos) << e;
  EXPECT_NE(e.find("field 'material.static_friction'"), std::string::npos) << e;
}

TEST(Expand, MissingPresetAndMissingName) {
  test::TempDir d;
  std::string e = error_of([&] { scheduler::expand_sweep_file(d.file("s.textproto", "name: 's' base_preset: 'nope'"), "v"); });
  EXPECT_NE(e.find("field 'base_preset'"), std::string::npos) << e;
  e = error_of([&] { scheduler::expand_sweep_file(d.file("t.textproto", "base_preset: 'tiny'"), "v"); });
  EXPECT_NE(e.find("field 'name'"), std::string::npos) << e;
}

}  // namespace
}  // namespace soilsweep
