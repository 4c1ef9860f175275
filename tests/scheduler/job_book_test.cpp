// The job state machine on a real SQLite file, with a clock the test moves: lease tokens per
// attempt, stale tokens, duplicate results, lease grace, bounded retries, hand-back, reuse, restart.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "../common/fixtures.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/scheduler/job_book.hpp"
#include "soilsweep/spec/spec.hpp"
#include "../common/processes.hpp"

namespace soilsweep::test {
namespace {

using scheduler::JobBook;

struct Book {
  explicit Book(const std::string& path, scheduler::ManualClock& clock) : db(db::Database::open(path)), book(db, cfg(), clock) {}
  static const scheduler::Config& cfg() {
    static scheduler::Config c = [] {
      scheduler::Config x;
      x.lease_grace_s = 10;
      x.max_attempts = 3;
      x.max_deterministic_failures = 2;
      x.engine_version = "test-engine";
      return x;
    }();
    return c;
  }
  db::Database db;
  JobBook book;
};

class JobBookTest : public ::testing::Test {
 protected:
  TempDir dir{"jobbook"};
  scheduler::ManualClock clock;
  std::string path = dir / "soils.db";
};

TEST_F(JobBookTest, TokensPerAttemptStaleRejectedDuplicateAckedIdentically) {
  Book b(path, clock);
  const auto sub = b.book.submit(tiny_submission("s", {"0.4", "0.6"}));
  EXPECT_EQ(sub.jobs_total(), 2);
  EXPECT_EQ(sub.jobs_new(), 2);

  auto a1 = b.book.lease("w1");
  ASSERT_TRUE(a1);
  EXPECT_EQ(a1->attempt(), 1);
  EXPECT_NE(a1->lease_token(), 0u);
  const std::string key = a1->job().job_key();
  EXPECT_EQ(a1->job().sweep_name(), "s");
  EXPECT_DOUBLE_EQ(a1->job().spec().material().static_friction(), 0.4);

  clock.advance(11);  // past the grace without a heartbeat
  const auto expired = b.book.expire_leases();
  ASSERT_EQ(expired.size(), 1u);
  auto a2 = b.book.lease("w2");
  ASSERT_TRUE(a2);
  ASSERT_EQ(a2->job().job_key(), key);  // the oldest queued job again
  EXPECT_EQ(a2->attempt(), 2);
  EXPECT_NE(a2->lease_token(), a1->lease_token());

  std::string why;
  auto stale = b.book.on_result("w1", result_for(key, a1->lease_token()), why);
  ASSERT_TRUE(stale);
  EXPECT_TRUE(stale->has_reject()) << why;

  auto first = b.book.on_result("w2", result_for(key, a2->lease_token()), why);
  ASSERT_TRUE(first && first->has_ack());
  EXPECT_EQ(first->ack().kind(), v1::Ack::RESULT_STORED);
  auto again = b.book.on_result("w2", result_for(key, a2->lease_token(), 9e9, 3.0), why);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->SerializeAsString(), first->SerializeAsString());

  // The duplicate (with different numbers) changed nothing.
  const auto rows = db::query_results(b.db);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_DOUBLE_EQ(rows[0].k_si, 2.5e5);
  EXPECT_DOUBLE_EQ(rows[0].n, 1.1);
  EXPECT_EQ(db::curve(b.db, rows[0].job_id).size(), 5u);
  const auto j = db::find_job(b.db, key);
  EXPECT_EQ(j->state, db::JobState::Done);
  EXPECT_EQ(j->attempts, 2);
}

TEST_F(JobBookTest, UnknownJobIsDroppedNotAnswered) {
  Book b(path, clock);
  b.book.submit(tiny_submission("s", {"0.4"}));
  std::string why;
  EXPECT_FALSE(b.book.on_result("w", result_for("no-such-job", 7), why));
  EXPECT_NE(why.find("unknown job"), std::string::npos);
  v1::WorkerFailure f;
  f.set_job_key("no-such-job");
  EXPECT_FALSE(b.book.on_failure("w", f, why));
  EXPECT_EQ(b.book.renew("w", "no-such-job", 7), JobBook::Renewal::Unknown);
}

TEST_F(JobBookTest, HeartbeatsKeepTheLeaseAndALateResultIsKeptUntilReleased) {
  Book b(path, clock);
  b.book.submit(tiny_submission("s", {"0.4"}));
  auto a = b.book.lease("w1");
  ASSERT_TRUE(a);
  const std::string key = a->job().job_key();
  for (int i = 0; i < 5; ++i) {
    clock.advance(8);  // less than the 10 s grace between heartbeats
    EXPECT_EQ(b.book.renew("w1", key, a->lease_token()), JobBook::Renewal::Renewed);
    EXPECT_TRUE(b.book.expire_leases().empty());
  }
  EXPECT_EQ(b.book.renew("w1", key, a->lease_token() + 1), JobBook::Renewal::Revoke);
  clock.advance(11);
  ASSERT_EQ(b.book.expire_leases().size(), 1u);
  EXPECT_EQ(db::find_job(b.db, key)->state, db::JobState::Queued);
  // The worker was only cut off: its heartbeat re-adopts the lease (no other attempt was leased) ...
  EXPECT_EQ(b.book.renew("w1", key, a->lease_token()), JobBook::Renewal::Renewed);
  EXPECT_EQ(db::find_job(b.db, key)->state, db::JobState::Leased);
  // ... and its result is accepted.
  std::string why;
  auto r = b.book.on_result("w1", result_for(key, a->lease_token()), why);
  ASSERT_TRUE(r && r->has_ack());
  EXPECT_EQ(b.book.renew("w1", key, a->lease_token()), JobBook::Renewal::Finished);
}

TEST_F(JobBookTest, DeterministicFailureEndsFailedWithItsErrorAfterBoundedAttempts) {
  Book b(path, clock);
  b.book.submit(tiny_submission("s", {"0.4"}));
  std::string why;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    auto a = b.book.lease("w");
    ASSERT_TRUE(a) << attempt;
    v1::WorkerFailure f;
    f.set_job_key(a->job().job_key());
    f.set_lease_token(a->lease_token());
    f.set_error("blow-up at step 12: particle 3 moves at 140 m/s");
    f.set_deterministic(true);
    auto r = b.book.on_failure("w", f, why);
    ASSERT_TRUE(r && r->has_ack());
    EXPECT_EQ(r->ack().kind(), v1::Ack::FAILURE_RECORDED);
  }
  EXPECT_FALSE(b.book.lease("w"));  // not retried blindly
  const auto jobs = db::jobs_in_state(b.db, db::JobState::Failed);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].attempts, 2);
  EXPECT_EQ(jobs[0].failures, 2);
  EXPECT_NE(jobs[0].last_error.find("blow-up"), std::string::npos);
  EXPECT_EQ(b.book.counts("s").at(0).state, "done");  // the sweep completes
}

TEST_F(JobBookTest, LostWorkersAreRetriedUpToMaxAttempts) {
  Book b(path, clock);
  b.book.submit(tiny_submission("s", {"0.4"}));
  for (int attempt = 1; attempt <= 3; ++attempt) {
    ASSERT_TRUE(b.book.lease("w" + std::to_string(attempt)));
    clock.advance(11);
    ASSERT_EQ(b.book.expire_leases().size(), 1u);
  }
  EXPECT_FALSE(b.book.lease("w4"));
  const auto jobs = db::jobs_in_state(b.db, db::JobState::Failed);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].attempts, 3);
  EXPECT_NE(jobs[0].last_error.find("lease expired"), std::string::npos);
}

TEST_F(JobBookTest, HandBackIsNotCountedAsAnAttempt) {
  Book b(path, clock);
  b.book.submit(tiny_submission("s", {"0.4"}));
  for (int i = 0; i < 5; ++i) {
    auto a = b.book.lease("w");
    ASSERT_TRUE(a);
    EXPECT_EQ(a->attempt(), 1);
    v1::WorkerHandBack h;
    h.set_job_key(a->job().job_key());
    h.set_lease_token(a->lease_token());
    std::string why;
    auto r = b.book.on_hand_back("w", h, why);
    ASSERT_TRUE(r && r->has_ack());
    // A second hand-back with the same (now stale) token is refused.
    auto again = b.book.on_hand_back("w", h, why);
    ASSERT_TRUE(again && again->has_reject());
  }
  EXPECT_EQ(db::jobs_in_state(b.db, db::JobState::Queued).at(0).attempts, 0);
}

TEST_F(JobBookTest, IdenticalSpecsAreComputedOnceAndReused) {
  Book b(path, clock);
  b.book.submit(tiny_submission("first", {"0.4", "0.6"}));
  std::string why;
  while (auto a = b.book.lease("w")) {
    ASSERT_TRUE(b.book.on_result("w", result_for(a->job().job_key(), a->lease_token()), why));
  }
  auto again = b.book.submit(tiny_submission("first", {"0.4", "0.6"}));
  EXPECT_EQ(again.jobs_reused(), 2);
  EXPECT_EQ(again.jobs_new(), 0);
  auto other = b.book.submit(tiny_submission("second", {"0.6", "0.8"}));
  EXPECT_EQ(other.jobs_total(), 2);
  EXPECT_EQ(other.jobs_reused(), 1);
  EXPECT_EQ(other.jobs_new(), 1);
  EXPECT_EQ(b.book.queued(), 1);
  // Same name, different spec: refused, nothing written.
  EXPECT_THROW(b.book.submit(tiny_submission("first", {"0.3"})), db::Error);
  EXPECT_EQ(b.book.counts("first").at(0).total, 2);
}

TEST_F(JobBookTest, LeasesSurviveASchedulerRestart) {
  std::string key;
  std::uint64_t token = 0;
  {
    Book b(path, clock);
    b.book.submit(tiny_submission("s", {"0.4", "0.6"}));
    auto a = b.book.lease("w1");
    key = a->job().job_key();
    token = a->lease_token();
  }
  Book b(path, clock);  // a new process on the same file
  EXPECT_EQ(db::find_job(b.db, key)->state, db::JobState::Leased);
  EXPECT_EQ(b.book.renew("w1", key, token), JobBook::Renewal::Renewed);
  auto next = b.book.lease("w2");
  ASSERT_TRUE(next);
  EXPECT_NE(next->job().job_key(), key);  // the held job is not handed out twice
  std::string why;
  ASSERT_TRUE(b.book.on_result("w1", result_for(key, token), why)->has_ack());
}

TEST_F(JobBookTest, CancelStopsTheSweepsJobsButKeepsSharedOnes) {
  Book b(path, clock);
  b.book.submit(tiny_submission("a", {"0.4", "0.6"}));
  b.book.submit(tiny_submission("b", {"0.6"}));
  auto held = b.book.lease("w");  // friction 0.4, only in sweep a
  ASSERT_TRUE(held);
  const auto out = b.book.cancel("a");
  EXPECT_TRUE(out.found);
  EXPECT_EQ(out.cancelled, 1);
  EXPECT_EQ(out.kept, 1);
  ASSERT_EQ(out.revoked.size(), 1u);
  EXPECT_EQ(out.revoked[0].job_key, held->job().job_key());
  EXPECT_EQ(b.book.counts("a").at(0).state, "cancelled");
  EXPECT_EQ(b.book.renew("w", held->job().job_key(), held->lease_token()), JobBook::Renewal::Revoke);
  EXPECT_FALSE(b.book.cancel("nope").found);
}

TEST_F(JobBookTest, LeasesFollowTheBedsEachWorkerHolds) {
  // 2 frictions x 2 pre-compressions (0 and 0.01 m) x 2 plates, expansion order friction slowest
  Book b(path, clock);
  auto req = tiny_submission("beds", {"0.4", "0.6"});
  auto* pc = req.mutable_sweep()->add_axes();
  pc->set_path("bed.precompression_m");
  pc->add_values("0");
  pc->add_values("0.01");
  auto* d = req.mutable_sweep()->add_axes();
  d->set_path("bevameter.diameter_m");
  d->add_values("0.06");
  d->add_values("0.08");
  ASSERT_EQ(b.book.submit(req).jobs_total(), 8);

  // as the broker does: a worker will hold the beds of the jobs leased to it
  std::map<std::string, std::set<std::string>> held;
  auto lease = [&](const std::string& w) {
    std::set<std::string> others;
    for (const auto& [id, keys] : held)
      if (id != w) others.insert(keys.begin(), keys.end());
    JobBook::BedPlacement p;
    p.threads = 1;
    p.engine_version = "test-engine";
    p.mine = &held[w];
    p.others = &others;
    auto a = b.book.lease(w, &p);
    EXPECT_TRUE(a);
    const auto k = spec::bed_keys(a->job().spec(), 1, "test-engine");
    held[w].insert(k.settled);
    if (!k.precompressed.empty()) held[w].insert(k.precompressed);
    const auto& s = a->job().spec();
    return std::make_tuple(s.material().static_friction(), s.bed().precompression_m(), s.bevameter().diameter_m());
  };
  using T = std::tuple<double, double, double>;
  EXPECT_EQ(lease("w1"), T(0.4, 0, 0.06));     // oldest job, a bed nobody holds
  EXPECT_EQ(lease("w2"), T(0.6, 0, 0.06));     // skips w1's material for one nobody holds
  EXPECT_EQ(lease("w1"), T(0.4, 0, 0.08));     // its settled bed is the whole bed of this job
  EXPECT_EQ(lease("w2"), T(0.6, 0, 0.08));
  EXPECT_EQ(lease("w1"), T(0.4, 0.01, 0.06));  // pre-compresses its own settled bed
  EXPECT_EQ(lease("w1"), T(0.4, 0.01, 0.08));  // then uses its pre-compressed bed
  EXPECT_EQ(lease("w1"), T(0.6, 0.01, 0.06));  // nothing of its own is left: w2's material
  EXPECT_EQ(lease("w2"), T(0.6, 0.01, 0.08));
  EXPECT_FALSE(b.book.lease("w3"));

  // the ranks themselves
  spec::BedKeys k{"S", "P"};
  const std::set<std::string> none, s_only{"S"}, sp{"S", "P"}, p_only{"P"};
  auto rank = [&](const std::set<std::string>& mine, const std::set<std::string>& others) {
    return JobBook::placement_rank(k, {1, "", &mine, &others});
  };
  EXPECT_EQ(rank(sp, none), 4);
  EXPECT_EQ(rank(s_only, none), 2);
  EXPECT_EQ(rank(s_only, p_only), 1);  // another worker makes its pre-compressed bed; the settled one is free
  EXPECT_EQ(rank(none, none), 1);
  EXPECT_EQ(rank(none, s_only), 0);
  EXPECT_EQ(JobBook::placement_rank({"S", ""}, {1, "", &s_only, &none}), 4);  // no pre-compression
}

}  // namespace
}  // namespace soilsweep::test
