// Several "nodes" on one machine: the scheduler on 127.0.0.2 and workers connecting from 127.0.0.3,
// 127.0.0.4 and 127.0.0.5 (Linux routes all of 127/8 to lo), all separate `soilsweep` processes, with
// CURVE on. Checks (a) the tiny sweep completes across them, (b) a worker whose key is not in the
// allow-list is refused and gets no job, (c) a client without (or with an unknown) key can neither
// submit nor cancel, (d) kill -9 of every worker of one node mid-sweep loses nothing. Plus the
// loopback-only rule without keys, `health`, and `backup` while the sweep writes.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <map>
#include <set>

#include "deploy_util.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/transport/curve_keys.hpp"

namespace soilsweep::test {
namespace {

namespace curve = transport::curve;
using namespace std::chrono_literals;

const std::string kSched = "127.0.0.2";

// Rows of a one-column query on a database, read-only (the scheduler may be writing).
std::vector<std::string> column(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<std::string> out;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 10000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
      while (sqlite3_step(st) == SQLITE_ROW) {
        const auto* t = sqlite3_column_text(st, 0);
        out.emplace_back(t ? reinterpret_cast<const char*>(t) : "NULL");
      }
    }
    sqlite3_finalize(st);
  }
  sqlite3_close_v2(db);
  return out;
}

// Local IPv4 addresses of the established TCP connections to host:port (from /proc/net/tcp).
std::set<std::string> peers_of(const std::string& host, int port) {
  in_addr a{};
  inet_pton(AF_INET, host.c_str(), &a);
  char want[32];
  std::snprintf(want, sizeof want, "%08X:%04X", a.s_addr, port);
  std::set<std::string> out;
  std::istringstream in(slurp("/proc/net/tcp"));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string sl, local, remote, state;
    f >> sl >> local >> remote >> state;
    if (remote != want || state != "01") continue;  // 01 = ESTABLISHED
    in_addr l{};
    l.s_addr = static_cast<in_addr_t>(std::stoul(local.substr(0, 8), nullptr, 16));
    char buf[INET_ADDRSTRLEN];
    out.insert(inet_ntop(AF_INET, &l, buf, sizeof buf));
  }
  return out;
}

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    keys_ = dir_ / "keys";
    allow_ = dir_ / "allow";
    std::filesystem::create_directories(keys_);
    std::filesystem::create_directories(allow_);
    for (const char* name : {"scheduler", "node1", "node2", "node3", "client", "rogue"}) {
      std::string out;
      ASSERT_EQ(run(kBin + " keygen " + keys_ + "/" + name, &out), 0) << out;
      if (std::string(name) != "scheduler" && std::string(name) != "rogue")
        std::filesystem::copy_file(keys_ + "/" + name + ".key", allow_ + "/" + name + ".key");
    }
    worker_port_ = free_port(kSched);
    client_port_ = free_port(kSched);
    client_ep_ = "tcp://" + kSched + ":" + std::to_string(client_port_);
    client_keys_ = curve::load_client_keys({keys_ + "/client.key_secret", keys_ + "/scheduler.key"});
  }

  std::vector<std::string> curve_client(const std::string& name) const {
    return {"--curve-secret", keys_ + "/" + name + ".key_secret", "--curve-server-key", keys_ + "/scheduler.key"};
  }
  std::string client_flags(const std::string& name) const {
    std::string s;
    for (const auto& a : curve_client(name)) s += " " + a;
    return s;
  }

  std::unique_ptr<Process> start_scheduler() {
    return std::make_unique<Process>(
        std::vector<std::string>{"scheduler", "--db", dir_ / "soils.db", "--bind",
                                 "tcp://" + kSched + ":" + std::to_string(worker_port_), "--client-bind", client_ep_,
                                 "--curve-secret", keys_ + "/scheduler.key_secret", "--curve-allow", allow_,
                                 "--heartbeat", "0.25", "--liveness", "4", "--lease-grace", "1"},
        dir_ / "scheduler.log");
  }

  // A worker on "node" `ip` (its connections leave from that address), key `key`.
  std::unique_ptr<Process> start_worker(const std::string& id, const std::string& ip, const std::string& key) {
    std::vector<std::string> args{"worker",
                                  "--connect",
                                  "tcp://" + ip + ":0;" + kSched + ":" + std::to_string(worker_port_),
                                  "--id",
                                  id,
                                  "--threads",
                                  "1",
                                  "--heartbeat",
                                  "0.25",
                                  "--liveness",
                                  "4",
                                  "--reconnect-initial",
                                  "0.2",
                                  "--reconnect-max",
                                  "1",
                                  "--spool",
                                  dir_ / ("spool-" + id),
                                  "--bed-cache",
                                  dir_ / ("beds-" + id)};
    for (const auto& a : curve_client(key)) args.push_back(a);
    return std::make_unique<Process>(args, dir_ / (id + ".log"));
  }

  v1::StatusReply status() {
    v1::ClientRequest req;
    req.mutable_status();
    return scheduler::call_scheduler(client_ep_, req, 5.0, client_keys_).status();
  }

  TempDir dir_;
  std::string keys_, allow_, client_ep_;
  int worker_port_ = 0, client_port_ = 0;
  curve::ClientKeys client_keys_;
};

TEST_F(MultiHost, CurveSweepAcrossThreeNodesSurvivesLosingOne) {
  auto sched = start_scheduler();
  std::string out;
  ASSERT_TRUE(eventually([&] { return run(kBin + " health --timeout 1 --scheduler " + client_ep_ + client_flags("client")) == 0; },
                         20s))
      << sched->log();
  ASSERT_EQ(run(kBin + " health --scheduler " + client_ep_ + client_flags("client"), &out), 0) << out;
  EXPECT_NE(out.find("ok: scheduler"), std::string::npos) << out;

  // (c) Clients without an admitted key cannot submit: no keys, an unknown key, a wrong server key.
  const std::string sweep = kSource + "/sweeps/tiny.textproto";
  const std::string submit = kBin + " submit " + sweep + " --timeout 2 --scheduler " + client_ep_;
  EXPECT_NE(run(submit, &out), 0) << out;
  EXPECT_NE(run(submit + client_flags("rogue"), &out), 0) << out;
  EXPECT_NE(run(submit + " --curve-secret " + keys_ + "/client.key_secret --curve-server-key " + keys_ + "/node1.key",
                &out),
            0)
      << out;
  EXPECT_NE(run(kBin + " health --timeout 1 --scheduler " + client_ep_, &out), 0) << out;
  EXPECT_EQ(status().sweeps_size(), 0) << "a refused client's sweep arrived";

  // (b) A worker whose key is not in the allow-list, from its own "node".
  auto rogue = start_worker("rogue-w", "127.0.0.6", "rogue");
  // The nodes: one worker on node 1 and node 2, two on node 3.
  std::map<std::string, std::unique_ptr<Process>> workers;
  workers["node1-w"] = start_worker("node1-w", "127.0.0.3", "node1");
  workers["node2-w"] = start_worker("node2-w", "127.0.0.4", "node2");
  workers["node3-a"] = start_worker("node3-a", "127.0.0.5", "node3");
  workers["node3-b"] = start_worker("node3-b", "127.0.0.5", "node3");
  ASSERT_TRUE(eventually([&] { return status().workers_size() >= 4; }, 20s)) << sched->log();
  const auto from = peers_of(kSched, worker_port_);
  for (const char* ip : {"127.0.0.3", "127.0.0.4", "127.0.0.5"}) EXPECT_TRUE(from.count(ip)) << "no connection from " << ip;

  ASSERT_EQ(run(kBin + " submit " + sweep + " --scheduler " + client_ep_ + client_flags("client"), &out), 0) << out;

  // (d) Once both node-3 workers hold a lease, kill the whole node (kill -9, mid-job).
  std::set<std::string> held_by_node3;
  std::set<std::string> seen_workers;
  ASSERT_TRUE(eventually(
      [&] {
        held_by_node3.clear();
        int holders = 0;
        const auto st = status();  // (a range-for over status().workers() would use a dead temporary)
        for (const auto& w : st.workers()) {
          seen_workers.insert(w.worker_id());
          if (w.worker_id().rfind("node3-", 0) == 0 && w.leases() > 0) {
            ++holders;
            for (const auto& p : w.progress()) held_by_node3.insert(p.job_key());
          }
        }
        return holders == 2;
      },
      60s))
      << sched->log();
  workers["node3-a"]->kill(SIGKILL);
  workers["node3-b"]->kill(SIGKILL);
  EXPECT_EQ(workers["node3-a"]->wait(), 128 + SIGKILL);
  EXPECT_EQ(workers["node3-b"]->wait(), 128 + SIGKILL);

  // (c) A keyless client cannot cancel the running sweep either.
  EXPECT_NE(run(kBin + " cancel tiny --timeout 2 --scheduler " + client_ep_, &out), 0) << out;
  // backup while the sweep writes: a consistent copy the query command reads.
  ASSERT_EQ(run(kBin + " backup --db " + (dir_ / "soils.db") + " --out " + (dir_ / "mid.db"), &out), 0) << out;
  EXPECT_EQ(run(kBin + " query --db " + (dir_ / "mid.db") + " --json", &out), 0) << out;

  // (a) The sweep completes on the two remaining nodes.
  bool done = eventually(
      [&] {
        const auto st = status();
        for (const auto& w : st.workers()) seen_workers.insert(w.worker_id());
        return st.sweeps_size() == 1 && st.sweeps(0).state() == "done";
      },
      150s);
  ASSERT_TRUE(done) << sched->log();
  const auto st = status();
  EXPECT_EQ(st.sweeps(0).done(), 8);
  EXPECT_EQ(st.sweeps(0).failed(), 0);
  EXPECT_EQ(st.sweeps(0).cancelled(), 0);

  const std::string db = dir_ / "soils.db";
  EXPECT_EQ(column(db, "SELECT count(*) FROM jobs")[0], "8");
  EXPECT_EQ(column(db, "SELECT count(*) FROM jobs WHERE state = 'done'")[0], "8");
  EXPECT_EQ(column(db, "SELECT count(*) FROM results")[0], "8");
  EXPECT_EQ(column(db, "SELECT count(*) FROM jobs j LEFT JOIN results r ON r.job_id = j.id WHERE r.job_id IS NULL")[0],
            "0");
  // Every job node 3 held when it died has its result, from whoever finished it.
  for (const auto& key : held_by_node3) {
    EXPECT_EQ(column(db, "SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.job_key = '" + key + "'")[0],
              "1")
        << key;
  }
  const auto producers = column(db, "SELECT DISTINCT worker_id FROM results");
  const std::set<std::string> by(producers.begin(), producers.end());
  EXPECT_TRUE(by.count("node1-w") && by.count("node2-w")) << "results not spread over the nodes";
  // (b) The rogue worker never appeared to the scheduler and never held or finished a job.
  EXPECT_FALSE(seen_workers.count("rogue-w"));
  EXPECT_FALSE(by.count("rogue-w"));
  EXPECT_EQ(column(db, "SELECT count(*) FROM jobs WHERE worker_id = 'rogue-w'")[0], "0");
  EXPECT_TRUE(rogue->running()) << "the refused worker should still be knocking";
  EXPECT_NE(sched->log().find("refused a peer from 127.0.0.6"), std::string::npos) << sched->log();

  for (auto& [id, w] : workers) w->kill(SIGTERM);
  rogue->kill(SIGTERM);
  sched->kill(SIGTERM);
  EXPECT_EQ(sched->wait(), 0) << sched->log();
}

TEST_F(MultiHost, WithoutKeysTheSchedulerBindsLoopbackOnly) {
  const int wp = free_port("127.0.0.1"), cp = free_port("127.0.0.1");
  Process sched({"scheduler", "--db", dir_ / "plain.db", "--bind", "tcp://*:" + std::to_string(wp), "--client-bind",
                 "tcp://*:" + std::to_string(cp)},
                dir_ / "plain.log");
  std::string out;
  ASSERT_TRUE(eventually(
      [&] { return run(kBin + " health --timeout 1 --scheduler tcp://127.0.0.1:" + std::to_string(cp), &out) == 0; }, 20s))
      << sched.log();
  EXPECT_NE(sched.log().find("binding tcp://127.0.0.1:" + std::to_string(wp) + " instead of tcp://*:"), std::string::npos)
      << sched.log();
  // Not reachable on another address of the host, although --bind said "*".
  EXPECT_NE(run(kBin + " health --timeout 1 --scheduler tcp://127.0.0.2:" + std::to_string(cp), &out), 0) << out;
  sched.kill(SIGTERM);
  EXPECT_EQ(sched.wait(), 0);

  // Half a CURVE configuration is a user error, not a silently open scheduler.
  Process half({"scheduler", "--db", dir_ / "half.db", "--bind", "tcp://127.0.0.1:" + std::to_string(wp), "--client-bind",
                "tcp://127.0.0.1:" + std::to_string(cp), "--curve-secret", keys_ + "/scheduler.key_secret"},
               dir_ / "half.log");
  EXPECT_NE(half.wait(), 0);
  EXPECT_NE(half.log().find("--curve-allow"), std::string::npos) << half.log();
  // Nothing listening: health fails within its timeout.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(run(kBin + " health --timeout 1 --scheduler tcp://127.0.0.1:" + std::to_string(cp), &out), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
}

}  // namespace
}  // namespace soilsweep::test
