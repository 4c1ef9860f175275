// End to end on loopback with real processes: `soilsweep scheduler`, two `soilsweep worker`s running
// the tiny DEM job, `submit`, `status`, `query` (in a loop while the sweep writes), `export`, reuse on
// resubmission, SIGTERM of the scheduler; and the embedded `soilsweep sweep` command.
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "../common/json.hpp"
#include "../common/cluster.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep::test {
namespace {

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string l;
  while (std::getline(ss, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

// The job key of a result row of query --json ("" when the line is not a JSON object with one).
std::string job_of(const Json& row) {
  return row.is_object() && row.contains("job") && row["job"].is_string() ? row["job"].get<std::string>() : "";
}

TEST(Service, EndToEndTinySweepTwoWorkersWithConcurrentQueries) {
  Cluster c("e2e");
  c.start_scheduler();
  c.start_worker("w1");
  c.start_worker("w2");
  const std::string sweep = SOILSWEEP_SOURCE_DIR "/sweeps/tiny.textproto";
  const auto sub = c.submit(sweep);
  ASSERT_EQ(sub.status, 0) << sub.err << c.logs();
  EXPECT_NE(sub.out.find("8 jobs: 8 queued, 0 reused"), std::string::npos) << sub.out;

  // Readers while the sweep writes: every run succeeds, never "database is locked", and every row
  // it prints is complete (identical to the row the finished database holds for that job).
  std::atomic<bool> finished{false};
  std::vector<Json> seen;
  std::string problems;
  int runs = 0;
  int mid_sweep_runs = 0;  // queries that saw some but not all of the 8 rows: the sweep was writing
  size_t max_rows = 0;
  std::thread reader([&] {
    while (!finished.load()) {
      const auto r = run_soilsweep({"query", "--db", c.db_path, "--json"}, c.dir.path().string(), 30);
      ++runs;
      if (r.status != 0 || r.err.find("locked") != std::string::npos) problems += "status " + std::to_string(r.status) + ": " + r.err;
      const auto ls = parse_json_lines(r.out);
      if (ls.size() < max_rows) problems += "row count went down\n";
      max_rows = std::max(max_rows, ls.size());
      if (!ls.empty() && ls.size() < 8) ++mid_sweep_runs;
      seen.insert(seen.end(), ls.begin(), ls.end());
    }
  });
  const bool done = c.wait_sweep_finished("tiny", 150);
  finished = true;
  reader.join();
  ASSERT_TRUE(done) << c.logs();
  c.expect_all_done_once("tiny", 8);
  EXPECT_GE(runs, 3);
  // Without a query between the first and the last stored row, the row comparison below would only
  // compare the finished database with itself.
  EXPECT_GE(mid_sweep_runs, 1) << runs << " queries, none saw a partly written sweep";
  EXPECT_EQ(problems, "");

  const auto final_q = run_soilsweep({"query", "--db", c.db_path, "--json"}, c.dir.path().string());
  ASSERT_EQ(final_q.status, 0) << final_q.err;
  std::map<std::string, Json> final_rows;
  for (const auto& l : parse_json_lines(final_q.out)) final_rows[job_of(l)] = l;
  ASSERT_EQ(final_rows.size(), 8u);
  for (const auto& l : seen) EXPECT_EQ(l, final_rows[job_of(l)]) << "partial or changed row seen while writing";
  for (const auto& [job, l] : final_rows) {
    for (const char* f : {"static_friction", "pull_off_force_n", "precompression_m", "diameter_m", "k_kN_per_m_n2", "n",
                          "porosity", "r2"})
      EXPECT_TRUE(l.contains(f)) << f << " missing in " << l;
  }

  // Stored values are what the workers computed: the stored JobResult, the result columns and the
  // curve agree, and running a job again here (same spec, seed and thread count) gives the same bits.
  auto d = db::Database::open(c.db_path, {db::OpenMode::ReadOnly});
  const auto rows = c.results("tiny");
  for (const auto& r : rows) {
    const auto pb = db::stored_result(d, r.job_id);
    ASSERT_TRUE(pb);
    EXPECT_EQ(pb->job_key(), r.job_key);
    EXPECT_EQ(pb->fit().k_si(), r.k_si);
    EXPECT_EQ(pb->fit().n(), r.n);
    EXPECT_EQ(pb->porosity(), r.porosity);
    const auto cv = db::curve(d, r.job_id);
    ASSERT_EQ(static_cast<int>(cv.size()), pb->trace_size());
    for (size_t i = 0; i < cv.size(); ++i) EXPECT_EQ(cv[i].pressure_pa(), pb->trace(static_cast<int>(i)).pressure_pa());
    EXPECT_TRUE(r.fit_ok) << r.job_key;
    EXPECT_GT(r.k_si, 0);
    EXPECT_GT(r.porosity, 0.2);
    EXPECT_LT(r.porosity, 0.8);
  }
  const auto job0 = db::find_job(d, rows.front().job_key);
  v1::JobSpec js;
  js.set_job_key(job0->job_key);
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(job0->spec_text, js.mutable_spec()));
  worker::DemJobRunner runner;
  std::atomic<bool> cancel{false};
  dem::Progress progress;
  const auto again = runner.run(js, {1, &cancel, &progress});
  ASSERT_EQ(again.kind, worker::RunOutcome::Kind::Done) << again.error;
  EXPECT_EQ(again.result.fit().k_si(), rows.front().k_si);
  EXPECT_EQ(again.result.fit().n(), rows.front().n);
  EXPECT_EQ(again.result.porosity(), rows.front().porosity);

  // status --json: counts per state.
  const auto st = run_soilsweep({"status", "tiny", "--scheduler", c.client_ep(), "--json"}, c.dir.path().string());
  ASSERT_EQ(st.status, 0) << st.err;
  const Json sj = parse_json(st.out);
  bool tiny_done = false;  // the sweep's counts, in this order: name, state, total, queued, leased, done
  for (const auto& w : sj.value("sweeps", Json::array())) {
    std::vector<std::string> keys;
    for (auto it = w.begin(); it != w.end(); ++it) keys.push_back(it.key());
    const std::vector<std::string> first(keys.begin(), keys.begin() + std::min<size_t>(6, keys.size()));
    tiny_done |= first == std::vector<std::string>{"name", "state", "total", "queued", "leased", "done"} &&
                 w["name"] == "tiny" && w["state"] == "done" && w["total"] == 8 && w["queued"] == 0 && w["leased"] == 0 &&
                 w["done"] == 8;
  }
  EXPECT_TRUE(tiny_done) << st.out;

  // query filters and units: k in kN/m^(n+2).
  const double k_kn = rows.front().k_si * 1e-3;
  const auto qf = run_soilsweep({"query", "--db", c.db_path, "--json", "--friction", "0.4", "--diameter", "0.06"},
                                c.dir.path().string());
  EXPECT_EQ(parse_json_lines(qf.out).size(), 2u) << qf.out;
  const auto qk = run_soilsweep({"query", "--db", c.db_path, "--csv", "--k-min", std::to_string(k_kn * 0.999999),
                                 "--k-max", std::to_string(k_kn * 1.000001)},
                                c.dir.path().string());
  EXPECT_GE(lines(qk.out).size(), 2u) << qk.out;  // header + at least that job

  // export: results and curves.
  const auto ej = run_soilsweep({"export", "--db", c.db_path, "--format", "json"}, c.dir.path().string());
  ASSERT_EQ(ej.status, 0) << ej.err;
  const Json ex = parse_json(ej.out);
  bool curve_with_t = false;  // a row's curve: a list of points, the first key of a point t_s
  for (const auto& row : ex.is_array() ? ex : Json::array())
    if (row.contains("curve") && row["curve"].is_array() && !row["curve"].empty() && row["curve"][0].is_object() &&
        !row["curve"][0].empty() && row["curve"][0].begin().key() == "t_s")
      curve_with_t = true;
  EXPECT_TRUE(curve_with_t) << ej.out.substr(0, 2000);
  const auto ec = run_soilsweep({"export", "--db", c.db_path, "--format", "csv", "--curves"}, c.dir.path().string());
  size_t points = 0;
  for (const auto& r : rows) points += db::curve(d, r.job_id).size();
  EXPECT_EQ(lines(ec.out).size(), points + 1);

  // Re-submitting the same sweep computes nothing and says so.
  const auto again_sub = c.submit(sweep);
  EXPECT_NE(again_sub.out.find("8 jobs: 0 queued, 8 reused"), std::string::npos) << again_sub.out;

  // SIGTERM: the scheduler stops in bounded time and leaves the file consistent.
  c.scheduler->kill(SIGTERM);
  EXPECT_EQ(c.scheduler->wait(10), 0) << c.logs();
  auto rw = db::Database::open(c.db_path);
  auto ic = rw.prepare("PRAGMA integrity_check");
  ASSERT_TRUE(ic.step());
  EXPECT_EQ(ic.text(0), "ok");
  for (auto& [id, w] : c.workers) w->kill(SIGTERM);
  for (auto& [id, w] : c.workers) EXPECT_EQ(w->wait(10), 0) << id;
}

TEST(Service, EmbeddedSweepCommandRunsToTheEndAndReusesResults) {
  TempDir dir("embedded");
  const std::string sweep = dir / "two.textproto";
  write_file(sweep, tiny_sweep_text("two", "axes { path: \"material.static_friction\" values: [\"0.3\", \"0.5\"] }"));
  const std::string db = dir / "soils.db";
  const std::vector<std::string> args = {"sweep", sweep, "--workers", "2", "--db", db, "--heartbeat", "0.1", "--bed-cache", dir / "beds"};
  const auto r = run_soilsweep(args, dir.path().string(), 120);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("k kN/m^(n+2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sweep 'two': 2 jobs: 2 done, 0 failed, 0 cancelled"), std::string::npos) << r.out;
  const auto again = run_soilsweep(args, dir.path().string(), 60);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find("2 reused"), std::string::npos) << again.err;
  // A bad sweep file is one line naming the file, and a non-zero exit.
  write_file(dir / "bad.textproto", "name: \"bad\"\nbase_preset: \"tiny\"\naxes { path: \"material.no_such\" values: [\"1\"] }\n");
  const auto bad = run_soilsweep({"sweep", dir / "bad.textproto", "--workers", "1", "--db", db}, dir.path().string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("bad.textproto"), std::string::npos) << bad.err;
}

TEST(Service, ClientsReportAnUnreachableScheduler) {
  TempDir dir("client");
  const auto r = run_soilsweep({"status", "--scheduler", "tcp://127.0.0.1:" + std::to_string(free_port()), "--timeout", "1"},
                               dir.path().string(), 60);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("no reply from the scheduler"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace soilsweep::test
