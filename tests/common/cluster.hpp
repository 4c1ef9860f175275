#pragma once
// A real service on loopback for the integration and fault tests: a `soilsweep scheduler` process
// on two free ports, `soilsweep worker` processes, submissions through `soilsweep submit`, and
// read-only looks into the SQLite file. Heartbeats of 0.1 s and a lease grace of 2 s keep it quick.
#include <gtest/gtest.h>

#include <map>
#include <memory>

#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "processes.hpp"

namespace soilsweep::test {

inline constexpr const char* kHeartbeat = "0.1";
inline constexpr const char* kLiveness = "5";
inline constexpr const char* kLeaseGrace = "2";

// A sweep file over the tiny preset; `axes` are text-format `axes { ... }` lines.
inline std::string tiny_sweep_text(const std::string& name, const std::string& axes) {
  return "name: \"" + name + "\"\nbase_preset: \"tiny\"\n" + axes + "\n";
}

class Cluster {
 public:
  explicit Cluster(const std::string& tag) : dir(tag), worker_port(free_port()), client_port(free_port()) {
    db_path = dir / "soils.db";
  }

  std::string worker_ep() const { return "tcp://127.0.0.1:" + std::to_string(worker_port); }
  std::string client_ep() const { return "tcp://127.0.0.1:" + std::to_string(client_port); }

  void start_scheduler(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"scheduler",    "--db",          db_path,        "--bind",
                                     worker_ep(),    "--client-bind", client_ep(),    "--heartbeat",
                                     kHeartbeat,     "--liveness",    kLiveness,      "--lease-grace",
                                     kLeaseGrace,    "--stop-wait",   "2",            "--log-level",
                                     "info"};
    args.insert(args.end(), extra.begin(), extra.end());
    const std::string log = dir / ("scheduler" + std::to_string(schedulers_started++));
    scheduler = std::make_unique<Process>(args, log + ".out", log + ".err");
  }

  Process& start_worker(const std::string& id, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"worker",      "--connect", worker_ep(), "--id",        id,
                                     "--heartbeat", kHeartbeat,  "--liveness", kLiveness,    "--reconnect-initial",
                                     "0.1",         "--reconnect-max", "0.5",  "--resend",   "0.5",
                                     "--spool",     dir / ("spool-" + id),     "--log-level", "info",
                                     // a bed library of its own: the default one ($TMPDIR) outlives the test
                                     // and may hold beds of another build of the same engine version
                                     "--bed-cache", dir / ("beds-" + id)};
    args.insert(args.end(), extra.begin(), extra.end());
    const std::string log = dir / ("worker-" + id);
    workers[id] = std::make_unique<Process>(args, log + ".out", log + ".err");
    return *workers[id];
  }

  std::string write_sweep(const std::string& name, const std::string& axes) {
    const std::string p = dir / (name + ".textproto");
    write_file(p, tiny_sweep_text(name, axes));
    return p;
  }

  Ran submit(const std::string& sweep_file) {
    return run_soilsweep({"submit", sweep_file, "--scheduler", client_ep(), "--timeout", "30"}, dir.path().string(), 40);
  }

  // Read-only snapshot of the sweep's jobs (empty while the file does not exist yet).
  std::vector<db::JobRow> jobs(const std::string& sweep) {
    try {
      auto d = db::Database::open(db_path, {db::OpenMode::ReadOnly});
      return db::jobs_of_sweep(d, sweep);
    } catch (const db::Error&) {
      return {};
    }
  }
  std::vector<db::ResultView> results(const std::string& sweep) {
    auto d = db::Database::open(db_path, {db::OpenMode::ReadOnly});
    db::ResultFilter f;
    f.sweep = sweep;
    return db::query_results(d, f);
  }
  std::string sweep_state(const std::string& sweep) {
    try {
      auto d = db::Database::open(db_path, {db::OpenMode::ReadOnly});
      auto c = db::sweep_counts(d, sweep);
      return c.empty() ? "" : c[0].state;
    } catch (const db::Error&) {
      return "";
    }
  }
  bool wait_sweep_finished(const std::string& sweep, double timeout_s) {
    return wait_until([&] { return sweep_state(sweep) == "done"; }, timeout_s);
  }

  // Every job done with exactly one result (results has a primary key on job_id; count per sweep).
  void expect_all_done_once(const std::string& sweep, size_t n) {
    const auto js = jobs(sweep);
    ASSERT_EQ(js.size(), n);
    for (const auto& j : js) EXPECT_EQ(j.state, db::JobState::Done) << j.job_key << ": " << j.last_error;
    const auto rs = results(sweep);
    EXPECT_EQ(rs.size(), n);
    std::map<std::string, int> per_job;
    for (const auto& r : rs) ++per_job[r.job_key];
    for (const auto& [k, c] : per_job) EXPECT_EQ(c, 1) << k;
  }

  std::string logs() {
    std::string s = "--- scheduler ---\n" + read_file(dir / "scheduler0.err");
    for (auto& [id, w] : workers) s += "--- worker " + id + " ---\n" + w->err();
    return s;
  }

  TempDir dir;
  int worker_port, client_port;
  std::string db_path;
  std::unique_ptr<Process> scheduler;
  std::map<std::string, std::unique_ptr<Process>> workers;
  int schedulers_started = 0;
};

}  // namespace soilsweep::test
