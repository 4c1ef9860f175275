// Fault tests with real processes on loopback. Each ends with every job done (or, for the failing
// spec, failed) and exactly one result per done job:
//  (a) kill -9 of one of two workers in the middle of a job
//  (b) kill -9 of the scheduler mid-sweep, restarted on the same database
//  (c) a worker that sends the same result twice (and one with a stale token)
//  (d) a peer that sends garbage and well-formed messages for unknown jobs
//  (f) a frame one byte above --max-message-bytes (dropped with its connection) and one at it (read)
//  (g) a real SIGTERM to a worker process in the middle of a DEM job: it hands the job back and exits
//  (e) a job whose spec blows up the integrator every time
#include <gtest/gtest.h>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include <cstring>
#include <functional>
#include <map>
#include <set>

#include "../common/cluster.hpp"
#include "soilsweep/proto/protocol.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep::test {
namespace {

const char* kFourJobs =
    "axes { path: \"material.static_friction\" values: [\"0.3\", \"0.5\"] }\n"
    "axes { path: \"bevameter.diameter_m\" values: [\"0.06\", \"0.08\"] }";
const char* kTwoJobs = "axes { path: \"material.static_friction\" values: [\"0.35\", \"0.55\"] }";

// A hand-driven worker peer in the test process (DEALER, the real protocol).
class Peer {
 public:
  explicit Peer(const std::string& endpoint, const std::string& id = "peer") : id_(id), sock_(ctx_, zmq::socket_type::dealer) {
    sock_.set(zmq::sockopt::linger, 0);
    sock_.connect(endpoint);
  }
  void send_raw(const std::string& bytes) { sock_.send(zmq::buffer(bytes), zmq::send_flags::none); }
  void send(v1::WorkerMessage m) {
    m.set_worker_id(id_);
    send_raw(protocol::encode(m));
  }
  void hello(int slots) {
    v1::WorkerMessage m;
    m.mutable_hello()->set_slots(slots);
    m.mutable_hello()->set_threads(1);
    m.mutable_hello()->set_engine_version(dem::engine_version());
    send(m);
  }
  // Next scheduler message that is not a heartbeat, or nullopt after timeout_s.
  std::optional<v1::SchedulerMessage> next(double timeout_s, std::string* raw = nullptr) {
    const double until = mono_s() + timeout_s;
    while (mono_s() < until) {
      zmq::pollitem_t it{sock_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&it, 1, std::chrono::milliseconds(50));
      if (!(it.revents & ZMQ_POLLIN)) continue;
      zmq::message_t msg;
      (void)sock_.recv(msg);
      v1::SchedulerMessage m;
      if (!protocol::decode(msg.to_string_view(), m).empty() || m.has_heartbeat()) continue;
      if (raw) *raw = msg.to_string();
      return m;
    }
    return std::nullopt;
  }

 private:
  std::string id_;
  zmq::context_t ctx_{1};
  zmq::socket_t sock_;
};

TEST(Faults, A_KillNineOfAWorkerMidJob) {
  Cluster c("fault-a");
  c.start_scheduler();
  c.start_worker("wa");
  c.start_worker("wb");
  ASSERT_EQ(c.submit(c.write_sweep("a", kFourJobs)).status, 0) << c.logs();
  // Wait until wa is inside a job, then kill it without warning.
  std::string victim_job;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& j : c.jobs("a"))
          if (j.state == db::JobState::Leased && j.worker_id == "wa") victim_job = j.job_key;
        return !victim_job.empty();
      },
      60))
      << c.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c.workers["wa"]->kill(SIGKILL);
  ASSERT_TRUE(c.wait_sweep_finished("a", 150)) << c.logs();
  c.expect_all_done_once("a", 4);
  for (const auto& j : c.jobs("a")) {
    if (j.job_key != victim_job) continue;
    EXPECT_EQ(j.worker_id, "wb");  // re-run by the survivor after the lease grace
    EXPECT_EQ(j.attempts, 2);
  }
  EXPECT_NE(read_file(c.dir / "scheduler0.err").find("lost"), std::string::npos);
}

TEST(Faults, B_KillNineOfTheSchedulerMidSweepThenRestart) {
  Cluster c("fault-b");
  c.start_scheduler();
  c.start_worker("w1");
  c.start_worker("w2");
  ASSERT_EQ(c.submit(c.write_sweep("b", kFourJobs)).status, 0) << c.logs();
  // Kill it once a result is stored and other jobs are still running.
  std::map<std::string, db::JobRow> done_before;
  ASSERT_TRUE(wait_until(
      [&] {
        int done = 0, leased = 0;
        for (const auto& j : c.jobs("b")) {
          done += j.state == db::JobState::Done;
          leased += j.state == db::JobState::Leased;
        }
        return done >= 1 && leased >= 1;
      },
      120))
      << c.logs();
  c.scheduler->kill(SIGKILL);
  c.scheduler->wait(5);
  std::map<std::string, double> stored_at;
  for (const auto& r : c.results("b")) stored_at[r.job_key] = r.stored_at;
  for (const auto& j : c.jobs("b"))
    if (j.state == db::JobState::Done) done_before[j.job_key] = j;
  ASSERT_FALSE(done_before.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // workers notice the silence
  c.start_scheduler();
  ASSERT_TRUE(c.wait_sweep_finished("b", 150)) << c.logs();
  c.expect_all_done_once("b", 4);
  for (const auto& j : c.jobs("b")) {
    auto it = done_before.find(j.job_key);
    if (it == done_before.end()) continue;
    EXPECT_EQ(j.attempts, it->second.attempts) << "finished job re-run: " << j.job_key;
    EXPECT_EQ(j.lease_token, it->second.lease_token);
  }
  for (const auto& r : c.results("b")) {
    if (stored_at.count(r.job_key)) {
      EXPECT_EQ(r.stored_at, stored_at[r.job_key]);
    }
  }
  EXPECT_NE(read_file(c.dir / "scheduler1.err").find("leased from before"), std::string::npos);
}

TEST(Faults, C_DuplicateResultIsAcknowledgedIdenticallyAndStoredOnce) {
  Cluster c("fault-c");
  c.start_scheduler();
  ASSERT_EQ(c.submit(c.write_sweep("c", kTwoJobs)).status, 0) << c.logs();
  Peer peer(c.worker_ep(), "dup-peer");
  peer.hello(1);
  auto assign = peer.next(20);
  ASSERT_TRUE(assign && assign->has_assign()) << c.logs();
  const auto& a = assign->assign();
  // The real job code, in this process.
  worker::DemJobRunner runner;
  std::atomic<bool> cancel{false};
  dem::Progress progress;
  const auto out = runner.run(a.job(), {1, &cancel, &progress});
  ASSERT_EQ(out.kind, worker::RunOutcome::Kind::Done) << out.error;
  v1::WorkerMessage m;
  m.mutable_result()->set_job_key(a.job().job_key());
  m.mutable_result()->set_lease_token(a.lease_token());
  *m.mutable_result()->mutable_result() = out.result;
  peer.send(m);
  peer.send(m);
  std::string raw1, raw2;
  auto ack1 = peer.next(10, &raw1), ack2 = peer.next(10, &raw2);
  ASSERT_TRUE(ack1 && ack2) << c.logs();
  EXPECT_TRUE(ack1->has_ack());
  EXPECT_EQ(ack1->ack().kind(), v1::Ack::RESULT_STORED);
  EXPECT_EQ(raw1, raw2);  // the same acknowledgement, byte for byte
  // The same result under a token that was never issued for it: stale, rejected, nothing changes.
  m.mutable_result()->set_lease_token(a.lease_token() ^ 0x5a5a);
  peer.send(m);
  auto rej = peer.next(10);
  ASSERT_TRUE(rej);
  EXPECT_TRUE(rej->has_reject());
  v1::WorkerMessage bye;
  bye.mutable_goodbye()->set_reason("test done");
  peer.send(bye);

  c.start_worker("w1");
  ASSERT_TRUE(c.wait_sweep_finished("c", 120)) << c.logs();
  c.expect_all_done_once("c", 2);
  for (const auto& r : c.results("c")) {
    if (r.job_key != a.job().job_key()) continue;
    EXPECT_EQ(r.k_si, out.result.fit().k_si());
    EXPECT_EQ(r.n, out.result.fit().n());
    EXPECT_EQ(r.worker_id, "dup-peer");
  }
}

TEST(Faults, D_GarbageOversizedAndUnknownJobMessagesAreDropped) {
  Cluster c("fault-d");
  c.start_scheduler({"--max-message-bytes", "65536"});
  ASSERT_EQ(c.submit(c.write_sweep("d", kTwoJobs)).status, 0) << c.logs();
  {
    Peer p(c.worker_ep(), "evil");
    p.send_raw("\xff\xfe garbage that is not protobuf \x01\x02");
    p.send_raw(std::string(1000, '\x0a'));  // parses as nonsense fields, no version
    v1::WorkerMessage old;
    old.set_protocol_version(static_cast<v1::ProtocolVersion>(7));
    old.set_worker_id("evil");
    old.mutable_hello()->set_slots(1);
    p.send_raw(old.SerializeAsString());  // unknown protocol version
    v1::WorkerMessage unknown;
    unknown.mutable_result()->set_job_key("0123456789abcdef-no-such-job");
    unknown.mutable_result()->set_lease_token(42);
    unknown.mutable_result()->mutable_result()->set_job_key("0123456789abcdef-no-such-job");
    p.send(unknown);  // well formed, unknown job
    v1::WorkerMessage fail;
    fail.mutable_failure()->set_job_key("no-such-job");
    fail.mutable_failure()->set_lease_token(1);
    p.send(fail);
    v1::WorkerMessage hb;  // heartbeat for a lease it never had
    auto* lp = hb.mutable_heartbeat()->add_leases();
    lp->set_job_key("no-such-job");
    lp->set_lease_token(3);
    p.send(hb);
    auto revoke = p.next(5);
    ASSERT_TRUE(revoke) << c.logs();
    EXPECT_TRUE(revoke->has_revoke());
  }
  {
    zmq::context_t ctx(1);
    zmq::socket_t raw(ctx, zmq::socket_type::dealer);
    raw.set(zmq::sockopt::linger, 0);
    raw.connect(c.client_ep());
    raw.send(zmq::buffer(std::string("not a request")), zmq::send_flags::sndmore);
    raw.send(zmq::buffer(std::string("second frame")), zmq::send_flags::none);
    raw.send(zmq::buffer(std::string("\x08\x01", 2)), zmq::send_flags::none);  // version only, no body
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(c.scheduler->running()) << c.logs();
  c.start_worker("w1");
  ASSERT_TRUE(c.wait_sweep_finished("d", 120)) << c.logs();
  c.expect_all_done_once("d", 2);
  const std::string log = read_file(c.dir / "scheduler0.err");
  EXPECT_NE(log.find("not a soilsweep.v1.WorkerMessage"), std::string::npos) << log;
  EXPECT_NE(log.find("protocol version 7"), std::string::npos) << log;
  EXPECT_NE(log.find("result for unknown job"), std::string::npos) << log;
  EXPECT_NE(log.find("failure for unknown job"), std::string::npos) << log;
  EXPECT_NE(log.find("dropped a client message of 2 frames"), std::string::npos) << log;
  ASSERT_TRUE(c.scheduler->running());
}

// A hello of exactly `bytes` bytes on the wire from `id` (padded with one bed key).
std::string hello_of_size(const std::string& id, size_t bytes) {
  v1::WorkerMessage m;
  m.set_worker_id(id);
  m.mutable_hello()->set_slots(0);  // no slots: the scheduler leases nothing to it
  std::string* key = m.mutable_hello()->add_bed_keys();
  for (size_t len = bytes; len > 0; --len) {  // the length prefix grows with the key: search down
    key->assign(len, 'k');
    if (protocol::encode(m).size() == bytes) return protocol::encode(m);
  }
  ADD_FAILURE() << "no hello of " << bytes << " bytes";
  return {};
}

// True once the socket's monitor reports that the scheduler closed the connection (within timeout_s).
// Connects `sock` to `endpoint` under a monitor, sends once connected, and watches for the close.
bool disconnected_within(zmq::context_t& ctx, zmq::socket_t& sock, const std::string& endpoint, const std::string& name,
                         double timeout_s, const std::function<void()>& send) {
  const std::string ep = "inproc://monitor-" + name;
  zmq_socket_monitor(sock.handle(), ep.c_str(), ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED);
  zmq::socket_t mon(ctx, zmq::socket_type::pair);
  mon.set(zmq::sockopt::linger, 0);
  mon.connect(ep);
  sock.connect(endpoint);  // after the monitor: its CONNECTED event is not missed
  bool connected = false, gone = false;
  const double until = mono_s() + timeout_s;
  while (mono_s() < until && !gone) {
    zmq::pollitem_t it{mon.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&it, 1, std::chrono::milliseconds(50));
    if (!(it.revents & ZMQ_POLLIN)) continue;
    std::vector<zmq::message_t> ev;
    (void)zmq::recv_multipart(mon, std::back_inserter(ev));
    std::uint16_t event = 0;
    std::memcpy(&event, ev.at(0).data(), sizeof event);
    if (event == ZMQ_EVENT_CONNECTED && !connected) {
      connected = true;
      send();  // only once connected: a frame queued before would be sent on connect all the same
    }
    gone |= event == ZMQ_EVENT_DISCONNECTED;
  }
  zmq_socket_monitor(sock.handle(), nullptr, 0);
  return gone;
}

// --max-message-bytes is ZMQ_MAXMSGSIZE on the worker socket: a frame one byte above the limit makes
// ZeroMQ close that connection before the scheduler reads it (the hello is never seen), while a
// hello of exactly the limit is read and its worker joins. The two hellos differ only in size (and
// the worker id), so the size is what drops the first.
TEST(Faults, F_AFrameAboveTheLimitIsDroppedWithItsConnectionAndOneAtTheLimitIsRead) {
  constexpr size_t kLimit = 65536;
  Cluster c("fault-f");
  c.start_scheduler({"--max-message-bytes", std::to_string(kLimit)});
  // bound once it logs its endpoints (the peers below do not retry a refused connect for 60 s)
  ASSERT_TRUE(wait_until([&] { return read_file(c.dir / "scheduler0.err").find("workers on") != std::string::npos; }, 30))
      << c.logs();
  const std::string at_limit = hello_of_size("at-limit", kLimit), above = hello_of_size("above-limt", kLimit + 1);
  ASSERT_EQ(at_limit.size(), kLimit);
  ASSERT_EQ(above.size(), kLimit + 1);
  zmq::context_t ctx(1);
  zmq::socket_t big(ctx, zmq::socket_type::dealer), ok(ctx, zmq::socket_type::dealer);
  for (auto* s : {&big, &ok}) {
    s->set(zmq::sockopt::linger, 0);
    s->set(zmq::sockopt::reconnect_ivl, 60000);  // no reconnect: one connection per peer
  }
  EXPECT_TRUE(disconnected_within(ctx, big, c.worker_ep(), "big", 10, [&] { big.send(zmq::buffer(above)); }))
      << "a frame of " << kLimit + 1 << " bytes did not close its connection\n" << c.logs();
  EXPECT_FALSE(disconnected_within(ctx, ok, c.worker_ep(), "ok", 2, [&] { ok.send(zmq::buffer(at_limit)); }))
      << "a frame of exactly " << kLimit << " bytes closed its connection\n" << c.logs();
  const auto log_has = [&](const std::string& s) { return read_file(c.dir / "scheduler0.err").find(s) != std::string::npos; };
  EXPECT_TRUE(wait_until([&] { return log_has("worker at-limit"); }, 10)) << c.logs();
  const std::string log = read_file(c.dir / "scheduler0.err");
  EXPECT_EQ(log.find("above-limt"), std::string::npos) << "the oversized hello was read\n" << log;
  EXPECT_EQ(log.find("exceeds the limit"), std::string::npos) << "dropped by the decoder, not by ZeroMQ\n" << log;
  ASSERT_TRUE(c.scheduler->running());
}

TEST(Faults, E_AJobThatAlwaysFailsEndsFailedAndTheSweepCompletes) {
  Cluster c("fault-e");
  c.start_scheduler({"--max-attempts", "3", "--max-failures", "2"});
  c.start_worker("w1");
  // 1e5 m/s^2 of gravity: particles fall through each other within a few steps (blow-up guard).
  ASSERT_EQ(c.submit(c.write_sweep("e", "axes { path: \"gravity_m_s2\" values: [\"9.81\", \"1e5\"] }")).status, 0);
  ASSERT_TRUE(c.wait_sweep_finished("e", 120)) << c.logs();
  const auto js = c.jobs("e");
  ASSERT_EQ(js.size(), 2u);
  int done = 0;
  for (const auto& j : js) {
    if (j.state == db::JobState::Done) {
      ++done;
      continue;
    }
    EXPECT_EQ(j.state, db::JobState::Failed);
    EXPECT_EQ(j.attempts, 2);
    EXPECT_EQ(j.failures, 2);
    EXPECT_NE(j.last_error.find("blow-up"), std::string::npos) << j.last_error;
  }
  EXPECT_EQ(done, 1);
  EXPECT_EQ(c.results("e").size(), 1u);
}

// Steps the scheduler has heard for `job` from `worker` (its heartbeat's progress), 0 if none.
std::int64_t steps_reported(const Cluster& c, const std::string& worker, const std::string& job) {
  v1::ClientRequest req;
  req.mutable_status();
  const auto reply = scheduler::call_scheduler(c.client_ep(), req, 2);
  for (const auto& w : reply.status().workers())
    if (w.worker_id() == worker)
      for (const auto& p : w.progress())
        if (p.job_key() == job) return p.steps();
  return 0;
}

TEST(Faults, G_SigtermToABusyWorkerProcessHandsItsJobBack) {
  Cluster c("fault-g");
  c.start_scheduler();
  c.start_worker("busy");
  ASSERT_EQ(c.submit(c.write_sweep("g", "axes { path: \"material.static_friction\" values: [\"0.45\"] }")).status, 0)
      << c.logs();
  std::string job;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& j : c.jobs("g"))
          if (j.state == db::JobState::Leased && j.worker_id == "busy") job = j.job_key;
        return !job.empty() && steps_reported(c, "busy", job) > 0;  // the DEM is stepping
      },
      60))
      << c.logs();
  const double t0 = mono_s();
  c.workers["busy"]->kill(SIGTERM);
  const int status = c.workers["busy"]->wait(20);
  EXPECT_EQ(status, 0) << c.logs();  // -1: still running; 128 + n: died of signal n
  EXPECT_LT(mono_s() - t0, 10.0) << "the job is polled for cancellation between steps";
  ASSERT_TRUE(wait_until([&] { return c.jobs("g").at(0).state == db::JobState::Queued; }, 10)) << c.logs();
  const auto j = c.jobs("g").at(0);
  EXPECT_EQ(j.attempts, 0) << "a hand-back is not an attempt";
  EXPECT_TRUE(c.results("g").empty());
  EXPECT_NE(j.last_error.find("handed back by busy: worker stopping (SIGTERM)"), std::string::npos) << j.last_error;
  EXPECT_NE(read_file(c.dir / "scheduler0.err").find("busy handed back " + job), std::string::npos) << c.logs();
  c.start_worker("after");
  ASSERT_TRUE(c.wait_sweep_finished("g", 120)) << c.logs();
  c.expect_all_done_once("g", 1);
  EXPECT_EQ(c.jobs("g").at(0).worker_id, "after");
  EXPECT_EQ(c.jobs("g").at(0).attempts, 1);
}

}  // namespace
}  // namespace soilsweep::test
