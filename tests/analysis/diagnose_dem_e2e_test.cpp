// The DEM end to end (issue 7): "measured" curves come from a two-layer `tiny` bed run through the
// real `soilsweep run` (a soft cohesionless top layer over the preset's cohesive bed with extra
// pre-compression, 16 seeds on each of two plates), the database holds homogeneous `tiny` beds built by
// the real service (`soilsweep sweep --workers 2 --db`, 3 seeds each), and `soilsweep diagnose --db
// --extend local|submit` must find `layered_bed`, run the two-layer extension through the DEM and show
// the gain on the matched and on the held-out plate. The test passes only the curves: the layers, their
// thickness and their materials never reach the analysis.
#include <gtest/gtest.h>

#include <google/protobuf/text_format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>

#include "../common/cluster.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "db_helpers.hpp"
#include "../common/synth.hpp"

namespace soilsweep::diagnose_test {
namespace {

namespace fs = std::filesystem;
using test::Process;
using test::Ran;
using test::run_soilsweep;
using test::TempDir;

// What the tests share: the measured files and the homogeneous database (built once).
struct World {
  TempDir dir{"diag-e2e"};
  std::vector<std::string> measured;  // one CSV per plate
  std::string db;                     // the homogeneous database (tests copy it)
  std::string setup_error;
};
World* g_world = nullptr;

const std::vector<double> kPlates = {0.06, 0.08};
const std::vector<int> kSeeds = {11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26};

// The "measured" soil (engine 1.2, every stage at rest): the tiny preset with a soft top layer
// (cohesionless, friction 0.2) left loose on purpose (the bed as a whole is not pre-compressed) over a
// bottom layer of the preset's cohesive soil filled to 75 mm and pre-compressed 0.025 m (a vertical
// strain of 1/3, that of the database's 0.04 m over 0.12 m) before the top is poured on it up to the
// 0.12 m trim: ~50 mm of stiff soil under ~70 mm of loose soil. Traced finely (0.25 mm per point) over
// a 0.045 m stroke. Engine 1.1's design (the whole bed pre-compressed 0.02 m, the bottom 0.02 m more)
// owed its knee to the rebound of the released bed, which loosened the top
// (docs/reproduction-findings.md 6): at rest it gave no layered_bed (exponent jump 0.58, p = 0.06).
// Built here so that the analysis never sees it.
std::string write_two_layer_spec(const std::string& path) {
  v1::SimSpec s = spec::load_sim_spec(SOILSWEEP_SOURCE_DIR "/presets/tiny.textproto");
  s.mutable_bevameter()->set_save_interval_s(0.0025);
  s.mutable_bevameter()->set_duration_s(0.45);
  s.mutable_numerics()->set_rayleigh_fraction(0.06);  // the database's step (engine 1.1: 0.1 tripped the 0.9 r guard)
  s.mutable_bed()->set_precompression_m(0);           // the top stays loose: a looser top built on purpose
  auto* bottom = s.mutable_bed()->add_layers();
  bottom->set_thickness_m(0.075);
  bottom->set_precompression_m(0.025);
  auto* top = s.mutable_bed()->add_layers();
  top->set_thickness_m(0.045);
  *top->mutable_material() = s.material();
  top->mutable_material()->set_static_friction(0.2);
  top->mutable_material()->mutable_eepa()->set_pull_off_force_n(0);
  std::string text;
  google::protobuf::TextFormat::PrintToString(s, &text);
  test::write_file(path, text);
  return path;
}

// A trace.csv of `soilsweep run` (t_s,plate_z_m,force_N,pressure_Pa,sinkage_m) as measured rows.
void append_trace(std::ofstream& out, const std::string& trace, const std::string& trial, double d) {
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c[5];
    for (auto& x : c) std::getline(ss, x, ',');
    out << trial << ',' << d << ',' << c[4] << ',' << c[3] << '\n';
  }
}

std::string run_dir(double d, int seed) {
  char name[64];
  std::snprintf(name, sizeof name, "run-%.0fmm-seed%d", d * 1e3, seed);
  return g_world->dir / name;
}

class DemEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_world = new World;
    World& w = *g_world;
    const std::string spec = write_two_layer_spec(w.dir / "two-layer.textproto");
    // The measured trials, two runs at a time (2 cores).
    std::vector<std::pair<std::unique_ptr<Process>, std::string>> active;
    auto reap = [&] {
      for (auto it = active.begin(); it != active.end();) {
        if (it->first->running()) { ++it; continue; }
        if (it->first->wait(0) != 0) w.setup_error += "run " + it->second + " failed: " + it->first->err() + "\n";
        it = active.erase(it);
      }
    };
    for (double d : kPlates)
      for (int seed : kSeeds) {
        while (active.size() >= 2) {
          reap();
          test::wait_until([] { return false; }, 0.05);
        }
        const std::string out = run_dir(d, seed);
        char ds[32];
        std::snprintf(ds, sizeof ds, "bevameter.diameter_m=%.3f", d);
        active.emplace_back(std::make_unique<Process>(std::vector<std::string>{"run", spec, "--quiet", "--out", out,
                                                                               "--set", "numerics.seed=" + std::to_string(seed),
                                                                               "--set", ds},
                                                      out + ".out", out + ".err"),
                            out);
      }
    while (!active.empty()) {
      reap();
      test::wait_until([] { return false; }, 0.05);
    }
    for (double d : kPlates) {
      char name[64];
      std::snprintf(name, sizeof name, "measured-%.0fmm.csv", d * 1e3);
      const std::string f = w.dir / name;
      std::ofstream out(f);
      out << "# soilsweep run of a two-layer tiny bed (tests/analysis/diagnose_dem_e2e_test.cpp)\n"
             "trial,plate_diameter_m,sinkage_m,pressure_Pa\n";
      for (int s : kSeeds) {
        const std::string trace = run_dir(d, s) + "/trace.csv";
        if (fs::exists(trace)) append_trace(out, trace, "seed" + std::to_string(s), d);
      }
      w.measured.push_back(f);
    }
    // The homogeneous database through the real service: 2 frictions x 2 pull-off forces x 2
    // pre-compressions (none, and 0.04 m: a strain of 1/3 over the 0.12 m bed; engine 1.2 beds are at
    // rest, so an uncompressed bed is a looser soil, not a rebounding one) x 2 plates x 3 seeds
    // (replicates: diagnose compares replicate means, and runs its extensions with these seeds).
    const std::string sweep = w.dir / "homogeneous.textproto";
    test::write_file(sweep,
                     "name: \"homogeneous-tiny\"\nbase_preset: \"tiny\"\n"
                     "base { bevameter { save_interval_s: 0.0025 duration_s: 0.45 } numerics { rayleigh_fraction: 0.06 } }\n"
                     "axes { path: \"material.static_friction\" values: [\"0.2\", \"0.6\"] }\n"
                     "axes { path: \"material.eepa.pull_off_force_n\" values: [\"0\", \"-60\"] }\n"
                     "axes { path: \"bed.precompression_m\" values: [\"0\", \"0.04\"] }\n"
                     "axes { path: \"bevameter.diameter_m\" values: [\"0.06\", \"0.08\"] }\n"
                     "seeds: [1, 2, 3]\n");
    w.db = w.dir / "homogeneous.db";
    const Ran r = run_soilsweep({"sweep", sweep, "--workers", "2", "--db", w.db, "--spool", w.dir / "spool", "--bed-cache", w.dir / "beds"},
                                w.dir.path().string(), 600);
    if (r.status != 0) w.setup_error += "sweep failed: " + r.err + "\n";
  }
  static void TearDownTestSuite() {
    delete g_world;
    g_world = nullptr;
  }
};

// The entry of effect `id` in diagnose's JSON (an empty object when there is none).
Json effect_block(const Json& diagnosis, const std::string& id) {
  const Json* e = test::effect_of(diagnosis, id);
  return e ? *e : Json::object();
}

// A number of a JSON object (NaN when absent or null).
double number_after(const Json& o, const std::string& key) {
  if (!o.is_object() || !o.contains(key) || !o[key].is_number()) return std::nan("");
  return o[key].get<double>();
}

std::vector<std::string> diagnose_args(const std::string& db, const std::string& extend) {
  std::vector<std::string> a = {"diagnose"};
  for (const auto& f : g_world->measured) a.push_back(f);
  a.insert(a.end(), {"--db", db, "--extend", extend, "--json", "--threads", "1"});
  return a;
}

// The kept candidate of the layered_bed row: the best of the top-layer thicknesses tried (as
// printed, 3 significant digits), and the stored extension job a two-layer bed, each layer with its
// soil's material and particles.
void check_layered_candidate(const Json& row, const std::string& db_path) {
  std::smatch m;
  const double after = number_after(row, "rmse_ln_p_after");
  const std::string ext = row.value("extension", "");
  ASSERT_TRUE(std::regex_search(ext, m, std::regex("thicknesses tried: ([^)]*)\\)"))) << row;
  std::vector<double> tried;
  const std::string list = m[1];
  const std::regex number("[-0-9.eE+]+|nan");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), number); it != std::sregex_iterator(); ++it)
    tried.push_back(it->str() == "nan" ? std::nan("") : std::stod(it->str()));
  ASSERT_GE(tried.size(), 2u) << row;
  double best = std::numeric_limits<double>::infinity();
  for (double v : tried)
    if (std::isfinite(v)) best = std::min(best, v);
  EXPECT_NEAR(after, best, 0.005 * best + 1e-9) << row;
  std::string spec_text;
  const auto spec = stored_spec(db_path, row, &spec_text);
  ASSERT_TRUE(spec.has_value()) << row;
  const v1::SimSpec& ext_spec = *spec;
  ASSERT_EQ(ext_spec.bed().layers_size(), 2) << spec_text;
  for (const auto& l : ext_spec.bed().layers()) {
    EXPECT_TRUE(l.has_material()) << spec_text;
    EXPECT_GT(l.particle().sphere_radius_m(), 0) << spec_text;
    EXPECT_GT(l.thickness_m(), 0) << spec_text;
  }
}

// The stiffer layer at depth shows as layered_bed; the two-layer DEM extension (the soils matching
// above and below the knee, each top-layer thickness tried on the matched plate, run with the base
// soil's three seeds and compared as a replicate mean) must at least halve the RMSE of ln p on the
// matched plate and also lower it on the held-out plate, which is never used to choose or build it.
Json local_extension_improves_the_match() {
  TempDir dir("diag-e2e-local");
  const std::string db = dir / "soils.db";
  fs::copy_file(g_world->db, db);
  const Ran r = run_soilsweep(diagnose_args(db, "local"), dir.path().string(), 600);
  EXPECT_EQ(r.status, 0) << r.err;
  if (r.status != 0) return nullptr;
  const Json j = test::parse_json(r.out);
  EXPECT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(effect_block(j, "layered_bed").value("detected", Json()), true) << j;
  EXPECT_EQ(j.value("simulation", Json::object()).value("evaluated", Json()), true) << j;
  const Json row = gain_row(j, "layered_bed");
  EXPECT_FALSE(row.is_null()) << j;
  if (row.is_null()) return nullptr;
  const double before = number_after(row, "rmse_ln_p_before"), after = number_after(row, "rmse_ln_p_after");
  const double hb = number_after(row, "heldout_rmse_ln_p_before"), ha = number_after(row, "heldout_rmse_ln_p_after");
  EXPECT_LE(after, 0.5 * before) << row;
  EXPECT_LT(ha, hb) << row;
  EXPECT_NEAR(number_after(row, "heldout_plate_diameter_m"), 0.06, 1e-9) << row;
  EXPECT_EQ(number_after(row, "replicates"), 3) << row;
  EXPECT_NE(r.err.find("running layered_bed"), std::string::npos) << r.err;
  check_layered_candidate(row, db);
  std::fprintf(stderr, "[e2e] %s\n[e2e] layered_bed: %s\n[e2e] seating_offset row: %s\n", row.dump().c_str(),
               effect_block(j, "layered_bed").dump().substr(0, 900).c_str(), gain_row(j, "seating_offset").dump().c_str());
  return row;
}

// --extend submit against a real scheduler on a loopback port: the extension specs arrive as sweeps
// (one per spec and seed), real workers run them into the same database, a second --extend submit
// chooses the layered candidate from the stored results and submits its held-out plate, and a later
// --extend local reuses every stored result (no DEM run in diagnose) and reports the gain of the local
// run (bit-identical jobs).
void submit_then_reuse(const Json& local_row) {
  test::Cluster c("diag-e2e-submit");
  fs::copy_file(g_world->db, c.db_path);
  c.start_scheduler();
  c.start_worker("w1");
  c.start_worker("w2");
  std::vector<std::string> args = diagnose_args(c.db_path, "submit");
  args.insert(args.end(), {"--scheduler", c.client_ep()});
  const std::regex re("submitted sweep (diagnose-[a-z_]+-[0-9a-f]+)");
  int rounds = 0;
  for (; rounds < 3; ++rounds) {
    const Ran s = run_soilsweep(args, c.dir.path().string(), 60);
    ASSERT_EQ(s.status, 0) << s.err << c.logs();
    const Json sj = test::parse_json(s.out);
    ASSERT_FALSE(sj.is_discarded()) << s.out;
    EXPECT_EQ(sj.value("gain", Json::object()).value("mode", ""), "submit");
    EXPECT_EQ(s.err.find("locally"), std::string::npos) << "submit ran a job in-process: " << s.err;
    std::vector<std::string> sweeps;  // named in the notes
    for (const auto& note : sj["gain"].value("notes", Json::array())) {
      const std::string n = note.is_string() ? note.get<std::string>() : "";
      for (auto it = std::sregex_iterator(n.begin(), n.end(), re); it != std::sregex_iterator(); ++it)
        sweeps.push_back((*it)[1]);
    }
    if (rounds == 0) {
      ASSERT_GE(sweeps.size(), 1u) << s.out;
    }
    if (sweeps.empty()) break;  // everything is stored
    for (const auto& sw : sweeps) ASSERT_TRUE(c.wait_sweep_finished(sw, 300)) << sw << "\n" << c.logs();
  }
  // round 1: the candidates and the other extensions; round 2: the chosen candidate's held-out plate
  EXPECT_EQ(rounds, 2);
  // --extend local writes jobs into the database: not while a scheduler serves it (it would lease them).
  c.scheduler->kill(SIGTERM);
  EXPECT_EQ(c.scheduler->wait(20), 0) << c.logs();
  const Ran l = run_soilsweep(diagnose_args(c.db_path, "local"), c.dir.path().string(), 120);
  ASSERT_EQ(l.status, 0) << l.err;
  EXPECT_EQ(l.err.find("locally"), std::string::npos) << "expected every result reused: " << l.err;
  const Json lj = test::parse_json(l.out);
  const Json row = gain_row(lj, "layered_bed");
  ASSERT_FALSE(row.is_null()) << l.out;
  for (const char* key : {"rmse_ln_p_before", "rmse_ln_p_after", "heldout_rmse_ln_p_before", "heldout_rmse_ln_p_after"})
    EXPECT_EQ(number_after(row, key), number_after(local_row, key)) << key << "\n" << row << "\n" << local_row;
  EXPECT_TRUE(has_note(lj, "reused from the database")) << l.out;
  std::fprintf(stderr, "[e2e submit] %s\n", row.dump().c_str());
}

// One test (ctest runs each test in its own process, and the shared setup is most of the cost).
TEST_F(DemEndToEnd, LocalExtensionThenSubmitToARunningScheduler) {
  ASSERT_TRUE(g_world->setup_error.empty()) << g_world->setup_error;
  Json local_row;
  {
    SCOPED_TRACE("--extend local");
    local_row = local_extension_improves_the_match();
  }
  if (!local_row.empty()) {
    SCOPED_TRACE("--extend submit, then local reuse");
    submit_then_reuse(local_row);
  }
}

}  // namespace
}  // namespace soilsweep::diagnose_test
