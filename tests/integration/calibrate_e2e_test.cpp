// `soilsweep calibrate` end to end on the DEM at `tiny` fidelity: real scheduler and worker
// processes (the embedded service, and a running scheduler with its own workers), results fetched
// over the client socket; Ctrl-C in the middle leaves the database consistent and the rerun resumes
// (stored soils reused, nothing computed twice); bad input gives one-line errors and stores nothing.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include "../common/processes.hpp"

namespace soilsweep::test {
namespace {

using nlohmann::json;

const std::string kSweep = SOILSWEEP_SOURCE_DIR "/sweeps/calibrate-tiny.textproto";
// The target: p = k z^n on the 0.08 m plate, of the order of what tiny beds give (~1 MPa at 34 mm).
const std::vector<std::string> kLaw = {"--k", "30000", "--n", "1.0", "--plate", "0.08"};

std::vector<std::string> args(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

long long count(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  long long n = -1;
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
    n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(h);
  return n;
}

TEST(CalibrateE2E, EmbeddedRunResumesAfterCtrlCAndReusesEverything) {
  TempDir dir("calib");
  const std::string db = dir / "soils.db";
  const auto base = args({"calibrate", "--sweep", kSweep, "--db", db, "--workers", "2", "--initial", "3",
                          "--budget", "6", "--json", "--spool", dir / "spool", "--bed-cache", dir / "beds"},
                         kLaw);
  // Ctrl-C once the first soils are stored.
  {
    Process p(base, dir / "cut.out", dir / "cut.err");
    ASSERT_TRUE(wait_until([&] { return count(db, "SELECT COUNT(*) FROM results") >= 1; }, 120)) << p.err();
    p.kill(SIGINT);
    EXPECT_EQ(p.wait(60), 130) << p.err();
    EXPECT_NE(p.err().find("interrupted"), std::string::npos) << p.err();
  }
  const long long stored = count(db, "SELECT COUNT(*) FROM results");
  EXPECT_GE(stored, 1);
  EXPECT_EQ(count(db, "PRAGMA integrity_check") == -1, false);

  const Ran r = run_soilsweep(base, dir.path().string(), 300);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["simulations"]["reused"].get<int>(), stored) << r.out;
  EXPECT_LE(j["simulations"]["run"].get<int>(), 6);
  EXPECT_EQ(j["simulations"]["jobs_per_soil"].get<int>(), 1);
  ASSERT_FALSE(j["best"].is_null());
  EXPECT_GT(j["best"]["misfit"].get<double>(), 0.0);
  EXPECT_EQ(j["axes"].size(), 3u);
  EXPECT_EQ(j["region"]["axes"].size(), 3u);
  const long long after = count(db, "SELECT COUNT(*) FROM results");
  EXPECT_EQ(after, stored + j["simulations"]["run"].get<int>());
  EXPECT_NE(r.err.find("best misfit"), std::string::npos) << r.err;  // progress on the terminal

  // A third run: everything is in the database; nothing runs, and the answer is the same soil.
  const Ran again = run_soilsweep(base, dir.path().string(), 120);
  ASSERT_EQ(again.status, 0) << again.err;
  const json k = json::parse(again.out);
  EXPECT_EQ(count(db, "SELECT COUNT(*) FROM results"), after);
  EXPECT_EQ(k["best"]["values"], j["best"]["values"]);
  EXPECT_EQ(k["best"]["misfit"], j["best"]["misfit"]);
}

TEST(CalibrateE2E, AgainstARunningSchedulerWithItsWorkers) {
  TempDir dir("calib-remote");
  const std::string db = dir / "soils.db";
  const int wport = free_port(), cport = free_port();
  const std::string wep = "tcp://127.0.0.1:" + std::to_string(wport), cep = "tcp://127.0.0.1:" + std::to_string(cport);
  Process sched({"scheduler", "--db", db, "--bind", wep, "--client-bind", cep}, dir / "s.out", dir / "s.err");
  Process w1({"worker", "--connect", wep, "--spool", dir / "sp1", "--bed-cache", dir / "b1"}, dir / "w1.out", dir / "w1.err");
  Process w2({"worker", "--connect", wep, "--spool", dir / "sp2", "--bed-cache", dir / "b2"}, dir / "w2.out", dir / "w2.err");
  const Ran r = run_soilsweep(args({"calibrate", "--sweep", kSweep, "--scheduler", cep, "--initial", "3", "--budget", "4",
                                    "--json", "--plot", dir / "calib.png"},
                                   kLaw),
                              dir.path().string(), 300);
  ASSERT_EQ(r.status, 0) << r.err << sched.err();
  const json j = json::parse(r.out);
  EXPECT_EQ(j["simulations"]["run"].get<int>(), 4);
  EXPECT_EQ(j["evaluations"].size(), 4u);
  EXPECT_TRUE(fs::exists(dir / "calib.png"));
  sched.kill(SIGTERM);
  w1.kill(SIGTERM);
  w2.kill(SIGTERM);
  EXPECT_EQ(sched.wait(30), 0);
  // Every point is a sweep of its own; the database holds the results the report used.
  EXPECT_EQ(count(db, "SELECT COUNT(*) FROM results"), 4);
  EXPECT_EQ(count(db, "SELECT COUNT(*) FROM sweeps WHERE name LIKE 'calibrate-tiny-soil-%'"), 4);
}

TEST(CalibrateE2E, BadInputGivesOneLineErrorsAndStoresNothing) {
  TempDir dir("calib-bad");
  const std::string db = dir / "soils.db";
  auto one_line_error = [](const Ran& r, const std::string& what) {
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    std::string e = r.err;
    while (!e.empty() && e.back() == '\n') e.pop_back();
    EXPECT_EQ(e.find('\n'), std::string::npos) << r.err;
  };
  // Bekker on one plate.
  one_line_error(run_soilsweep({"calibrate", "--sweep", kSweep, "--db", db, "--kc", "50", "--kphi", "900", "--n", "1",
                                "--plates", "0.08"},
                               dir.path().string()),
                 "--plates");
  // A lattice value outside the spec's range.
  write_file(dir / "bad.textproto",
             "name: \"bad\"\nbase_preset: \"" SOILSWEEP_SOURCE_DIR "/presets/tiny.textproto\"\n"
             "axes { path: \"material.static_friction\" values: [\"0.2\", \"-0.5\"] }\n");
  one_line_error(run_soilsweep(args({"calibrate", "--sweep", dir / "bad.textproto", "--db", db}, kLaw), dir.path().string()),
                 "static_friction");
  // A measured file that is not there.
  one_line_error(run_soilsweep({"calibrate", dir / "missing.csv", "--sweep", kSweep, "--db", db}, dir.path().string()),
                 "missing.csv");
  // Neither --db nor --scheduler.
  one_line_error(run_soilsweep(args({"calibrate", "--sweep", kSweep}, kLaw), dir.path().string()), "--db");
  EXPECT_FALSE(fs::exists(db) && count(db, "SELECT COUNT(*) FROM jobs") > 0);
}

}  // namespace
}  // namespace soilsweep::test
