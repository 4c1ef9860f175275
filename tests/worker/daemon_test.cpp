// The worker daemon's stop rules against an in-process broker (real ZeroMQ on loopback, real SQLite):
// SIGTERM hands the job back at once, --drain finishes it first, --until-empty exits when idle but not
// before a killed worker's lease has come back (UntilEmptyRace: a scripted worker dies on a known beat).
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
#include "soilsweep/proto/protocol.hpp"
#include <zmq.hpp>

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
    cfg.heartbeat_interval_s = heartbeat_s;
    cfg.lease_grace_s = lease_grace_s;
    cfg.engine_version = runner.engine_version();
    broker = std::make_unique<scheduler::Broker>(cfg);
    broker_thread = std::thread([this] { broker->run(stop); });
    v1::ClientRequest req;
    *req.mutable_submit() = tiny_submission("d", {"0.5"});
    scheduler::call_scheduler(broker->client_endpoint(), req);
    opt.endpoint = broker->worker_endpoint();
    opt.heartbeat_interval_s = heartbeat_s;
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

  double heartbeat_s = 0.05, lease_grace_s = 30;  // set before SetUp by a derived fixture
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

// A worker that takes the job and then dies as kill -9 leaves it: silent, the lease still held. It
// speaks the protocol on its own DEALER socket, so the test knows when the scheduler's heartbeats come.
class DyingWorker {
 public:
  explicit DyingWorker(const std::string& endpoint) : sock_(ctx_, zmq::socket_type::dealer) {
    sock_.set(zmq::sockopt::linger, 0);
    sock_.connect(endpoint);
    v1::WorkerMessage m;
    m.mutable_hello()->set_slots(1);
    m.mutable_hello()->set_threads(1);
    m.mutable_hello()->set_host("test");
    m.mutable_hello()->set_engine_version("held-runner");
    send(m);
  }
  // Waits for the next scheduler message (true) or timeout_s; keeps the lease of an Assign.
  bool receive(double timeout_s, v1::SchedulerMessage& out) {
    zmq::pollitem_t item{sock_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)));
    zmq::message_t msg;
    if (!(item.revents & ZMQ_POLLIN) || !sock_.recv(msg, zmq::recv_flags::dontwait)) return false;
    if (!protocol::decode(msg.to_string_view(), out).empty()) return false;
    if (out.has_assign()) {
      key_ = out.assign().job().job_key();
      token_ = out.assign().lease_token();
    }
    return true;
  }
  // The next scheduler heartbeat, answered with this worker's own (the lease in it): so the scheduler
  // last heard from it right then.
  bool next_heartbeat(double timeout_s) {
    const double until = mono_s() + timeout_s;
    v1::SchedulerMessage m;
    while (mono_s() < until) {
      if (!receive(until - mono_s(), m) || !m.has_heartbeat()) continue;
      v1::WorkerMessage hb;
      hb.mutable_heartbeat()->set_slots(1);
      hb.mutable_heartbeat()->set_threads(1);
      if (!key_.empty()) {
        auto* lp = hb.mutable_heartbeat()->add_leases();
        lp->set_job_key(key_);
        lp->set_lease_token(token_);
      }
      send(hb);
      return true;
    }
    return false;
  }
  bool holds_lease() const { return !key_.empty(); }
  void die() { sock_.close(); }  // linger 0: gone at once, nothing handed back

 private:
  void send(v1::WorkerMessage m) {
    m.set_worker_id("victim");
    const std::string bytes = protocol::encode(m);
    sock_.send(zmq::buffer(bytes), zmq::send_flags::none);
  }
  zmq::context_t ctx_{1};
  zmq::socket_t sock_;
  std::string key_;
  std::uint64_t token_ = 0;
};

class UntilEmptyRace : public DaemonTest {
 protected:
  UntilEmptyRace() {
    heartbeat_s = 0.2;     // long against the test's own latency (ms), so the phase below holds
    lease_grace_s = 1.5;   // the killed worker's job comes back within the test
  }
};

// The race slurm_forms met in CI: the --until-empty worker's first idle heartbeat ("0 queued": the
// only job is leased to the other worker) comes just before that worker is killed. The scheduler
// counts the silent worker's lease as queued only from the first tick 1.5 beats after it last heard
// from it, two ticks after the kill here; a worker that left after two idle beats left at the tick
// between, and nobody ran the job once it was re-queued. It must stay, run it, and then leave.
TEST_F(UntilEmptyRace, AWorkerKilledJustAfterAnIdleBeatIsNotLeftBehind) {
  DyingWorker victim(broker->worker_endpoint());
  ASSERT_TRUE(wait_until(
      [&] {
        v1::SchedulerMessage m;
        victim.receive(0.05, m);
        return victim.holds_lease();
      },
      10))
      << "the scripted worker got no lease";
  opt.until_empty = true;
  runner.release = true;
  start_worker();
  // Once the scheduler lists the survivor, its next heartbeat (idle: nothing queued) reaches both; the
  // victim answers it and dies right after, so its last heartbeat is that tick's.
  bool joined = false;
  for (int beat = 0; beat < 50 && !joined; ++beat) {
    ASSERT_TRUE(victim.next_heartbeat(5)) << "no scheduler heartbeat";
    v1::ClientRequest req;
    req.mutable_status();
    const auto reply = scheduler::call_scheduler(broker->client_endpoint(), req, 2);
    for (const auto& w : reply.status().workers()) joined = joined || w.worker_id() == opt.worker_id;
  }
  ASSERT_TRUE(joined) << "the --until-empty worker never joined";
  ASSERT_TRUE(victim.next_heartbeat(5));
  victim.die();
  // The survivor must wait for the lease to come back (1.5 s grace), run the job and only then leave.
  worker_thread.join();
  EXPECT_EQ(rc, 0);
  const db::JobRow j = job();
  EXPECT_EQ(j.state, db::JobState::Done) << "the --until-empty worker left the killed worker's job behind";
  EXPECT_EQ(j.worker_id, opt.worker_id);
}

}  // namespace
}  // namespace soilsweep::test
