// The fit, match and plot commands, run as real processes on the shipped measured data and on a
// real SQLite database written through db/.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "../common/processes.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/bekker.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/fitting/preprocess.hpp"
#include "soilsweep/fitting/trials.hpp"
#include "../common/json.hpp"
#include "../fitting/support.hpp"

namespace fs = std::filesystem;

namespace soilsweep::fitting {
namespace {

struct Proc {
  int rc = -1;
  std::string out, err;
};

class FitCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("soilsweep-fit-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Proc run(const std::string& args, const std::string& env = "") {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = env + " " + SOILSWEEP_BIN + " " + args + " 2>" + err.string();
    Proc r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = pclose(p);
    r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = soilsweep::test::read_file(err);
    return r;
  }

  static std::string data(const std::string& f) {
    return std::string(SOILSWEEP_SHARED_DIR) + "/data/bevameter-frankiezoo/" + f;
  }

  fs::path dir_;
};

using Json = ::soilsweep::test::Json;
// The --json output of a command, parsed (a discarded value when it is not JSON).
Json parsed(const std::string& out) { return ::soilsweep::test::parse_json(out); }

// All numbers of a JSON key in document order.
std::vector<double> numbers_of(const std::string& json, const std::string& key) {
  return ::soilsweep::test::numbers_of(parsed(json), key);
}

// All [lo, hi] pairs of a JSON key in document order.
std::vector<std::pair<double, double>> pairs_of(const std::string& json, const std::string& key) {
  return ::soilsweep::test::pairs_of(parsed(json), key);
}

// The string value of a JSON key (first occurrence).
std::string string_of(const std::string& json, const std::string& key) {
  return ::soilsweep::test::string_of(parsed(json), key);
}
// Whether the JSON has the key somewhere, and whether some value of it equals `v`.
bool has_key(const std::string& json, const std::string& key) { return ::soilsweep::test::has_key(parsed(json), key); }
bool has_value(const std::string& json, const std::string& key, const Json& v) {
  return ::soilsweep::test::has_value(parsed(json), key, v);
}

// A parameter line of the text output, "  NAME   = VALUE  95% [LO, HI] UNIT", in order of appearance.
struct PrintedParam {
  double value = 0, lo = 0, hi = 0;
};
std::vector<PrintedParam> printed_params(const std::string& text, const std::string& name) {
  std::vector<PrintedParam> out;
  const std::regex re("\n  " + name + " *= (-?[0-9.eE+-]+) +95% \\[(-?[0-9.eE+-]+), (-?[0-9.eE+-]+)\\]");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3])});
  return out;
}

// A number printed to 6 significant digits (%.6g) against the value it prints.
void expect_6g(double printed, double value, const std::string& what) {
  EXPECT_NEAR(printed, value, 5e-6 * std::abs(value) + 1e-300) << what;
}

TEST_F(FitCommands, FitBernsteinJsonMatchesTheLibrary) {
  const Proc r = run("fit " + data("lhs1.csv") + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_FALSE(parsed(r.out).is_discarded()) << r.out;
  EXPECT_TRUE(parsed(r.out)["fits"].is_array()) << r.out;
  for (const char* key : {"plate_diameter_m", "k_kN_per_m_n2", "n", "r2", "rmse_kPa", "points"})
    EXPECT_TRUE(has_key(r.out, key)) << key << " in " << r.out;
  for (const char* key : {"k_ci95", "n_ci95"}) EXPECT_FALSE(pairs_of(r.out, key).empty()) << key << " in " << r.out;
  const auto d = numbers_of(r.out, "plate_diameter_m");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0], 0.04);
  EXPECT_DOUBLE_EQ(d[1], 0.045);
  // Same numbers as the library on the same preprocessing: the trials combined by default ...
  const auto plates = prepare_plates(read_measured_csv(data("lhs1.csv")));
  const auto n = numbers_of(r.out, "n");
  const auto k = numbers_of(r.out, "k_kN_per_m_n2");
  const auto pts = numbers_of(r.out, "points");
  ASSERT_EQ(n.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const CombinedFit c = combine_trials(plates[i].trials);
    EXPECT_NEAR(n[i], c.n.value, 1e-8);
    EXPECT_NEAR(k[i], c.k.value * 1e-3, 1e-6 * k[i]);
    EXPECT_EQ(pts[i], c.points);
  }
  EXPECT_TRUE(has_value(r.out, "combined", "mean over trials"));
  EXPECT_TRUE(has_key(r.out, "contact_correction_mm"));
  EXPECT_EQ(numbers_of(r.out, "trial_n").size(), 30u);  // 15 trials on each plate
  // ... and all points in one least squares with --pool (the earlier rule).
  const Proc pooled = run("fit " + data("lhs1.csv") + " --pool --json");
  ASSERT_EQ(pooled.rc, 0) << pooled.err;
  const auto pn = numbers_of(pooled.out, "n");
  const auto pk = numbers_of(pooled.out, "k_kN_per_m_n2");
  const auto ppts = numbers_of(pooled.out, "points");
  ASSERT_EQ(pn.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    FitOptions o;
    o.clusters = plates[i].pooled.trial;
    const PowerFit f = fit_bernstein(plates[i].pooled.z_m, plates[i].pooled.p_pa, o);
    EXPECT_NEAR(pn[i], f.n, 1e-8);
    EXPECT_NEAR(pk[i], f.k * 1e-3, 1e-6 * pk[i]);
    EXPECT_EQ(ppts[i], f.points);
  }
  // The text output with a depth window: each plate's k and n (kN/m^(n+2), 6 digits) and point
  // count are the library's combined fit over z <= 10 mm, fewer points than the full-depth fit.
  const Proc t = run("fit " + data("lhs1.csv") + " --zmax 0.01");
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("kN/m^(n+2)"), std::string::npos);
  const auto tk = printed_params(t.out, "k"), tn = printed_params(t.out, "n");
  ASSERT_EQ(tk.size(), 2u) << t.out;
  ASSERT_EQ(tn.size(), 2u) << t.out;
  FitOptions window;
  window.z_max_m = 0.01;
  for (size_t i = 0; i < 2; ++i) {
    const CombinedFit c = combine_trials(plates[i].trials, window);
    ASSERT_TRUE(c.ok) << c.message;
    expect_6g(tk[i].value, c.k.value * 1e-3, "k");
    expect_6g(tk[i].lo, c.k.lo * 1e-3, "k lo");
    expect_6g(tk[i].hi, c.k.hi * 1e-3, "k hi");
    expect_6g(tn[i].value, c.n.value, "n");
    expect_6g(tn[i].lo, c.n.lo, "n lo");
    expect_6g(tn[i].hi, c.n.hi, "n hi");
    EXPECT_LE(c.z_max_m, 0.01);
    EXPECT_LT(c.points, pts[i]);
    char head[64];
    std::snprintf(head, sizeof head, "15 trial(s): %d points, ", c.points);
    EXPECT_NE(t.out.find(head), std::string::npos) << head << " in " << t.out;
  }
}

TEST_F(FitCommands, FitBekkerSaysIllPosedOnCloseMeasuredPlates) {
  const Proc r = run("fit " + data("pond-silt.csv") + " --law bekker --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* key : {"kc_kN_per_m_n1", "kphi_kN_per_m_n2", "n", "kc_ci95", "kphi_ci95", "n_ci95",
                          "condition_number", "reason"})
    EXPECT_TRUE(has_key(r.out, key)) << key;
  EXPECT_TRUE(has_value(r.out, "ill_posed", true)) << r.out;
  const auto cond = numbers_of(r.out, "condition_number");
  ASSERT_FALSE(cond.empty());
  EXPECT_NEAR(cond[0], 805.9, 0.1);
  // The numbers and the verdict are the library's on the same preprocessing: each plate's trials
  // combined, then Bekker over the two plates (JSON numbers have 10 significant digits).
  const auto plates = prepare_plates(read_measured_csv(data("pond-silt.csv")));
  ASSERT_EQ(plates.size(), 2u);
  std::vector<CombinedFit> comb;
  for (const auto& p : plates) {
    comb.push_back(combine_trials(p.trials));
    comb.back().plate_diameter_m = p.diameter_m;
  }
  const BekkerFit b = combine_bekker(comb);
  ASSERT_TRUE(b.ok) << b.message;
  ASSERT_TRUE(b.ill_posed);
  auto near10 = [](double printed, double value, const char* what) {
    EXPECT_NEAR(printed, value, 1e-9 * std::abs(value)) << what;
  };
  near10(numbers_of(r.out, "kc_kN_per_m_n1").at(0), b.kc.value * 1e-3, "kc");
  near10(numbers_of(r.out, "kphi_kN_per_m_n2").at(0), b.kphi.value * 1e-3, "kphi");
  near10(numbers_of(r.out, "n").at(0), b.n.value, "n");
  const auto kc_ci = pairs_of(r.out, "kc_ci95"), kphi_ci = pairs_of(r.out, "kphi_ci95"), n_ci = pairs_of(r.out, "n_ci95");
  ASSERT_EQ(kc_ci.size(), 1u);
  ASSERT_EQ(kphi_ci.size(), 1u);
  ASSERT_EQ(n_ci.size(), 1u);
  near10(kc_ci[0].first, b.kc.lo * 1e-3, "kc lo");
  near10(kc_ci[0].second, b.kc.hi * 1e-3, "kc hi");
  near10(kphi_ci[0].first, b.kphi.lo * 1e-3, "kphi lo");
  near10(kphi_ci[0].second, b.kphi.hi * 1e-3, "kphi hi");
  near10(n_ci[0].first, b.n.lo, "n lo");
  near10(n_ci[0].second, b.n.hi, "n hi");
  near10(cond[0], b.condition_number, "condition number");
  EXPECT_EQ(numbers_of(r.out, "points").at(0), b.fit.points);
  EXPECT_EQ(string_of(r.out, "reason"), b.reason);
  EXPECT_EQ(string_of(r.out, "combined"), "mean over trials");
  const Proc text = run("fit " + data("pond-silt.csv") + " --law bekker");
  ASSERT_EQ(text.rc, 0);
  EXPECT_NE(text.out.find("ILL-POSED"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("NOT soil properties"), std::string::npos);
  // The text names the criteria the library found, and prints its numbers (6 digits).
  ASSERT_EQ(b.reason.rfind("ill-posed: ", 0), 0u) << b.reason;
  EXPECT_NE(text.out.find("ILL-POSED decomposition: " + b.reason.substr(11) + "\n"), std::string::npos) << text.out;
  const auto tkc = printed_params(text.out, "kc"), tkphi = printed_params(text.out, "kphi"), tn = printed_params(text.out, "n");
  ASSERT_EQ(tkc.size(), 1u) << text.out;
  ASSERT_EQ(tkphi.size(), 1u) << text.out;
  ASSERT_EQ(tn.size(), 1u) << text.out;
  expect_6g(tkc[0].value, b.kc.value * 1e-3, "kc");
  expect_6g(tkc[0].lo, b.kc.lo * 1e-3, "kc lo");
  expect_6g(tkc[0].hi, b.kc.hi * 1e-3, "kc hi");
  expect_6g(tkphi[0].value, b.kphi.value * 1e-3, "kphi");
  expect_6g(tn[0].value, b.n.value, "n");
}

TEST_F(FitCommands, FitOtherLawsAndComparison) {
  // `compare` ranks the laws by the AIC each law's own least-squares fit over the plate's points
  // reports, per plate (same numbers, as printed to 10 digits), names the smallest as best and gives
  // Akaike weights that sum to 1. Bernstein's default fit combines the trials (issue 19) and is not a
  // least-squares fit of the points: its pooled fit (`--pool`) is the one compared.
  std::map<std::string, std::vector<double>> aic_of;
  for (const char* law : {"offset", "two-segment", "bernstein"}) {
    const std::string pool = std::string(law) == "bernstein" ? " --pool" : "";
    const Proc r = run("fit " + data("lsmk.csv") + " --law " + law + pool + " --json");
    ASSERT_EQ(r.rc, 0) << law << ": " << r.err;
    aic_of[law] = numbers_of(r.out, "aic");
    ASSERT_EQ(aic_of[law].size(), 2u) << law << ": one AIC per plate\n" << r.out;
  }
  const Proc cmp = run("fit " + data("lsmk.csv") + " --law compare --json");
  ASSERT_EQ(cmp.rc, 0) << cmp.err;
  const Json cj = parsed(cmp.out);
  ASSERT_TRUE(cj.contains("plates")) << cmp.out;
  std::map<std::string, int> seen;
  std::vector<std::string> best;
  std::vector<std::pair<std::string, double>> model_aic;  // (model, aic) of every ranked model, plate by plate
  for (const auto& p : cj["plates"]) {
    if (p.contains("best_aic") && p["best_aic"].is_string()) best.push_back(p["best_aic"]);
    for (const auto& m : p.value("models", Json::array()))
      if (m.contains("aic") && m["aic"].is_number()) model_aic.push_back({m.value("model", ""), m["aic"].get<double>()});
  }
  ASSERT_EQ(best.size(), 2u) << cmp.out;
  std::vector<double> min_aic(2, 1e300);
  std::vector<std::string> argmin(2);
  for (const auto& [law, aic] : model_aic) {
    const int plate = seen[law]++;
    ASSERT_LT(plate, 2) << law;
    ASSERT_TRUE(aic_of.count(law)) << law;
    EXPECT_NEAR(aic, aic_of[law][static_cast<size_t>(plate)], 1e-9 * std::abs(aic_of[law][static_cast<size_t>(plate)]))
        << law << " plate " << plate;
    if (aic < min_aic[static_cast<size_t>(plate)]) {
      min_aic[static_cast<size_t>(plate)] = aic;
      argmin[static_cast<size_t>(plate)] = law;
    }
  }
  EXPECT_EQ(seen.size(), 3u) << cmp.out;
  EXPECT_EQ(best, argmin) << cmp.out;
  const auto w = numbers_of(cmp.out, "aic_weight");
  ASSERT_EQ(w.size(), 6u);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-8);  // 10 printed digits per weight
  EXPECT_NEAR(w[3] + w[4] + w[5], 1.0, 1e-8);
  // Reece pools both plates (its point count is theirs together) and each estimate lies in its interval.
  const Proc rc = run("fit " + data("lsmk.csv") + " --law reece --c-kpa 1 --gamma-kn-m3 15 --json");
  ASSERT_EQ(rc.rc, 0) << rc.err;
  const auto pts = numbers_of(run("fit " + data("lsmk.csv") + " --law bernstein --json").out, "points");
  ASSERT_EQ(pts.size(), 2u);
  ASSERT_EQ(numbers_of(rc.out, "points").size(), 1u) << rc.out;
  EXPECT_EQ(numbers_of(rc.out, "points")[0], pts[0] + pts[1]) << rc.out;
  const Json rj = parsed(rc.out);
  for (const char* key : {"kc_prime", "kphi_prime", "n"}) {
    // The estimate and, next to it, its interval.
    const std::string ci = std::string(key) + "_ci95";
    ASSERT_TRUE(rj.contains(key) && rj[key].is_number()) << key << " in " << rc.out;
    ASSERT_TRUE(rj.contains(ci) && rj[ci].is_array() && rj[ci].size() == 2 && rj[ci][0].is_number() &&
                rj[ci][1].is_number()) << ci << " in " << rc.out;
    const auto next = std::next(rj.find(key));
    ASSERT_TRUE(next != rj.end() && next.key() == ci) << rc.out;
    EXPECT_LE(rj[ci][0].get<double>(), rj[key].get<double>()) << key;
    EXPECT_GE(rj[ci][1].get<double>(), rj[key].get<double>()) << key;
  }
  const Proc missing = run("fit " + data("lsmk.csv") + " --law reece");
  EXPECT_NE(missing.rc, 0);
  EXPECT_NE(missing.err.find("--c-kpa"), std::string::npos);
}

TEST_F(FitCommands, KeepZeroFitsAnAlreadyZeroedCurveExactly) {
  const fs::path f = dir_ / "dem.csv";
  {
    std::ofstream o(f);
    o.precision(17);
    o << "# exported simulated trace, sinkage already from first contact\nsinkage_m,pressure_Pa\n";
    for (int i = 0; i < 60; ++i) o << 0.001 * i << "," << (i ? 2e6 * std::pow(0.001 * i, 0.8) : 0.0) << "\n";
  }
  const Proc kept = run("fit " + f.string() + " --keep-zero --json");
  ASSERT_EQ(kept.rc, 0) << kept.err;
  const auto n = numbers_of(kept.out, "n");
  ASSERT_EQ(n.size(), 1u);
  EXPECT_NEAR(n[0], 0.8, 1e-6);
  EXPECT_NEAR(numbers_of(kept.out, "k_kN_per_m_n2").at(0), 2000, 1e-3);
  // The paper's re-zeroing at the first sample above the threshold shifts this curve by one
  // sample (1 mm) and so changes n: the option matters.
  const Proc rez = run("fit " + f.string() + " --zero paper --json");
  EXPECT_GT(std::abs(numbers_of(rez.out, "n").at(0) - 0.8), 0.01);
  // The default estimates the contact from the data: the only sample before the first loaded one
  // is the file's zero (a logger zeroed at the surface), so the file's zero holds.
  const Proc est = run("fit " + f.string() + " --json");
  ASSERT_EQ(est.rc, 0) << est.err;
  EXPECT_NEAR(numbers_of(est.out, "n").at(0), 0.8, 1e-6);
  EXPECT_TRUE(has_value(est.out, "file_zero", 1)) << est.out;
}

TEST_F(FitCommands, MalformedCsvNamesFileLineAndExpectation) {
  const fs::path bad = dir_ / "bad.csv";
  std::ofstream(bad) << "# provenance\nplate_diameter_m,sinkage_mm,pressure_kPa\n0.04,1.0,2.0\n0.04,1.5,abc\n";
  const Proc r = run("fit " + bad.string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(bad.string() + ":4: field 'pressure_kPa': expected a number, found 'abc'"), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  std::ofstream(bad) << "sinkage_inch,pressure_kPa\n1,2\n";
  const Proc u = run("fit " + bad.string());
  EXPECT_EQ(u.rc, 1);
  EXPECT_NE(u.err.find(bad.string() + ":1: unknown column 'sinkage_inch'"), std::string::npos) << u.err;
  EXPECT_EQ(std::count(u.err.begin(), u.err.end(), '\n'), 1) << u.err;
  EXPECT_TRUE(u.out.empty()) << u.out;
}

// A database written through db/: the published soils at a 0.4 m plate (with the Figure 14
// simulated soil) and, at 0.2 m, the equal-area wrong-shape pair of docs/fitting.md.
struct StoredSoil {  // a job of make_database with a result: its fitted law and its stored curve
  std::string key;
  double diameter_m = 0, k = 0, n = 0;
  std::vector<double> z_m, p_pa;
};

fs::path make_database(const fs::path& dir, std::vector<StoredSoil>* stored = nullptr) {
  const fs::path path = dir / "soils.db";
  auto d = db::Database::open(path.string());
  std::vector<std::pair<db::NewJob, std::pair<double, double>>> soils;
  auto add = [&](const std::string& key, double diam, double k, double n) {
    db::NewJob j;
    j.job_key = key;
    j.diameter_m = diam;
    soils.push_back({j, {k, n}});
  };
  int i = 0;
  for (const auto& s : test::load_soils()) add("pub-" + std::to_string(i++), 0.4, s.kc / 0.2 + s.kphi, s.n);
  add("fig14-sim", 0.4, 1884e3, 0.67);
  add("range-min", 0.4, 400e3, 0.45);
  add("range-max", 0.4, 3400e3, 1.05);
  const double area = power_law_integral(1986e3, 0.69, 0, 0.1);
  add("equal-area-n030", 0.2, area * 1.3 / std::pow(0.1, 1.3), 0.30);
  add("fig14-shape", 0.2, 1884e3, 0.67);
  std::vector<db::NewJob> jobs;
  for (const auto& s : soils) jobs.push_back(s.first);
  db::submit_sweep(d, db::SweepRow{"match-test", "", "", ""}, jobs, 1.0);
  db::Transaction tx(d);  // one commit (synchronous=FULL makes each autocommit an fsync)
  for (const auto& [job, law] : soils) {
    if (!(law.first > 0)) continue;  // Bekker artefacts with k <= 0 at this plate: no result
    const auto row = db::find_job(d, job.job_key);
    v1::JobResult r;
    r.set_job_key(job.job_key);
    r.set_porosity(0.4);
    auto* f = r.mutable_fit();
    f->set_k_si(law.first);
    f->set_n(law.second);
    f->set_points(100);
    f->set_r2(1);
    StoredSoil st{job.job_key, job.diameter_m, law.first, law.second, {}, {}};
    for (int p = 1; p <= 100; ++p) {
      auto* t = r.add_trace();
      const double z = 0.001 * p;
      t->set_sinkage_m(z);
      t->set_pressure_pa(law.first * std::pow(z, law.second));
      st.z_m.push_back(t->sinkage_m());
      st.p_pa.push_back(t->pressure_pa());
    }
    db::insert_result(d, row->id, 1, "test", r, 2.0);
    if (stored) stored->push_back(std::move(st));
  }
  tx.commit();
  return path;
}

// A curve by linear interpolation of its points with z > 0 (sorted by z), held at the end values
// outside them: how match.hpp reads a recorded curve.
double interpolate(const std::vector<double>& zs, const std::vector<double>& ps, double x) {
  std::vector<std::pair<double, double>> pts;
  for (size_t i = 0; i < zs.size(); ++i)
    if (zs[i] > 0 && std::isfinite(ps[i])) pts.push_back({zs[i], ps[i]});
  std::stable_sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (x <= pts.front().first) return pts.front().second;
  if (x >= pts.back().first) return pts.back().second;
  size_t i = 1;
  while (pts[i].first <= x) ++i;
  const double w = (x - pts[i - 1].first) / (pts[i].first - pts[i - 1].first);
  return pts[i - 1].second + w * (pts[i].second - pts[i - 1].second);
}
double z_first(const std::vector<double>& zs) {
  double m = INFINITY;
  for (double z : zs)
    if (z > 0) m = std::min(m, z);
  return m;
}
double z_last(const std::vector<double>& zs) { return *std::max_element(zs.begin(), zs.end()); }

struct Score {
  std::string job;
  double eq6_rel = 0, l2_log = 0;
};

TEST_F(FitCommands, MatchOnADatabase) {
  std::vector<StoredSoil> stored;
  const fs::path dbp = make_database(dir_, &stored);
  const Proc fig = run("match --db " + dbp.string() + " --k 1986 --n 0.69 --diameter 0.4 --rule eq6 --json");
  ASSERT_EQ(fig.rc, 0) << fig.err;
  // The job of the match ranked first (its rank 1 and its numeric job id checked).
  auto first_job = [](const std::string& out) -> std::string {
    const Json j = parsed(out);
    if (!j.contains("matches") || j["matches"].empty()) return "<no match>";
    const Json& m = j["matches"][0];
    if (m.value("rank", 0) != 1) return "<first match not rank 1>";
    if (!std::regex_match(m.value("job_id", ""), std::regex("[0-9]+"))) return "<job_id not a number>";
    return m.value("job", "<no job>");
  };
  EXPECT_EQ(first_job(fig.out), "fig14-sim") << fig.out;
  // Equal areas, different n: Eq. 6 takes the wrong shape, L2 does not.
  const Proc e6 = run("match --db " + dbp.string() + " --k 1986 --n 0.69 --diameter 0.2 --rule eq6 --json");
  EXPECT_EQ(first_job(e6.out), "equal-area-n030") << e6.out;
  for (const char* rule : {"l2", "l2-linear"}) {
    const Proc l2 = run("match --db " + dbp.string() + " --k 1986 --n 0.69 --diameter 0.2 --rule " + rule + " --json");
    EXPECT_EQ(first_job(l2.out), "fig14-shape") << rule << "\n" << l2.out;
    EXPECT_TRUE(has_value(l2.out, "curves_used", false));  // --k/--n has no curve
  }

  // A measured target: the largest plate of pond-silt.csv (0.045 m), its law combined over the
  // trials and its averaged curve, against every stored soil's curve. The scores are recomputed
  // here from their definitions (match.hpp) on the same data: Eq. 6's relative difference of
  // int_0^z_hi k z^n dz with z_hi the target fit's deepest point, and the RMS difference of ln p of
  // the two curves at 200 midpoints of their shared depth range.
  const auto plates = prepare_plates(read_measured_csv(data("pond-silt.csv")));
  ASSERT_EQ(plates.size(), 2u);
  const PlateData& plate = plates[0].diameter_m > plates[1].diameter_m ? plates[0] : plates[1];
  const CombinedFit target = combine_trials(plate.trials);
  ASSERT_TRUE(target.ok) << target.message;
  const std::vector<double>& tz = plate.averaged.z_mean_m;
  const std::vector<double>& tp = plate.averaged.p_pa;
  const double z_hi = target.z_max_m;
  const double area_t = power_law_integral(target.k.value, target.n.value, 0, z_hi);
  std::vector<Score> expected;
  for (const auto& c : stored) {
    Score sc{c.key, std::abs(area_t - power_law_integral(c.k, c.n, 0, z_hi)) / area_t, 0};
    const double lo = std::max(z_first(tz), z_first(c.z_m)), hi = std::min(z_last(tz), z_last(c.z_m));
    ASSERT_GT(hi, lo);
    double sum = 0;
    for (int g = 0; g < 200; ++g) {
      const double z = lo + (hi - lo) * (g + 0.5) / 200;
      const double d = std::log(interpolate(tz, tp, z)) - std::log(interpolate(c.z_m, c.p_pa, z));
      sum += d * d;
    }
    sc.l2_log = std::sqrt(sum / 200);
    expected.push_back(sc);
  }
  std::vector<Score> best = expected;
  std::stable_sort(best.begin(), best.end(), [](const Score& a, const Score& b) { return a.l2_log < b.l2_log; });
  ASSERT_GE(best.size(), 4u);
  std::printf("measured pond silt, L2 best: %s %.4f, %s %.4f, %s %.4f; next %s %.4f\n", best[0].job.c_str(),
              best[0].l2_log, best[1].job.c_str(), best[1].l2_log, best[2].job.c_str(), best[2].l2_log,
              best[3].job.c_str(), best[3].l2_log);
  auto expected_of = [&](const std::string& job) -> const Score* {
    for (const auto& e : expected)
      if (e.job == job) return &e;
    return nullptr;
  };

  // JSON, all candidates: the target, the range, and every candidate's scores in L2 order.
  const Proc all = run("match --db " + dbp.string() + " --measured " + data("pond-silt.csv") + " --rule l2 --top 0 --json");
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_NEAR(numbers_of(all.out, "k_kN_per_m_n2").at(0), target.k.value * 1e-3, 1e-9 * target.k.value * 1e-3);
  EXPECT_NEAR(numbers_of(all.out, "n").at(0), target.n.value, 1e-9 * target.n.value);
  EXPECT_DOUBLE_EQ(numbers_of(all.out, "measured_plate_diameter_m").at(0), 0.045);
  const auto range = pairs_of(all.out, "depth_range_m");
  ASSERT_EQ(range.size(), 1u);
  EXPECT_EQ(range[0].first, 0.0);
  EXPECT_NEAR(range[0].second, z_hi, 1e-9 * z_hi);
  EXPECT_EQ(numbers_of(all.out, "considered").at(0), static_cast<double>(stored.size()));
  std::vector<Score> listed;
  for (const auto& row : parsed(all.out).value("matches", Json::array())) {
    // A complete row: rank, numeric job id, job, both scores and whether curves were compared.
    if (!(row.value("rank", Json()).is_number_integer() && std::regex_match(row.value("job_id", ""), std::regex("[0-9]+")) &&
          row.value("job", Json()).is_string() && row.value("eq6_rel", Json()).is_number() &&
          row.value("l2_log", Json()).is_number() && row.value("curves_used", Json()).is_boolean()))
      continue;
    EXPECT_EQ(row["rank"].get<int>(), static_cast<int>(listed.size()) + 1);
    EXPECT_TRUE(row["curves_used"].get<bool>()) << row["job"];  // both sides have a curve
    listed.push_back({row["job"].get<std::string>(), row["eq6_rel"].get<double>(), row["l2_log"].get<double>()});
  }
  ASSERT_EQ(listed.size(), stored.size()) << all.out;
  for (size_t i = 0; i < listed.size(); ++i) {
    const Score* e = expected_of(listed[i].job);
    ASSERT_NE(e, nullptr) << listed[i].job;
    EXPECT_NEAR(listed[i].eq6_rel, e->eq6_rel, 1e-8 * e->eq6_rel + 1e-12) << listed[i].job;
    EXPECT_NEAR(listed[i].l2_log, e->l2_log, 1e-8 * e->l2_log + 1e-12) << listed[i].job;
    if (i) {
      EXPECT_LE(listed[i - 1].l2_log, listed[i].l2_log) << "rank " << i + 1;
    }
  }
  EXPECT_EQ(listed[0].job, best[0].job);

  // The table of the best 3 names both scores and lists the same soils in the same order with the
  // same scores (4 decimals).
  const Proc meas = run("match --db " + dbp.string() + " --measured " + data("pond-silt.csv") + " --rule l2 --top 3");
  ASSERT_EQ(meas.rc, 0) << meas.err;
  EXPECT_NE(meas.out.find("eq6_rel"), std::string::npos);
  EXPECT_NE(meas.out.find("l2_log"), std::string::npos);
  std::istringstream lines(meas.out);
  std::string line;
  std::vector<Score> table;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    int rank = 0;
    std::string id, job;
    double diam, k, n, porosity, eq6, l2;
    if (!(f >> rank >> id >> job >> diam >> k >> n >> porosity >> eq6 >> l2)) continue;
    EXPECT_EQ(rank, static_cast<int>(table.size()) + 1) << line;
    table.push_back({job, eq6, l2});
  }
  ASSERT_EQ(table.size(), 3u) << meas.out;
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(table[i].job, listed[i].job) << "rank " << i + 1;
    const Score* e = expected_of(table[i].job);
    ASSERT_NE(e, nullptr) << table[i].job;
    EXPECT_NEAR(table[i].eq6_rel, e->eq6_rel, 5.01e-5) << table[i].job;
    EXPECT_NEAR(table[i].l2_log, e->l2_log, 5.01e-5) << table[i].job;
  }
  // No soil left out scores better than the third listed.
  for (const auto& e : expected) {
    if (e.job != table[0].job && e.job != table[1].job && e.job != table[2].job) {
      EXPECT_GE(e.l2_log, expected_of(table[2].job)->l2_log) << e.job;
    }
  }
  EXPECT_NE(run("match --db " + (dir_ / "missing.db").string() + " --k 1 --n 1").rc, 0);
}

TEST_F(FitCommands, PlotWritesAPngOrSaysGnuplotIsMissing) {
  const fs::path png = dir_ / "lhs1.png";
  const Proc r = run("plot " + data("lhs1.csv") + " -o " + png.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string bytes = soilsweep::test::read_file(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  const std::string dat = soilsweep::test::read_file(dir_ / "lhs1.dat");
  EXPECT_NE(dat.find("mean of 15 trials"), std::string::npos);
  EXPECT_NE(soilsweep::test::read_file(dir_ / "lhs1.gp").find("pressure p [kPa]"), std::string::npos);

  const fs::path png2 = dir_ / "nognuplot.png";
  const Proc n = run("plot " + data("lhs1.csv") + " -o " + png2.string(), "SOILSWEEP_GNUPLOT=/nonexistent/gnuplot");
  EXPECT_EQ(n.rc, 2);
  EXPECT_NE(n.err.find("gnuplot not found"), std::string::npos) << n.err;
  EXPECT_FALSE(fs::exists(png2));
  EXPECT_TRUE(fs::exists(dir_ / "nognuplot.dat"));

  const fs::path dbp = make_database(dir_);
  const Proc j = run("plot --db " + dbp.string() + " --job 1 --job 2 -o " + (dir_ / "jobs.png").string());
  ASSERT_EQ(j.rc, 0) << j.err;
  EXPECT_GT(fs::file_size(dir_ / "jobs.png"), 1000u);
  EXPECT_NE(run("plot --db " + dbp.string() + " --job 99999 -o " + (dir_ / "x.png").string()).rc, 0);
}

}  // namespace
}  // namespace soilsweep::fitting
