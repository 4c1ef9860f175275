// `soilsweep reproduce` as a real process on a real SQLite database written through db/: a grid
// with planted trends (as the paper states them, or reversed), planted ranges and a planted
// nearest soil for the Figure 14 match. The verdicts, ranges and selections in the document must
// follow what was planted.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "../common/processes.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/spec/spec.hpp"

namespace fs = std::filesystem;

namespace soilsweep {
namespace {

struct Proc {
  int rc = -1;
  std::string out, err;
};

// Coefficients of the planted grid: ln p(z_ref) and porosity are linear in the level indices.
struct Plant {
  double p_ref_pa = 6e5;  // pressure at z_ref of the softest soil: well above the field law's 251 kPa
  double s_sf = 0.05, s_f0 = 0.25, s_pc = 0.3;  // ln p(z_ref) per level step
  double s_small = 0.2, s_small_at_zero = -0.1; // small plate minus large, f0 != 0 and f0 = 0
  double p_sf = 0.015, p_pc = -0.02;            // porosity per level step
  double p_step = 0.03;                         // porosity step from f0 = 0 to f0 != 0
  std::array<double, 4> nearest{0.6, -60, 0.15, 0.4};  // where the soil nearest the field law is planted
};

constexpr double kFriction[] = {0.2, 0.4, 0.6, 0.8};
constexpr double kPullOff[] = {0, -20, -40, -60};
constexpr double kPre[] = {0.1, 0.15, 0.2};
constexpr double kPlate[] = {0.2, 0.4};
constexpr double kZmax = 0.1;   // every curve and fit ends here: z_ref = 0.05 m
constexpr double kZref = 0.05;

struct Soil {
  std::array<double, 4> at;
  double k, n, porosity;
};

std::vector<Soil> planted_soils(const Plant& p) {
  std::vector<Soil> out;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int l = 0; l < 3; ++l)
        for (int m = 0; m < 2; ++m) {
          Soil s;
          s.at = {kFriction[i], kPullOff[j], kPre[l], kPlate[m]};
          double S = std::log(p.p_ref_pa) + p.s_sf * i + p.s_f0 * j + p.s_pc * l;
          if (m == 0) S += j == 0 ? p.s_small_at_zero : p.s_small;
          s.n = 0.48 + 0.15 * i + 0.01 * l;
          s.k = std::exp(S - s.n * std::log(kZref));
          s.porosity = 0.38 + p.p_sf * i + p.p_pc * l + (j > 0 ? p.p_step : 0.0) + 0.001 * (j % 2);
          out.push_back(s);
        }
  // Two soils with n > 1 (on the small plate: the match uses the large one), stiffness unchanged.
  for (int idx : {1, 3}) {
    Soil& s = out[static_cast<size_t>(idx) * 2];
    const double S = std::log(s.k) + s.n * std::log(kZref);
    s.n = idx == 1 ? 1.03 : 1.05;
    s.k = std::exp(S - s.n * std::log(kZref));
  }
  // The field law's nearest soil, 1 % stiffer than the field law; a decoy 6 % stiffer on the same
  // plate; the exact field law on the other plate (which Eq. 6 must not consider).
  for (auto& s : out) {
    if (s.at == p.nearest) s.k = 1.01 * 1986e3, s.n = 0.69;
    if (s.at == std::array<double, 4>{0.4, -40, 0.1, 0.4} && p.nearest != s.at) s.k = 1.06 * 1986e3, s.n = 0.69;
    if (s.at == std::array<double, 4>{0.8, -20, 0.2, 0.2}) s.k = 1986e3, s.n = 0.69;
  }
  return out;
}

// The soils as the results of one sweep (`sweep`, job keys key(i)) in the database `file` of `dir`;
// `edit` changes every job's spec (a fidelity variant).
fs::path write_database(const fs::path& dir, const std::vector<Soil>& soils, const std::string& file = "soils.db",
                        const std::string& sweep = "planted",
                        const std::function<std::string(size_t)>& key = [](size_t i) { return "job-" + std::to_string(i); },
                        const std::function<void(v1::SimSpec&)>& edit = {}) {
  const fs::path path = dir / file;
  auto d = db::Database::open(path.string());
  v1::SimSpec base = spec::load_sim_spec(std::string(SOILSWEEP_SOURCE_DIR) + "/presets/paper.textproto");
  if (edit) edit(base);
  std::vector<db::NewJob> jobs;
  for (size_t i = 0; i < soils.size(); ++i) {
    v1::SimSpec s = base;
    s.mutable_material()->set_static_friction(soils[i].at[0]);
    s.mutable_material()->mutable_eepa()->set_pull_off_force_n(soils[i].at[1]);
    s.mutable_bed()->set_precompression_m(soils[i].at[2]);
    s.mutable_bevameter()->set_diameter_m(soils[i].at[3]);
    db::NewJob j;
    j.job_key = key(i);
    j.static_friction = soils[i].at[0];
    j.pull_off_force_n = soils[i].at[1];
    j.precompression_m = soils[i].at[2];
    j.diameter_m = soils[i].at[3];
    j.seed = 1;
    j.spec_text = spec::canonical_text(s);
    j.engine_version = "test";
    jobs.push_back(j);
  }
  db::submit_sweep(d, db::SweepRow{sweep, "", "", ""}, jobs, 1.0);
  db::Transaction tx(d);
  for (size_t i = 0; i < soils.size(); ++i) {
    auto row = db::find_job(d, jobs[i].job_key);
    v1::JobResult r;
    r.set_job_key(jobs[i].job_key);
    r.set_porosity(soils[i].porosity);
    r.set_porosity_mass_based(soils[i].porosity - 0.02);
    r.set_spheres(1000);
    r.set_particles(333);
    r.set_steps(5000);
    r.set_dt_s(3.5e-5);
    r.mutable_timings()->set_wall_s(2.0);
    r.mutable_timings()->set_sphere_steps_per_s(2.5e6);
    auto* f = r.mutable_fit();
    f->set_k_si(soils[i].k);
    f->set_n(soils[i].n);
    f->set_r2(0.99);
    f->set_points(100);
    f->set_z_max_m(kZmax);
    for (int p = 1; p <= 100; ++p) {
      auto* t = r.add_trace();
      const double z = kZmax * p / 100.0;
      t->set_sinkage_m(z);
      t->set_pressure_pa(soils[i].k * std::pow(z, soils[i].n));
    }
    db::insert_result(d, row->id, 1, "test-worker", r, 2.0);
    row->state = db::JobState::Done;
    row->started_at = 1.5;
    row->finished_at = 3.5;
    db::write_job(d, *row);
  }
  db::refresh_sweep_states(d, 4.0);
  tx.commit();
  return path;
}

class ReproduceCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("soilsweep-reproduce-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { if (!std::getenv("KEEP")) fs::remove_all(dir_); }

  Proc run(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string(SOILSWEEP_BIN) + " " + args + " 2>" + err.string();
    Proc r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = pclose(p);
    r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = test::read_file(err);
    return r;
  }

  // Runs reproduce on a planted grid; returns the document.
  std::string reproduce(const Plant& p, const std::string& extra = "--no-figures") {
    const fs::path db = write_database(dir_, planted_soils(p));
    const Proc r = run("reproduce --db " + db.string() + " --out " + (dir_ / "doc.md").string() + " --figures " +
                       (dir_ / "fig").string() + " " + extra);
    EXPECT_EQ(r.rc, 0) << r.err;
    return test::read_file(dir_ / "doc.md");
  }

  fs::path dir_;
};

// The summary-table row of a claim (the first line starting with its id).
std::string row_of(const std::string& doc, const std::string& id) {
  std::istringstream in(doc);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("| `" + id + "` |", 0) == 0) return line;
  return "";
}

std::string verdict(const std::string& doc, const std::string& id) {
  const std::string r = row_of(doc, id);
  if (r.find("**agrees**") != std::string::npos) return "agrees";
  if (r.find("**differs**") != std::string::npos) return "differs";
  return r.empty() ? "missing" : "other: " + r;
}

const char* kTrends[] = {"trend.precompression_stiffens",       "trend.pull_off_stiffens",
                         "trend.friction_matters_less",         "trend.precompression_lowers_porosity",
                         "trend.friction_raises_porosity",      "trend.pull_off_porosity_step",
                         "trend.small_plate_stiffer",           "trend.plate_exception_at_zero_pull_off"};

TEST_F(ReproduceCommand, PaperTrendsAgreeRangesAndSelectionAreThePlantedOnes) {
  const Plant p;
  const std::string doc = reproduce(p);
  for (const char* id : kTrends) EXPECT_EQ(verdict(doc, id), "agrees") << id << "\n" << row_of(doc, id);
  // Ranges: exactly the planted extremes.
  double pmin = 1, pmax = 0, kmin = INFINITY, kmax = 0, nmin = 9, nmax = 0;
  for (const auto& s : planted_soils(p)) {
    pmin = std::min(pmin, s.porosity), pmax = std::max(pmax, s.porosity);
    kmin = std::min(kmin, s.k), kmax = std::max(kmax, s.k);
    nmin = std::min(nmin, s.n), nmax = std::max(nmax, s.n);
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "porosity from %.3f to %.3f (96 results)", pmin, pmax);
  EXPECT_NE(row_of(doc, "range.porosity").find(buf), std::string::npos) << buf << "\n" << row_of(doc, "range.porosity");
  std::snprintf(buf, sizeof buf, "k from %.4g to %.4g kN/m^(n+2)", kmin * 1e-3, kmax * 1e-3);
  EXPECT_NE(row_of(doc, "range.k").find(buf), std::string::npos) << buf << "\n" << row_of(doc, "range.k");
  std::snprintf(buf, sizeof buf, "n from %.3f to %.3f", nmin, nmax);
  EXPECT_NE(row_of(doc, "range.n").find(buf), std::string::npos) << buf << "\n" << row_of(doc, "range.n");
  EXPECT_NE(row_of(doc, "range.n_above_one").find("2 of 96 soils have n > 1"), std::string::npos);
  EXPECT_EQ(verdict(doc, "range.n_above_one"), "agrees");
  // Figure 14: Eq. 6 picks the planted nearest soil on the 0.4 m plate (not the exact law on 0.2 m).
  EXPECT_NE(row_of(doc, "match.eq6_selects_table4")
                .find("Eq. 6 selects static friction 0.6, pull-off -60 N, pre-compression 0.15 m, plate 0.4 m"),
            std::string::npos)
      << row_of(doc, "match.eq6_selects_table4");
  EXPECT_EQ(verdict(doc, "match.eq6_selects_table4"), "agrees");
  EXPECT_EQ(verdict(doc, "match.table4_soil"), "agrees");
  // The fidelity table reads the stored specs; the cost section the results table.
  EXPECT_NE(doc.find("| sphere radius | 0.01 m | 0.01 m | same |"), std::string::npos);
  EXPECT_NE(doc.find("| sphere-steps per second | | 2.5e+06 |"), std::string::npos);
  EXPECT_NE(doc.find("soilsweep reproduce --db "), std::string::npos);
  EXPECT_NE(doc.find("1 thread(s) per job (numerics.threads = 0"), std::string::npos);  // the paper preset says 0
  // Same database, same document (no clock in it).
  const Proc again = run("reproduce --db " + (dir_ / "soils.db").string() + " --out " + (dir_ / "doc.md").string() +
                         " --figures " + (dir_ / "fig").string() + " --no-figures");
  EXPECT_EQ(again.rc, 0) << again.err;
  EXPECT_TRUE(test::read_file(dir_ / "doc.md") == doc);
  const Proc four = run("reproduce --db " + (dir_ / "soils.db").string() + " --out " + (dir_ / "four.md").string() +
                        " --no-figures --job-threads 4");
  EXPECT_EQ(four.rc, 0) << four.err;
  EXPECT_NE(test::read_file(dir_ / "four.md").find("4 thread(s) per job."), std::string::npos);
  // Reasons are listed for the claims that differ only.
  const std::string reasons = doc.substr(doc.find("## 6."));
  EXPECT_EQ(row_of(reasons, "trend.precompression_stiffens"), "");
  EXPECT_NE(row_of(reasons, "range.porosity"), "");
}

TEST_F(ReproduceCommand, ReversedTrendsDifferWithReasons) {
  Plant p;
  p.s_pc = -0.3;           // pre-compression softens
  p.s_f0 = -0.25;          // pull-off softens
  p.s_sf = 0.6;            // friction dominates
  p.p_pc = 0.02;           // pre-compression loosens
  p.p_sf = -0.015;         // friction densifies
  p.p_step = 0.0;          // no porosity step at f0 != 0
  p.s_small = -0.2;        // the large plate is stiffer ...
  p.s_small_at_zero = 0.2; // ... except at f0 = 0, where the small one is
  p.nearest = {0.2, -20, 0.1, 0.4};
  p.p_ref_pa = 2e6;        // the softest soil stays well above the field law
  const std::string doc = reproduce(p);
  for (const char* id : kTrends) EXPECT_EQ(verdict(doc, id), "differs") << id << "\n" << row_of(doc, id);
  EXPECT_NE(row_of(doc, "match.eq6_selects_table4")
                .find("Eq. 6 selects static friction 0.2, pull-off -20 N, pre-compression 0.1 m, plate 0.4 m"),
            std::string::npos)
      << row_of(doc, "match.eq6_selects_table4");
  EXPECT_EQ(verdict(doc, "match.eq6_selects_table4"), "differs");
  // Each difference has its section with hypotheses (the paper preset itself: no fidelity gap, but
  // the unconfirmed PHYSICS.md choices are listed).
  EXPECT_NE(row_of(doc.substr(doc.find("## 6.")), "trend.precompression_stiffens").find("H"), std::string::npos);
  EXPECT_NE(doc.find("PHYSICS.md 14 #3"), std::string::npos);
}

TEST_F(ReproduceCommand, FiguresInThePaperLayout) {
  if (access("/usr/bin/gnuplot", X_OK) != 0 && !std::getenv("SOILSWEEP_GNUPLOT")) GTEST_SKIP() << "no gnuplot";
  const std::string doc = reproduce(Plant{}, "");
  for (int n = 10; n <= 14; ++n) {
    const fs::path png = dir_ / "fig" / ("figure-" + std::to_string(n) + ".png");
    EXPECT_TRUE(fs::exists(png) && fs::file_size(png) > 1000) << png;
    EXPECT_NE(doc.find("(fig/figure-" + std::to_string(n) + ".png)"), std::string::npos) << n;
  }
  // Figure 10: pre-compression 0.1 m, plate 0.2 m, 4 x 4 panels, POF across.
  const std::string gp = test::read_file(dir_ / "fig" / "figure-10.gp");
  EXPECT_NE(gp.find("set multiplot layout 4,4 rowsfirst"), std::string::npos);
  EXPECT_NE(gp.find("SF 0.2, POF 0 N"), std::string::npos);
  EXPECT_LT(gp.find("SF 0.2, POF -60 N"), gp.find("SF 0.4, POF 0 N"));
  EXPECT_NE(doc.find("pre-compression 0.1 and 0.2 m and plate diameter 0.2 and 0.4 m"), std::string::npos);
}

TEST_F(ReproduceCommand, SeveralSweepsNeedSweepName) {
  const fs::path db = write_database(dir_, planted_soils(Plant{}));
  {
    auto d = db::Database::open(db.string());
    db::NewJob j;
    j.job_key = "other-job";
    j.spec_text = "name: \"x\"";
    j.engine_version = "test";
    db::submit_sweep(d, db::SweepRow{"other", "", "", ""}, {j}, 5.0);
  }
  const std::string out = (dir_ / "doc.md").string();
  const Proc r = run("reproduce --db " + db.string() + " --out " + out + " --no-figures");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("several sweeps (planted, other): choose one with --sweep NAME"), std::string::npos) << r.err;
  const Proc none = run("reproduce --db " + db.string() + " --sweep nosuch --out " + out + " --no-figures");
  EXPECT_EQ(none.rc, 1);
  EXPECT_NE(none.err.find("no sweep named 'nosuch'"), std::string::npos) << none.err;
  const Proc empty = run("reproduce --db " + db.string() + " --sweep other --out " + out + " --no-figures");
  EXPECT_EQ(empty.rc, 1);
  EXPECT_NE(empty.err.find("sweep 'other' has no result with a fit"), std::string::npos) << empty.err;
  const Proc ok = run("reproduce --db " + db.string() + " --sweep planted --out " + out + " --no-figures");
  EXPECT_EQ(ok.rc, 0) << ok.err;
  EXPECT_NE(test::read_file(out).find("--sweep planted"), std::string::npos);
}

TEST_F(ReproduceCommand, FidelityStudyComparesEachVariantWithTheReference) {
  // The study's reference reruns four grid points of the sweep under the sweep's own job keys; a
  // variant with the plate speed changed is planted 10 % stiffer in k (n unchanged), so p(z) is too.
  const std::vector<Soil> all = planted_soils(Plant{});
  const fs::path db = write_database(dir_, all);
  std::vector<Soil> points;
  std::vector<size_t> index;
  for (size_t i = 0; i < all.size(); ++i)
    if (all[i].at[0] == 0.6 && (all[i].at[1] == 0 || all[i].at[1] == -60) && all[i].at[2] == 0.15) {
      points.push_back(all[i]);
      index.push_back(i);
    }
  ASSERT_EQ(points.size(), 4u);
  auto ref_key = [&](size_t i) { return "job-" + std::to_string(index[i]); };
  std::vector<Soil> stiffer = points;
  for (auto& p : stiffer) p.k *= 1.10;
  auto same_as_sweep = [&](std::vector<Soil> ref) {
    write_database(dir_, ref, "fidelity.db", "fidelity-reference", ref_key);
    write_database(dir_, stiffer, "fidelity.db", "fidelity-speed", [](size_t i) { return "speed-" + std::to_string(i); },
                   [](v1::SimSpec& s) { s.mutable_bevameter()->set_speed_m_s(0.0125); });
    const Proc r = run("reproduce --db " + db.string() + " --out " + (dir_ / "doc.md").string() +
                       " --no-figures --fidelity-db " + (dir_ / "fidelity.db").string());
    EXPECT_EQ(r.rc, 0) << r.err;
    const std::string doc = test::read_file(dir_ / "doc.md");
    fs::remove(dir_ / "fidelity.db");
    return doc;
  };
  const std::string doc = same_as_sweep(points);
  const std::string sec = doc.substr(doc.find("## 8. Coarse against higher fidelity"));
  EXPECT_NE(sec.find("4 of 4 equal them bit for bit"), std::string::npos) << sec;
  EXPECT_NE(sec.find("`bevameter.speed_m_s` 0.0125 (reference 0.025)"), std::string::npos) << sec;
  EXPECT_NE(sec.find("| speed | 4 | 10.0 % | 10.0 % | 0.000 | 0.0000 |"), std::string::npos) << sec;
  EXPECT_NE(doc.find("--fidelity-db "), std::string::npos);
  // A reference that is not the sweep's own result is reported, with the job.
  std::vector<Soil> off = points;
  off[2].k = std::nextafter(off[2].k, 2 * off[2].k);
  const std::string doc2 = same_as_sweep(off);
  EXPECT_NE(doc2.find("3 of 4 equal them bit for bit"), std::string::npos);
  EXPECT_NE(doc2.find("job " + ref_key(2) + ":"), std::string::npos);
  // No fidelity sweep in the file: one line, non-zero exit.
  const Proc bad = run("reproduce --db " + db.string() + " --out " + (dir_ / "doc3.md").string() +
                       " --no-figures --fidelity-db " + db.string());
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("no sweep named fidelity-*"), std::string::npos) << bad.err;
}

// A bench/paper_job --json measurement with round numbers: the cost section shows it and projects the
// paper's grid from it (16 settled beds, 128 pre-compressions, 288 penetrations), and a file without
// a field is a one-line error naming it, with no document written.
std::string paper_job_json(bool with_library = true) {
  std::string s = R"({"tool": "bench/paper_job", "preset": "paper-fast", "sets": [], "engine": "soilsweep-dem 1.3",
    "measured_at": "2026-12-17 06:00 UTC", "cores": 2, "threads": 2, "load_at_start": "0.5", "complete": true,
    "load_at_end": "2.0", )";
  if (with_library) s += R"("library_bed_s": 1200, )";
  s += R"("precompression_s": 600, "job_s": 2600,
    "plates": [{"diameter_m": 0.2, "reused_bed": "none", "spheres": 196000, "dt_s": 5.7e-5, "penetration_s": 900,
                "sphere_steps": 8.5e9, "sphere_steps_per_s": 7.5e6, "k_kn": 4500, "n": 0.61, "porosity": 0.34},
               {"diameter_m": 0.4, "reused_bed": "precompressed", "spheres": 196000, "dt_s": 5.7e-5,
                "penetration_s": 1100, "sphere_steps": 8.5e9, "sphere_steps_per_s": 7.7e6, "k_kn": 2500, "n": 0.7,
                "porosity": 0.34}],
    "stages": [{"plate_m": 0.2, "name": "settle", "layer": 0, "sim_s": 1.0, "steps": 28800, "wall_s": 900,
                "rest_stage": true, "at_rest": false, "balance": 0.1},
               {"plate_m": 0.2, "name": "penetrate", "layer": 0, "sim_s": 2.5, "steps": 43500, "wall_s": 900,
                "rest_stage": false, "at_rest": false, "balance": 0},
               {"plate_m": 0.4, "name": "settle", "layer": 0, "sim_s": 1.0, "steps": 28800, "wall_s": 900,
                "rest_stage": true, "at_rest": false, "balance": 0.1},
               {"plate_m": 0.4, "name": "penetrate", "layer": 0, "sim_s": 2.5, "steps": 43500, "wall_s": 1100,
                "rest_stage": false, "at_rest": false, "balance": 0}]})";
  return s;
}

TEST_F(ReproduceCommand, PaperJobMeasurementProjectsTheGrid) {
  const fs::path job = dir_ / "paper-job.json";
  std::ofstream(job) << paper_job_json();
  const std::string doc = reproduce(Plant{}, "--no-figures --paper-job " + job.string());
  const std::string sec = doc.substr(doc.find("### Measured: one paper-fidelity job"));
  EXPECT_NE(sec.find("engine soilsweep-dem 1.3, measured 2026-12-17 06:00 UTC, 2 threads on a 2-core machine"), std::string::npos) << sec;
  EXPECT_NE(sec.find("Its preset is `paper-fast`, not `paper`"), std::string::npos) << sec;
  // the stages: the first plate's all, the later plate's own penetration only
  EXPECT_NE(sec.find("| settle | 0.2 m | 1 s | 28800 | 15.0 min | **no** (time limit) |"), std::string::npos) << sec;
  EXPECT_EQ(sec.find("| settle | 0.4 m"), std::string::npos) << sec;
  EXPECT_NE(sec.find("| penetrate | 0.4 m | 2.5 s | 43500 | 18.3 min | - |"), std::string::npos) << sec;
  // one job: 600 + 900 + 1100 s
  EXPECT_NE(sec.find("**43.3 min** wall on 2 threads"), std::string::npos) << sec;
  EXPECT_NE(sec.find("the settled bed itself: 20.0 min"), std::string::npos) << sec;
  // (16 x 1200 + 128 x 600 + 144 x 2 x 1000) s x 2 threads = 213.3 core-hours
  EXPECT_NE(sec.find("**213 core-hours** at 2 threads per job"), std::string::npos) << sec;
  // 1 x 32 cores: 16 jobs at once, 1 bed wave + 9 job waves = 1200 + 9 x 2600 s = 6.83 h; 9 x 32: 1200 + 2600 s
  EXPECT_NE(sec.find("| 1 x 32 | 16 | 6.83 h |"), std::string::npos) << sec;
  EXPECT_NE(sec.find("| 3 x 32 | 48 | 2.5 h |"), std::string::npos) << sec;
  EXPECT_NE(sec.find("| 9 x 32 | 144 | 1.06 h |"), std::string::npos) << sec;
  EXPECT_NE(doc.find("--paper-job " + job.string()), std::string::npos);  // in the regenerate command

  std::ofstream(job) << paper_job_json(false);
  fs::remove(dir_ / "doc.md");
  const Proc bad = run("reproduce --db " + (dir_ / "soils.db").string() + " --out " + (dir_ / "doc.md").string() +
                       " --no-figures --paper-job " + job.string());
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("--paper-job " + job.string() + ": field 'library_bed_s' is missing"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "doc.md"));
}

TEST_F(ReproduceCommand, MissingDatabaseIsOneLineError) {
  const Proc r = run("reproduce --db " + (dir_ / "nope.db").string() + " --out " + (dir_ / "doc.md").string());
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("--db " + (dir_ / "nope.db").string() + ": no such file"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "doc.md"));
  EXPECT_FALSE(fs::exists(dir_ / "nope.db"));  // opened read-only: never created
}

}  // namespace
}  // namespace soilsweep
