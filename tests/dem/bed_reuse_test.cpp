// Bed reuse (issue 8 item 4): World checkpoints restore bit for bit, and a bevameter run that starts
// from a settled or pre-compressed bed gives exactly the result of an independent run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <new>
#include <random>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"
#include "support.hpp"

namespace soilsweep::dem {
namespace {

using test::state_hash;

World make_empty(int threads) { return test::make_box(threads, 0.002); }
World make_bed(int threads) { return test::make_bed(threads, 0.002, false, 1200); }

TEST(Checkpoint, RestoredWorldContinuesBitForBit) {
  for (int threads : {1, 2}) {
    World a = make_bed(threads);
    std::string bytes;
    a.save_state(bytes);
    World b = make_empty(threads);
    b.load_state(bytes, "test");
    EXPECT_EQ(state_hash(a), state_hash(b));
    a.step(800);
    b.step(800);
    EXPECT_EQ(a.steps(), b.steps());
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(state_hash(a), state_hash(b)) << threads << " thread(s)";
    EXPECT_GT(a.stats().contacts, 10);  // the history of live contacts was carried over
  }
}

// Two equal states give equal files: nothing of what a World's memory held before it (struct padding)
// reaches the bytes. The same bed built twice, in memory filled with 0x00 and with 0xab first.
TEST(Checkpoint, EqualStatesGiveEqualBytes) {
  std::string bytes[2];
  for (int k = 0; k < 2; ++k) {
    void* mem = ::operator new(sizeof(World), std::align_val_t(alignof(World)));
    std::memset(mem, k == 0 ? 0x00 : 0xab, sizeof(World));
    World* w = new (mem) World(test::box_settings(1, 0.002));
    test::fill_box(*w);
    std::mt19937_64 rng(11);
    insert_random(*w, 0, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 60, {0, 0, 0}, {0.12, 0.12, 0.2}, rng);
    w->step(200);
    w->save_state(bytes[k]);
    w->~World();
    ::operator delete(mem, std::align_val_t(alignof(World)));
  }
  ASSERT_EQ(bytes[0].size(), bytes[1].size());
  const auto first = static_cast<std::size_t>(std::mismatch(bytes[0].begin(), bytes[0].end(), bytes[1].begin()).first - bytes[0].begin());
  EXPECT_EQ(first, bytes[0].size()) << "the files differ from byte " << first << " of " << bytes[0].size();
}

TEST(Checkpoint, DamagedOrMismatchedCheckpointIsRefusedWithAReason) {
  World a = make_bed(1);
  std::string bytes;
  a.save_state(bytes);
  auto error_of = [](World& w, const std::string& b) -> std::string {
    try {
      w.load_state(b, "bed.ckpt");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  {
    std::string bad = bytes;
    bad[bad.size() / 2] ^= 0x5a;
    World w = make_empty(1);
    EXPECT_NE(error_of(w, bad).find("bed.ckpt: checkpoint hash does not match"), std::string::npos);
  }
  {
    World w = make_empty(1);
    EXPECT_NE(error_of(w, bytes.substr(0, bytes.size() - 9)).find("truncated"), std::string::npos);
  }
  {
    World w = make_empty(1);
    EXPECT_NE(error_of(w, "not a checkpoint at all, but long enough").find("SSWCKPT2"), std::string::npos);
  }
  {
    World w = make_empty(2);  // another thread count: results would not be bit-identical
    EXPECT_NE(error_of(w, bytes).find("thread count"), std::string::npos);
  }
  {
    World w = make_empty(1);
    w.add_geometry(Geometry{});
    EXPECT_NE(error_of(w, bytes).find("geometries"), std::string::npos);
  }
}

class MemoryStore final : public BedStore {
 public:
  std::map<std::string, std::string> beds;
  int loads = 0, stores = 0, discards = 0;
  bool load(const std::string& key, std::string& bytes) override {
    auto it = beds.find(key);
    if (it == beds.end()) return false;
    ++loads;
    bytes = it->second;
    return true;
  }
  void store(const std::string& key, const std::string& bytes) override {
    ++stores;
    beds[key] = bytes;
  }
  void discard(const std::string& key) override {
    ++discards;
    beds.erase(key);
  }
};

v1::SimSpec tiny(double precompression_m, double diameter_m) {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
  v1::SimSpec s = spec::load_sim_spec("tiny");
  s.mutable_bed()->set_precompression_m(precompression_m);
  s.mutable_bevameter()->set_diameter_m(diameter_m);
  return s;
}

// A run of s, its beds held in store under the keys of keys_of (default: s's own).
Result run(const v1::SimSpec& s, MemoryStore* store, const v1::SimSpec* keys_of = nullptr) {
  const Config cfg = worker::to_dem_config(s);
  Control ctl;
  BedReuse reuse;
  if (store) {
    const spec::BedKeys k = spec::bed_keys(keys_of ? *keys_of : s, cfg.numerics.threads, engine_version());
    reuse.store = store;
    reuse.settled_key = k.settled;
    reuse.precompressed_key = k.precompressed;
    ctl.beds = &reuse;
  }
  return run_bevameter(cfg, ctl);
}

void expect_same_result(const Result& a, const Result& b) {
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    EXPECT_EQ(a.trace[i].force_n, b.trace[i].force_n) << "trace point " << i;
    EXPECT_EQ(a.trace[i].plate_z_m, b.trace[i].plate_z_m) << "trace point " << i;
    EXPECT_EQ(a.trace[i].sinkage_m, b.trace[i].sinkage_m) << "trace point " << i;
  }
  EXPECT_EQ(a.porosity, b.porosity);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.spheres, b.spheres);
  EXPECT_EQ(a.bed_mass_kg, b.bed_mass_kg);
  EXPECT_EQ(a.base_force_after_settle_n, b.base_force_after_settle_n);
  EXPECT_EQ(a.sphere_steps + a.sphere_steps_reused, b.sphere_steps + b.sphere_steps_reused);
  // the stage reports travel with the prepared bed (all but the wall-clock times)
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    EXPECT_EQ(a.stages[i].name, b.stages[i].name) << "stage " << i;
    EXPECT_EQ(a.stages[i].steps, b.stages[i].steps) << "stage " << i;
    EXPECT_EQ(a.stages[i].at_rest, b.stages[i].at_rest) << "stage " << i;
    EXPECT_EQ(a.stages[i].balance, b.stages[i].balance) << "stage " << i;
    EXPECT_EQ(a.stages[i].max_overlap_fraction, b.stages[i].max_overlap_fraction) << "stage " << i;
    EXPECT_EQ(a.stages[i].p99_overlap_fraction, b.stages[i].p99_overlap_fraction) << "stage " << i;
  }
}

TEST(BedReuse, RunsFromPreparedBedsEqualIndependentRuns) {
  const Result independent = run(tiny(0.02, 0.08), nullptr);
  EXPECT_EQ(independent.reused_bed, "none");
  EXPECT_EQ(independent.sphere_steps_reused, 0);

  MemoryStore store;
  const Result first = run(tiny(0.02, 0.06), &store);  // the other plate prepares both beds
  EXPECT_EQ(first.reused_bed, "none");
  EXPECT_EQ(store.beds.size(), 2u);

  const Result from_precompressed = run(tiny(0.02, 0.08), &store);
  EXPECT_EQ(from_precompressed.reused_bed, "precompressed");
  expect_same_result(independent, from_precompressed);
  EXPECT_LT(from_precompressed.sphere_steps, independent.sphere_steps);

  const Result from_settled = run(tiny(0.01, 0.08), &store);  // another pre-compression, same settled bed
  EXPECT_EQ(from_settled.reused_bed, "settled");
  EXPECT_EQ(store.beds.size(), 3u);
  expect_same_result(run(tiny(0.01, 0.08), nullptr), from_settled);

  // a damaged checkpoint is discarded, the bed is prepared again and stored again: same result
  const std::string pk = spec::bed_keys(tiny(0.02, 0.08), 1, engine_version()).precompressed;
  store.beds[pk][store.beds[pk].size() / 3] ^= 0x11;
  const Result after_damage = run(tiny(0.02, 0.08), &store);
  EXPECT_EQ(store.discards, 1);
  EXPECT_EQ(after_damage.reused_bed, "none");
  expect_same_result(independent, after_damage);
  EXPECT_EQ(store.beds.count(pk), 1u);

  // the plate stage may take its own (larger) step from the same bed: the bed is reused, the step
  // changes at first plate motion only, and fewer steps are needed for the same stroke
  v1::SimSpec fast = tiny(0.02, 0.08);
  fast.mutable_numerics()->set_penetration_rayleigh_fraction(0.15);  // validated (bench/README.md); 0.2 trips the 0.9 r guard on some orders
  const Result pen = run(fast, &store);
  EXPECT_EQ(pen.reused_bed, "precompressed");
  EXPECT_DOUBLE_EQ(pen.dt_s, 0.15 * spec::rayleigh_time_s(fast));
  EXPECT_LT(pen.steps, independent.steps);
  ASSERT_EQ(pen.trace.size(), independent.trace.size());

  // the pre-compression may take its own step too (numerics.precompression_rayleigh_fraction): from
  // the same settled bed, in fewer steps for the same stroke and rest; the stored pre-compressed bed
  // is back at the bed's step, so a second run starts from it and equals an independent run bit for bit
  v1::SimSpec pre = tiny(0.02, 0.08);
  pre.mutable_numerics()->set_precompression_rayleigh_fraction(0.15);  // tiny's bed: 0.1
  const std::size_t held = store.beds.size();
  const Result pre1 = run(pre, &store);
  EXPECT_EQ(pre1.reused_bed, "settled");
  EXPECT_EQ(store.beds.size(), held + 1);
  EXPECT_DOUBLE_EQ(pre1.dt_s, independent.dt_s);  // the plate stage keeps the bed's step
  const auto stage_steps = [](const Result& r, const std::string& name) {
    for (const auto& st : r.stages)
      if (st.name == name) return st.steps;
    return std::int64_t{-1};
  };
  const std::int64_t c0 = stage_steps(independent, "compress"), c1 = stage_steps(pre1, "compress");
  ASSERT_GT(c0, 0);
  // the plate's stroke and withdrawal take about the same time at the larger step (0.15 / 0.1 of the Rayleigh time)
  EXPECT_NEAR(static_cast<double>(c1), static_cast<double>(c0) * 0.10 / 0.15, 0.05 * static_cast<double>(c0));
  const Result pre2 = run(pre, &store);
  EXPECT_EQ(pre2.reused_bed, "precompressed");
  expect_same_result(run(pre, nullptr), pre2);
}

// numerics.penetration_precision = MIXED: the bed is prepared in double and held under the double
// keys (the library serves both), and the plate stage switches to mixed precision; that switch goes on
// bit for bit as the double bed restored into a mixed world (paper_job --plate-precision's A/B), whether
// the bed was prepared in the run or taken from the store, and it is not the double run's trajectory.
TEST(BedReuse, PlateStageInMixedPrecisionFromTheDoubleBeds) {
  const v1::SimSpec dbl = tiny(0.02, 0.08);
  v1::SimSpec pp = dbl;
  pp.mutable_numerics()->set_penetration_precision(v1::MIXED);
  EXPECT_EQ(worker::to_dem_config(pp).numerics.penetration_precision, Precision::Mixed);
  EXPECT_EQ(worker::to_dem_config(pp).numerics.precision, Precision::Double);
  const auto k = [](const v1::SimSpec& s) { return spec::bed_keys(s, 1, "e"); };
  EXPECT_EQ(k(pp).settled, k(dbl).settled);
  EXPECT_EQ(k(pp).precompressed, k(dbl).precompressed);
  EXPECT_NE(spec::job_key(pp, "e"), spec::job_key(dbl, "e"));  // its results are its own

  MemoryStore store;
  const Result prepared = run(pp, &store);  // prepares the beds in double, then the plate stage in mixed
  EXPECT_EQ(prepared.reused_bed, "none");
  EXPECT_EQ(store.beds.size(), 2u);
  const Result as_double = run(dbl, &store);  // the same beds serve the double job
  EXPECT_EQ(as_double.reused_bed, "precompressed");
  EXPECT_EQ(store.beds.size(), 2u);
  expect_same_result(as_double, run(dbl, nullptr));
  const Result reused = run(pp, &store);
  EXPECT_EQ(reused.reused_bed, "precompressed");
  expect_same_result(prepared, reused);
  // a world made in mixed precision that restores the double bed: the same trajectory
  v1::SimSpec mixed = dbl;
  mixed.mutable_numerics()->set_precision(v1::MIXED);
  const Result restored_mixed = run(mixed, &store, &dbl);
  EXPECT_EQ(restored_mixed.reused_bed, "precompressed");
  expect_same_result(reused, restored_mixed);
  // and not the double one
  ASSERT_EQ(reused.trace.size(), as_double.trace.size());
  int differ = 0;
  for (std::size_t i = 0; i < reused.trace.size(); ++i) differ += reused.trace[i].force_n != as_double.trace[i].force_n;
  EXPECT_GT(differ, static_cast<int>(reused.trace.size()) / 2);
}

TEST(BedReuse, KeysSeparateWhatTheBedDependsOn) {
  const auto k = [](const v1::SimSpec& s, int threads = 1) { return spec::bed_keys(s, threads, "e"); };
  const v1::SimSpec a = tiny(0.02, 0.08);
  // the plate does not enter the bed; the pre-compression enters only the pre-compressed bed
  EXPECT_EQ(k(a).settled, k(tiny(0.02, 0.06)).settled);
  EXPECT_EQ(k(a).precompressed, k(tiny(0.02, 0.06)).precompressed);
  EXPECT_EQ(k(a).settled, k(tiny(0.01, 0.08)).settled);
  EXPECT_NE(k(a).precompressed, k(tiny(0.01, 0.08)).precompressed);
  EXPECT_TRUE(k(tiny(0, 0.08)).precompressed.empty());
  v1::SimSpec pen = a;  // the plate stage's own step does not change the bed
  pen.mutable_numerics()->set_penetration_rayleigh_fraction(0.2);
  EXPECT_EQ(k(a).precompressed, k(pen).precompressed);
  v1::SimSpec pre = a;  // the pre-compression's own step changes the pre-compressed bed, not the settled one
  pre.mutable_numerics()->set_precompression_rayleigh_fraction(0.1);
  EXPECT_EQ(k(a).settled, k(pre).settled);
  EXPECT_NE(k(a).precompressed, k(pre).precompressed);
  // material, seed, engine and (for numerics.threads = 0) the worker's threads all enter
  v1::SimSpec b = a;
  b.mutable_material()->set_static_friction(0.2);
  EXPECT_NE(k(a).settled, k(b).settled);
  b = a;
  b.mutable_numerics()->set_seed(2);
  EXPECT_NE(k(a).settled, k(b).settled);
  EXPECT_NE(k(a).settled, spec::bed_keys(a, 1, "other engine").settled);
  b = a;
  b.mutable_numerics()->set_threads(0);
  EXPECT_NE(k(b, 1).settled, k(b, 2).settled);
  EXPECT_EQ(k(b, 1).settled, k(a).settled);  // tiny says threads: 1
}

// The rebound after pre-compression is now covered by tests/dem/procedure_test.cpp (every stage ends at rest).

}  // namespace
}  // namespace soilsweep::dem
