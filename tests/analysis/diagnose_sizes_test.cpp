// particle_scale and container_effect against a database (issue 7): a real SQLite database written
// through db/ holds simulated soils that differ only in sphere radius (or only in box side), with a
// planted dependence of the curve on that size; `soilsweep diagnose --db` must evaluate the effect,
// detect the planted size dependence, and stay quiet on a converged series. The synthetic curves are
// data with a known truth, like the measured-data generator (synth.hpp); the DEM is not run here.
#include <gtest/gtest.h>

#include <google/protobuf/text_format.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "../common/processes.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/spec/spec.hpp"
#include "db_helpers.hpp"
#include "../common/synth.hpp"

namespace soilsweep::diagnose_test {
namespace {

namespace dg = fitting::diagnose;
using test::Ran;
using test::TempDir;

// ---- the rule itself -----------------------------------------------------------------------------

dg::SizeSeries series(const std::vector<double>& sizes, const std::vector<double>& lnp, bool best) {
  dg::SizeSeries s;
  s.label = "test";
  s.plate_diameter_m = 0.08;
  s.contains_best_match = best;
  for (size_t i = 0; i < sizes.size(); ++i) s.points.push_back({std::to_string(i), sizes[i], 0.08 / (2 * sizes[i]), lnp[i], 0.1 * i});
  return s;
}

TEST(SizeRule, DetectsAGrainSizeDependenceLargerThanTheMeasuredResolution) {
  dg::SizeContext ctx{0.01, 0.2, 10, 3, {0.005, 0.0075, 0.01}};  // resolution 1.96 x 0.2 / sqrt(10) = 0.124
  const dg::Effect e = dg::size_effect("particle_scale", {series({0.01, 0.0075, 0.005}, {10.0, 10.3, 10.6}, true)}, ctx);
  EXPECT_TRUE(e.evaluable);
  EXPECT_TRUE(e.detected);
  ASSERT_FALSE(e.parameters.empty());
  EXPECT_EQ(e.parameters[0].name, "grain_size_exponent");
  EXPECT_LT(e.parameters[0].value, 0) << "finer grains are stiffer here";
  EXPECT_NEAR(e.parameters[2].value, 0.3, 1e-12);  // ln p change of the two finest
}

TEST(SizeRule, QuietOnAConvergedSeriesAndNotEvaluableWithoutOne) {
  dg::SizeContext ctx{0.01, 0.2, 10, 3, {0.005, 0.0075, 0.01}};
  // The coarsest grain differs, the two finest agree within 0.05 < 0.124: converged.
  const dg::Effect q = dg::size_effect("particle_scale", {series({0.01, 0.0075, 0.005}, {10.0, 10.55, 10.6}, true)}, ctx);
  EXPECT_TRUE(q.evaluable);
  EXPECT_FALSE(q.detected);
  const dg::Effect n = dg::size_effect("container_effect", {}, ctx);
  EXPECT_FALSE(n.evaluable);
  EXPECT_FALSE(n.detected);
}

// Over 20 seeds each (the 200-seed rates are diagnose_study's: 0.985-0.99 detected, 0.015-0.025
// false positives): three seeds per simulated soil with a seed scatter of 0.1 in ln p, a measurement
// of 16 trials scattering by 0.3. The rule is a 95 % test, so a converged series (no change) may be
// reported in up to 5 % of draws: at most 2 of 20 here; a planted change of 0.4-0.8 in ln p between
// the two most converged sizes must be found in at least 18. With one seed per soil the simulated
// scatter is unknown and the evidence says so.
TEST(SizeRule, RatesOverSeedsWithReplicateScatter) {
  for (const bool grain : {true, false}) {
    const std::string id = grain ? "particle_scale" : "container_effect";
    SCOPED_TRACE(id);
    int found = 0, false_pos = 0;
    for (int s = 0; s < 20; ++s) {
      const double change = 0.4 + 0.4 * (s % 5) / 4.0;
      const auto planted = make_size_series(grain, s % 2 ? change : -change, 0.1, 3, 0.3, 16, 500 + s);
      found += dg::size_effect(id, {planted.series}, planted.ctx).detected;
      const auto quiet = make_size_series(grain, 0.0, 0.1, 3, 0.3, 16, 700 + s);
      false_pos += dg::size_effect(id, {quiet.series}, quiet.ctx).detected;
    }
    EXPECT_GE(found, 18);
    EXPECT_LE(false_pos, 2);
  }
  const auto one = make_size_series(true, 0.0, 0.1, 1, 0.3, 16, 1);
  const dg::Effect e = dg::size_effect("particle_scale", {one.series}, one.ctx);
  bool unknown = false;
  for (const auto& ev : e.evidence)
    if (ev.key == "simulated_scatter") unknown = std::get<std::string>(ev.value).rfind("unknown", 0) == 0;
  EXPECT_TRUE(unknown);
}

// ---- through the command, on a real database ----------------------------------------------------

struct Soil {
  double radius_m, box_m, factor;  // the curve is factor x the synthetic soil's population curve
};

// Writes one finished job per soil, its spec the tiny preset with the soil's sizes, its curve
// factor x population(z, 0.08 m) on 0..40 mm.
void write_db(const std::string& path, const std::vector<Soil>& soils, const Synth& s) {
  auto d = db::Database::open(path, {db::OpenMode::ReadWrite});
  std::vector<db::NewJob> jobs;
  for (const auto& so : soils) {
    v1::SimSpec sp = spec::load_sim_spec(SOILSWEEP_SOURCE_DIR "/presets/tiny.textproto");
    sp.mutable_particle()->set_sphere_radius_m(so.radius_m);
    sp.mutable_particle()->set_sphere_spacing_m(so.radius_m);
    sp.mutable_bed()->set_box_length_x_m(so.box_m);
    sp.mutable_bed()->set_box_length_y_m(so.box_m);
    db::NewJob j;
    j.spec_text = spec::canonical_text(sp);
    j.job_key = spec::job_key(sp, "synthetic");
    j.static_friction = sp.material().static_friction();
    j.pull_off_force_n = sp.material().eepa().pull_off_force_n();
    j.precompression_m = sp.bed().precompression_m();
    j.diameter_m = sp.bevameter().diameter_m();
    j.engine_version = "synthetic";
    jobs.push_back(j);
  }
  db::submit_sweep(d, {"sizes", "test", "", ""}, jobs, 1.0);
  for (size_t i = 0; i < soils.size(); ++i)
    store_synthetic_result(d, jobs[i].job_key, [&](double z) { return soils[i].factor * s.population(z, 0.08); });
}

// The entry of effect `id` in diagnose's JSON (an empty object when there is none).
Json effect_block(const Json& diagnosis, const std::string& id) {
  const Json* e = test::effect_of(diagnosis, id);
  return e ? *e : Json::object();
}

class SizeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    SynthOptions o;
    o.diameters_m = {0.08};
    synth = make_synthetic(o, 7);
    csv = dir / "measured.csv";
    write_csv(synth, csv);
  }
  Json diagnose(const std::vector<Soil>& soils, const std::string& name) {
    const std::string db = dir / name;
    write_db(db, soils, synth);
    const Ran r = test::run_soilsweep({"diagnose", csv, "--db", db, "--json"}, dir.path().string(), 60);
    EXPECT_EQ(r.status, 0) << r.err;
    const Json j = test::parse_json(r.out);
    EXPECT_FALSE(j.is_discarded()) << r.out;
    return j;
  }
  TempDir dir{"diag-sizes"};
  Synth synth;
  std::string csv;
};

TEST_F(SizeCli, PlantedGrainSizeDependenceIsDetectedAndTheBoxIsNotEvaluable) {
  // p ~ r: halving the grain lowers the curve by ln 2 at every depth (a planted, unconverged trend).
  const Json j = diagnose({{0.01, 0.2, 1.0}, {0.0075, 0.2, 0.75}, {0.005, 0.2, 0.5}}, "grain.db");
  const Json ps = effect_block(j, "particle_scale"), ce = effect_block(j, "container_effect");
  EXPECT_EQ(ps.value("evaluable", Json()), true) << ps;
  EXPECT_EQ(ps.value("detected", Json()), true) << ps;
  const Json params = ps.value("parameters", Json::object());
  const Json exponent = params.value("grain_size_exponent", Json::object()).value("value", Json());
  ASSERT_TRUE(exponent.is_number()) << ps;
  EXPECT_NEAR(exponent.get<double>(), 1.0, 1e-6);  // d ln p / d ln r of the planted p ~ r
  EXPECT_EQ(params.value("plate_to_grain_ratio_finest", Json::object()).value("value", Json()), 8) << ps;
  EXPECT_EQ(ce.value("evaluable", Json()), false) << ce;
  EXPECT_NE(ce.value("evidence", Json::object()).value("status", "").find("no box-size series"), std::string::npos) << ce;
}

TEST_F(SizeCli, ConvergedGrainSeriesIsQuietAndABoxTrendIsFound) {
  // Grain sizes 0.0075 and 0.005 agree (the coarsest 0.01 differs): converged. Boxes: p ~ 1/L.
  const Json j = diagnose({{0.01, 0.2, 1.3}, {0.0075, 0.2, 1.0}, {0.005, 0.2, 1.0},
                                  {0.0075, 0.3, 0.667}, {0.0075, 0.4, 0.5}},
                                 "conv.db");
  const Json ps = effect_block(j, "particle_scale"), ce = effect_block(j, "container_effect");
  EXPECT_EQ(ps.value("evaluable", Json()), true) << ps;
  EXPECT_EQ(ps.value("detected", Json()), false) << ps;
  EXPECT_EQ(ce.value("evaluable", Json()), true) << ce;
  EXPECT_EQ(ce.value("detected", Json()), true) << ce;
}

// --extend local on size trends: the next step of each convergence study runs through the DEM. The
// database's soils are synthetic (their curves are factor x the measured soil's, as above); the
// extensions are real `tiny` runs: the best match's soil (r 0.015 m, box 0.2 m) with grains 2/3 of
// the finest simulated (0.01 m) and in a box 1.5 x the largest simulated (0.3 m). Checked: both rows,
// their stored specs, and a convergence note each; the physical gain is not (the database is not DEM).
TEST_F(SizeCli, SizeTrendsAreExtendedByTheNextConvergenceStep) {
  const std::string db = dir / "extend.db";
  write_db(db, {{0.02, 0.2, 1.4}, {0.015, 0.2, 1.0}, {0.015, 0.14, 1.5}}, synth);
  const Ran r = test::run_soilsweep({"diagnose", csv, "--db", db, "--json", "--extend", "local"}, dir.path().string(), 300);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = test::parse_json(r.out);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  ASSERT_EQ(effect_block(j, "particle_scale").value("detected", Json()), true) << j;
  ASSERT_EQ(effect_block(j, "container_effect").value("detected", Json()), true) << j;
  for (const char* id : {"particle_scale", "container_effect"}) {
    SCOPED_TRACE(id);
    const Json row = gain_row(j, id);
    ASSERT_FALSE(row.is_null()) << j;
    ASSERT_TRUE(non_negative_number(row, "rmse_ln_p_after")) << row;
    std::string text;
    const auto spec = stored_spec(db, row, &text);
    ASSERT_TRUE(spec.has_value()) << row;
    const v1::SimSpec& sp = *spec;
    const std::string& spec_text = text;
    if (std::string(id) == "particle_scale") {
      EXPECT_NEAR(sp.particle().sphere_radius_m(), 0.01, 1e-12) << spec_text;
      EXPECT_NEAR(sp.particle().sphere_spacing_m(), 0.01, 1e-12) << spec_text;
      EXPECT_NEAR(sp.bed().box_length_x_m(), 0.2, 1e-12) << spec_text;
    } else {
      EXPECT_NEAR(sp.particle().sphere_radius_m(), 0.015, 1e-12) << spec_text;
      EXPECT_NEAR(sp.bed().box_length_x_m(), 0.3, 1e-12) << spec_text;
      EXPECT_NEAR(sp.bed().box_length_y_m(), 0.3, 1e-12) << spec_text;
    }
    EXPECT_TRUE(has_note(j, std::string(id) + " convergence: ln p at z_ref")) << j;
    std::fprintf(stderr, "[sizes] %s\n", row.dump().c_str());
  }
  std::fprintf(stderr, "[sizes] notes: %s\n", notes_of(j).c_str());
}

// `soilsweep diagnose` with `--extend local` on a seeded synthetic data set with `plant`, against a
// database of one synthetic soil (r 0.01 m, box 0.2 m); returns the JSON and the effect's gain row.
struct Extended {
  Json json, row;
  std::string db;
};
Extended extend_planted(const TempDir& dir, Plant plant, std::uint64_t seed) {
  Extended e;
  SynthOptions o;
  o.plant = plant;
  const Synth syn = make_synthetic(o, seed);
  const std::string csv = dir / "measured.csv";
  write_csv(syn, csv);
  e.db = dir / "soils.db";
  write_db(e.db, {{0.01, 0.2, 1.0}}, syn);
  const Ran r = test::run_soilsweep({"diagnose", csv, "--db", e.db, "--json", "--extend", "local"}, dir.path().string(), 300);
  EXPECT_EQ(r.status, 0) << r.err;
  e.json = test::parse_json(r.out);
  EXPECT_FALSE(e.json.is_discarded()) << r.out;
  EXPECT_EQ(effect_block(e.json, plant_name(plant)).value("detected", Json()), true) << r.out;
  e.row = gain_row(e.json, plant_name(plant));
  return e;
}

// --extend local on a measured plate-size effect (the seeded Reece-type size effect on plates 0.04,
// 0.08, 0.16 m): the database holds one synthetic soil at 0.08 m, so the base soil is run through
// the DEM at the two other measured plates. Checked: the row (RMSE over all measured plates,
// finite), the stored runs at 0.04 and 0.16 m, and the note comparing the simulated size exponent
// with the measured one.
TEST(SizeCliPlates, PlateSizeEffectRunsTheBaseSoilAtEveryMeasuredPlate) {
  TempDir dir{"diag-plates"};
  const Extended x = extend_planted(dir, Plant::plate_size_effect, 3);
  const Json &j = x.json, &row = x.row;
  const std::string& db = x.db;
  ASSERT_FALSE(row.is_null()) << j;
  EXPECT_TRUE(non_negative_number(row, "rmse_ln_p_before")) << row;
  EXPECT_TRUE(non_negative_number(row, "rmse_ln_p_after")) << row;
  EXPECT_TRUE(has_note(j, "plate_size_effect: simulated size exponent")) << j;
  auto d = db::Database::open(db);
  for (const double dp : {0.04, 0.16}) {
    bool found = false;
    for (const auto& v : db::query_results(d))
      if (std::abs(v.diameter_m - dp) < 1e-9) found = true;
    EXPECT_TRUE(found) << "no stored run at plate " << dp;
  }
  std::fprintf(stderr, "[plates] %s\n[plates] notes: %s\n", row.dump().c_str(), notes_of(j).c_str());
}

// --extend local on measured unload-reload cycles (the seeded Wong cycles): the base soil (one
// synthetic database soil) is run through the DEM with unload cycles at the measured unload depths,
// and the simulated branches' k0 and Au are set against the measured ones. Checked: the stored job's
// procedure (cycles at the measured 30 / 55 / 80 % of the travel, inside the simulated stroke), the
// row, and the note (mechanics: the database soil is synthetic, so the comparison is not physics).
TEST(SizeCliPlates, UnloadReloadRunsTheMeasuredCyclesThroughTheDem) {
  TempDir dir{"diag-unload"};
  const Extended x = extend_planted(dir, Plant::unload_reload, 4);
  const Json &j = x.json, &row = x.row;
  ASSERT_FALSE(row.is_null()) << j;
  std::string spec_text;
  const auto spec = stored_spec(x.db, row, &spec_text);
  ASSERT_TRUE(spec.has_value()) << row;
  const v1::SimSpec& sp = *spec;
  // The cycles are the measured ones: the planted unload starts (30 / 55 / 80 % of 40 mm, as
  // recorded), in order, those inside the simulated stroke. 0.4 mm: one sinkage step of the
  // generator (40 mm / 120 points = 0.33 mm) plus 3 sd of its sensor noise (0.03 mm); the depths
  // are cluster means over 18 trials, so a wrong cycle (next one 10 mm away) cannot pass.
  const Synth planted = make_synthetic(SynthOptions{Plant::unload_reload}, 4);
  ASSERT_EQ(planted.unload_at_m.size(), 3u);
  ASSERT_GE(sp.bevameter().unload_at_sinkage_m_size(), 2) << spec_text;
  ASSERT_LE(sp.bevameter().unload_at_sinkage_m_size(), 3) << spec_text;
  for (int i = 0; i < sp.bevameter().unload_at_sinkage_m_size(); ++i)
    EXPECT_NEAR(sp.bevameter().unload_at_sinkage_m(i), planted.unload_at_m[static_cast<size_t>(i)], 4e-4)
        << "cycle " << i << "\n" << spec_text;
  EXPECT_TRUE(has_note(j, "unload_reload: simulated k0")) << j;
  std::fprintf(stderr, "[unload] %s\n[unload] notes: %s\n", row.dump().c_str(), notes_of(j).c_str());
}

}  // namespace
}  // namespace soilsweep::diagnose_test
