// The worker daemon's stop rules against an in-process broker (real ZeroMQ on loopback, real SQLite):
// SIGTERM hands the job back at once, --drain finishes it first, --until-empty exits when idle.
// The job code sits behind JobRunner, so these tests control when a job ends.
#include <gtest/gtest.h>

#include <thread>

#include "../common/fixtures.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/scheduler/broker.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/worker/daemon.hpp"
#include "../common/processes.hpp"

namespace soilsweep::test {
namespace {

// Runs until the daemon cancels it or the test releases it.
class HeldRunner final : public worker::JobRunner {
 public:
  worker::RunOutcome run(const v1::JobSpec& job, const worker::RunContext& ctx) override {
    started = true;
    while (!ctx.cancel->load() && !release.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    worker::RunOutcome o;
    if (release) {
      o.kind = worker::RunOutcome::Kind::Done;
      o.result = result_for(job.job_key(), 0).result();
    } else {
      o.kind = worker::RunOutcome::Kind::Cancelled;
    }
    return o;
  }
  std::string engine_version() const override { return "held-runner"; }
  std::atomic<bool> started{false}, release{false};
};

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg.db_path = dir / "soils.db";
    cfg.worker_endpoint = "tcp://127.0.0.1:*";
    cfg.client_endpoint = "tcp://127.0.0.1:*";
    cfg.heartbeat_interval_s = 0.05;
    cfg.lease_grace_s = 30;
    cfg.engine_version = runner.engine_version();
    broker = std::make_unique<scheduler::Broker>(cfg);
    broker_thread = std::thread([this] { broker->run(stop); });
    v1::ClientRequest req;
    *req.mutable_submit() = tiny_submission("d", {"0.5"});
    scheduler::call_scheduler(broker->client_endpoint(), req);
    opt.endpoint = broker->worker_endpoint();
    opt.heartbeat_interval_s = 0.05;
    opt.spool_dir = dir / "spool";
    opt.worker_id = "w-test";
  }
  void TearDown() override {
    stop = true;
    broker_thread.join();
  }
  db::JobRow job() {
    auto d = db::Database::open(cfg.db_path, {db::OpenMode::ReadOnly});
    return db::jobs_of_sweep(d, "d").at(0);
  }
  // True once the broker's status lists this worker as draining.
  bool broker_sees_draining() {
    v1::ClientRequest req;
    req.mutable_status();
    const auto reply = scheduler::call_scheduler(broker->client_endpoint(), req, 2);
    for (const auto& w : reply.status().workers())
      if (w.worker_id() == opt.worker_id) return w.draining();
    return false;
  }
  void start_worker() {
    worker_thread = std::thread([this] { rc = worker::run_worker(opt, runner, signals); });
  }

  TempDir dir{"daemon"};
  scheduler::Config cfg;
  std::unique_ptr<scheduler::Broker> broker;
  std::atomic<bool> stop{false};
  std::thread broker_thread, worker_thread;
  HeldRunner runner;
  worker::Options opt;
  std::atomic<int> signals{0};
  int rc = -1;
};

// The stop request as the SIGTERM handler delivers it (the counter it increments); the signal itself
// reaching a busy worker process is Faults.G_SigtermToABusyWorkerProcessHandsItsJobBack.
TEST_F(DaemonTest, StopRequestHandsTheJobBackAtOnce) {
  start_worker();
  ASSERT_TRUE(wait_until([&] { return runner.started.load(); }, 10));
  ASSERT_TRUE(wait_until([&] { return job().state == db::JobState::Leased; }, 5));
  const double t0 = mono_s();
  signals = 1;
  worker_thread.join();
  EXPECT_LT(mono_s() - t0, 3.0);
  EXPECT_EQ(rc, 0);
  ASSERT_TRUE(wait_until([&] { return job().state == db::JobState::Queued; }, 5));
  const auto j = job();
  EXPECT_EQ(j.attempts, 0);  // a hand-back is not a failed attempt
  EXPECT_NE(j.last_error.find("handed back"), std::string::npos) << j.last_error;
}

TEST_F(DaemonTest, DrainFinishesTheJobAndGetsItsResultStored) {
  opt.drain = true;
  start_worker();
  ASSERT_TRUE(wait_until([&] { return runner.started.load(); }, 10));
  signals = 1;
  // The state to wait for is "the scheduler knows this worker drains" (its next heartbeat says so),
  // not a time: only after it may a hand-back have happened.
  ASSERT_TRUE(wait_until([&] { return broker_sees_draining(); }, 10)) << "the worker never reported draining";
  EXPECT_EQ(job().state, db::JobState::Leased);  // still running: draining does not hand back
  runner.release = true;
  worker_thread.join();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(job().state, db::JobState::Done);  // acknowledged (so committed) before the worker left
  EXPECT_TRUE(std::filesystem::is_empty(opt.spool_dir));
}

TEST_F(DaemonTest, UntilEmptyExitsWhenTheQueueIsEmpty) {
  opt.until_empty = true;
  runner.release = true;
  start_worker();
  worker_thread.join();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(job().state, db::JobState::Done);
}

}  // namespace
}  // namespace soilsweep::test
