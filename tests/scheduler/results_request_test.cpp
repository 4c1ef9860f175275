// The results request on the scheduler's client socket against an in-process broker (real ZeroMQ on
// loopback, real SQLite): each key's state, error, spec text and stored result (with or without its
// trace), refused requests that leave the scheduler serving, the message size limit, and
// scheduler::fetch_results splitting many keys into requests and keeping their order.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <thread>

#include "../common/fixtures.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/scheduler/broker.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/scheduler/job_book.hpp"
#include "soilsweep/spec/spec.hpp"
#include "../common/processes.hpp"

namespace soilsweep::test {
namespace {

using google::protobuf::util::MessageDifferencer;

// A stored result with a trace of `points` points (every field of a point set, none repeating).
v1::JobResult traced_result(const std::string& key, int points, double k) {
  v1::JobResult r = result_for(key, 1, k).result();
  r.clear_trace();
  for (int i = 0; i < points; ++i) {
    auto* t = r.add_trace();
    t->set_t_s(1e-4 * i + 1e-9 * k);
    t->set_plate_z_m(0.1 - 1.3e-6 * i);
    t->set_force_n(0.37 * i + 1e-3);
    t->set_pressure_pa(k * std::pow(1.3e-6 * i, 1.1));
    t->set_sinkage_m(1.3e-6 * i);
  }
  r.set_porosity_stderr(0.003);
  r.set_dt_s(2.5e-6);
  return r;
}

// A job key no job has (the same shape as spec::job_key's).
std::string unknown_key(int i) { return spec::sha256_hex("no such job " + std::to_string(i)); }

class ResultsRequestTest : public ::testing::Test {
 protected:
  void start() {
    cfg.db_path = dir / "soils.db";
    cfg.worker_endpoint = "tcp://127.0.0.1:*";
    cfg.client_endpoint = "tcp://127.0.0.1:*";
    cfg.heartbeat_interval_s = 0.05;
    cfg.engine_version = "test-engine";
    broker = std::make_unique<scheduler::Broker>(cfg);
    broker_thread = std::thread([this] { broker->run(stop); });
    ep = broker->client_endpoint();
  }
  void TearDown() override {
    stop = true;
    if (broker_thread.joinable()) broker_thread.join();
  }
  void submit(const std::string& name, const std::vector<std::string>& frictions) {
    v1::ClientRequest req;
    *req.mutable_submit() = tiny_submission(name, frictions);
    scheduler::call_scheduler(ep, req);
  }
  // Writes through the scheduler's store path (as a local run does), on a connection of its own.
  void store_done(db::JobRow j, const v1::JobResult& r) {
    auto d = db::Database::open(cfg.db_path);
    db::Transaction tx(d);
    const double now = db::now_unix_s();
    scheduler::begin_local_attempt(j, now);
    scheduler::store_result(d, j, 1, "test-worker", r, now);
    tx.commit();
  }
  void store_failed(db::JobRow j, const std::string& error) {
    auto d = db::Database::open(cfg.db_path);
    db::Transaction tx(d);
    const double now = db::now_unix_s();
    scheduler::begin_local_attempt(j, now);
    scheduler::store_final_failure(d, j, error, now);
    tx.commit();
  }
  std::vector<db::JobRow> jobs(const std::string& sweep) {
    auto d = db::Database::open(cfg.db_path, {db::OpenMode::ReadOnly});
    return db::jobs_of_sweep(d, sweep);
  }
  v1::ClientReply raw_results(const std::vector<std::string>& keys, bool with_trace) {
    v1::ClientRequest req;
    req.mutable_results()->set_with_trace(with_trace);
    for (const auto& k : keys) req.mutable_results()->add_job_keys(k);
    return scheduler::call_scheduler(ep, req);
  }
  std::string refusal(const std::vector<std::string>& keys) {
    try {
      raw_results(keys, true);
    } catch (const scheduler::ClientError& e) {
      return e.what();
    }
    return "(no error)";
  }
  void expect_still_serving() {
    v1::ClientRequest st;
    st.mutable_status();
    const auto reply = scheduler::call_scheduler(ep, st, 5);
    EXPECT_TRUE(reply.has_status());
    EXPECT_GE(reply.status().sweeps_size(), 1);
  }

  TempDir dir{"results-req"};
  scheduler::Config cfg;
  std::unique_ptr<scheduler::Broker> broker;
  std::atomic<bool> stop{false};
  std::thread broker_thread;
  std::string ep;
};

TEST_F(ResultsRequestTest, DoneFailedQueuedCancelledAndUnknownKeys) {
  start();
  submit("r", {"0.3", "0.4", "0.5"});
  submit("c", {"0.7"});
  v1::ClientRequest cancel;
  cancel.mutable_cancel()->set_sweep_name("c");
  scheduler::call_scheduler(ep, cancel);
  const auto js = jobs("r");
  ASSERT_EQ(js.size(), 3u);
  const v1::JobResult stored = traced_result(js[0].job_key, 50, 3.1e5);
  store_done(js[0], stored);
  store_failed(js[1], "integrator blew up at t = 0.12 s");
  const auto cancelled = jobs("c").at(0);
  const std::string nobody = unknown_key(0);

  const std::vector<std::string> keys = {js[0].job_key, js[1].job_key, js[2].job_key, cancelled.job_key, nobody};
  const auto traced = raw_results(keys, true);
  ASSERT_TRUE(traced.has_results());
  const auto& out = traced.results().jobs();
  ASSERT_EQ(out.size(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out[i].job_key(), keys[static_cast<size_t>(i)]);

  // Done: the result as stored, trace included, and the spec text as stored.
  EXPECT_EQ(out[0].state(), "done");
  EXPECT_EQ(out[0].error(), "");
  EXPECT_EQ(out[0].spec_text(), js[0].spec_text);
  EXPECT_FALSE(out[0].spec_text().empty());
  ASSERT_EQ(out[0].result().trace_size(), 50);
  std::string diff;
  MessageDifferencer md;
  md.ReportDifferencesToString(&diff);
  EXPECT_TRUE(md.Compare(stored, out[0].result())) << diff;
  {
    auto d = db::Database::open(cfg.db_path, {db::OpenMode::ReadOnly});
    const auto back = db::stored_result(d, js[0].id);
    ASSERT_TRUE(back);
    EXPECT_TRUE(MessageDifferencer::Equals(*back, out[0].result()));
  }
  // Failed: its error, no result.
  EXPECT_EQ(out[1].state(), "failed");
  EXPECT_EQ(out[1].error(), "integrator blew up at t = 0.12 s");
  EXPECT_FALSE(out[1].has_result());
  EXPECT_EQ(out[1].spec_text(), js[1].spec_text);
  // Queued and cancelled: the state and the spec text.
  EXPECT_EQ(out[2].state(), "queued");
  EXPECT_EQ(out[2].error(), "");
  EXPECT_FALSE(out[2].has_result());
  EXPECT_EQ(out[2].spec_text(), js[2].spec_text);
  EXPECT_EQ(out[3].state(), "cancelled");
  EXPECT_EQ(out[3].spec_text(), cancelled.spec_text);
  // No such job.
  EXPECT_EQ(out[4].state(), "unknown");
  EXPECT_EQ(out[4].spec_text(), "");
  EXPECT_FALSE(out[4].has_result());

  // Without the trace: everything else of the result, nothing of its trace.
  const auto bare = raw_results(keys, false);
  ASSERT_EQ(bare.results().jobs_size(), 5);
  const auto& b0 = bare.results().jobs(0);
  EXPECT_EQ(b0.state(), "done");
  EXPECT_TRUE(b0.has_result());
  EXPECT_EQ(b0.result().trace_size(), 0);
  v1::JobResult untraced = stored;
  untraced.clear_trace();
  EXPECT_TRUE(MessageDifferencer::Equals(untraced, b0.result()));
  EXPECT_EQ(b0.result().fit().k_si(), 3.1e5);
  EXPECT_EQ(b0.result().porosity(), stored.porosity());
  EXPECT_EQ(b0.result().spheres(), stored.spheres());
  EXPECT_LT(bare.ByteSizeLong() + 50 * 40, traced.ByteSizeLong());
  for (int i = 1; i < 5; ++i) EXPECT_EQ(bare.results().jobs(i).state(), out[i].state());
}

TEST_F(ResultsRequestTest, BadRequestsAreRefusedInOneLineAndTheSchedulerKeepsServing) {
  start();
  submit("r", {"0.3"});
  const std::string good = jobs("r").at(0).job_key;

  std::vector<std::string> too_many(1025, good);
  const std::string many = refusal(too_many);
  EXPECT_NE(many.find("1025 job keys"), std::string::npos) << many;
  EXPECT_NE(many.find("at most 1024"), std::string::npos) << many;
  expect_still_serving();

  // Exactly the limit is answered.
  std::vector<std::string> at_limit(1024, good);
  const auto ok = raw_results(at_limit, false);
  ASSERT_EQ(ok.results().jobs_size(), 1024);
  EXPECT_EQ(ok.results().jobs(1023).state(), "queued");

  // Any refusal reaches the caller with its message (a body-less reply is not "unreadable").
  try {
    v1::ClientRequest cancel;
    cancel.mutable_cancel()->set_sweep_name("nosuch");
    scheduler::call_scheduler(ep, cancel);
    ADD_FAILURE() << "cancelled a sweep that does not exist";
  } catch (const scheduler::ClientError& e) {
    EXPECT_NE(std::string(e.what()).find(": no sweep named 'nosuch'"), std::string::npos) << e.what();
  }

  const std::string none = refusal({});
  EXPECT_NE(none.find("without job keys: expected 1 to 1024"), std::string::npos) << none;

  const std::string bad = refusal({good, "k1\nsecond line"});
  EXPECT_NE(bad.find("job key 2 'k1?second line' is not a job key (expected 64 lowercase hex digits)"),
            std::string::npos)
      << bad;
  EXPECT_EQ(bad.find('\n'), std::string::npos) << bad;
  std::string upper = good;
  for (auto& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (upper != good) {
    EXPECT_NE(refusal({upper}).find("is not a job key"), std::string::npos);
  }
  EXPECT_NE(refusal({good.substr(1)}).find("is not a job key"), std::string::npos);
  EXPECT_NE(refusal({std::string(100000, 'x')}).find("...'"), std::string::npos);  // quoted, shortened
  expect_still_serving();
}

TEST_F(ResultsRequestTest, FetchResultsSplitsManyKeysAndKeepsTheirOrder) {
  start();
  submit("r", {"0.3", "0.4", "0.5"});
  const auto js = jobs("r");
  ASSERT_EQ(js.size(), 3u);
  store_done(js[0], traced_result(js[0].job_key, 20, 2.0e5));
  store_failed(js[1], "bad physics");

  // 600 keys (three requests of at most 256): known ones at every 7th place, cycling through the
  // three jobs, unknown ones between them, each distinct.
  std::vector<std::string> keys;
  std::vector<std::string> want;
  const std::vector<std::string> states = {"done", "failed", "queued"};
  for (int i = 0; i < 600; ++i) {
    if (i % 7 == 0) {
      keys.push_back(js[static_cast<size_t>(i / 7 % 3)].job_key);
      want.push_back(states[static_cast<size_t>(i / 7 % 3)]);
    } else {
      keys.push_back(unknown_key(i));
      want.push_back("unknown");
    }
  }
  const auto out = scheduler::fetch_results(ep, keys, true);
  ASSERT_EQ(out.size(), 600u);
  int traced = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].job_key(), keys[i]) << i;
    EXPECT_EQ(out[i].state(), want[i]) << i;
    if (want[i] == "done") {
      EXPECT_EQ(out[i].result().trace_size(), 20) << i;
      EXPECT_EQ(out[i].result().fit().k_si(), 2.0e5) << i;
      ++traced;
    }
    if (want[i] == "failed") {
      EXPECT_EQ(out[i].error(), "bad physics") << i;
    }
  }
  EXPECT_EQ(traced, 29);  // i = 0, 21, 42, ..., 588

  // More keys than one request may carry: still one outcome per key, in order.
  std::vector<std::string> lots;
  for (int i = 0; i < 2000; ++i) lots.push_back(i == 1999 ? js[0].job_key : unknown_key(i));
  const auto all = scheduler::fetch_results(ep, lots, false);
  ASSERT_EQ(all.size(), 2000u);
  EXPECT_EQ(all[1999].state(), "done");
  EXPECT_EQ(all[1999].result().trace_size(), 0);
  EXPECT_EQ(all[1998].job_key(), unknown_key(1998));
  EXPECT_EQ(all[1998].state(), "unknown");

  EXPECT_TRUE(scheduler::fetch_results(ep, {}, true).empty());
  try {
    (void)scheduler::fetch_results(ep, {js[0].job_key, "not-a-key"}, true);
    ADD_FAILURE() << "a bad key was accepted";
  } catch (const scheduler::ClientError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a job key"), std::string::npos) << e.what();
  }
  expect_still_serving();
}

TEST_F(ResultsRequestTest, ATracedReplyOverTheMessageLimitIsRefusedAndFetchResultsSplitsIt) {
  cfg.max_message_bytes = 256 * 1024;
  start();
  submit("r", {"0.3", "0.4", "0.5", "0.6"});
  const auto js = jobs("r");
  ASSERT_EQ(js.size(), 4u);
  // About 100 kB per traced result: two fit under 256 KiB, three do not; the fourth alone does not.
  for (size_t i = 0; i < 3; ++i) store_done(js[i], traced_result(js[i].job_key, 2000, 1e5 * static_cast<double>(i + 1)));
  store_done(js[3], traced_result(js[3].job_key, 6000, 4e5));
  const std::vector<std::string> three = {js[0].job_key, js[1].job_key, js[2].job_key};

  const std::string big = refusal(three);
  EXPECT_NE(big.find("would exceed the scheduler's 262144-byte message limit (the first 2 fit): ask for fewer keys"),
            std::string::npos)
      << big;
  expect_still_serving();
  // Without traces the same keys are small.
  EXPECT_EQ(raw_results(three, false).results().jobs_size(), 3);

  // fetch_results asks again in halves.
  const auto out = scheduler::fetch_results(ep, three, true);
  ASSERT_EQ(out.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out[i].job_key(), three[i]);
    EXPECT_EQ(out[i].result().trace_size(), 2000);
  }
  // One result larger than the limit: nothing to split, the error reaches the caller.
  try {
    (void)scheduler::fetch_results(ep, {js[0].job_key, js[3].job_key}, true);
    ADD_FAILURE() << "a reply over the limit was sent";
  } catch (const scheduler::ClientError& e) {
    EXPECT_NE(std::string(e.what()).find("(the first 0 fit): ask for fewer keys"), std::string::npos) << e.what();
  }
  EXPECT_EQ(scheduler::fetch_results(ep, {js[3].job_key}, false).at(0).state(), "done");
  expect_still_serving();
}

}  // namespace
}  // namespace soilsweep::test
