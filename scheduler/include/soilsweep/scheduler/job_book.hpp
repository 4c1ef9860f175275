#pragma once
// The job state machine: which transition happens when, persisted through db/ before anything is
// acknowledged. No sockets here (broker.hpp owns them), so every rule is testable with a ManualClock.
//
//   queued --lease--> leased --result (current token)--> done
//                       |  \--failure--> queued (retry) | failed (attempts or failures exhausted)
//                       |  \--hand back--> queued (the attempt is not counted)
//                       |  \--lease expired (no heartbeat for lease_grace_s)--> queued | failed
//                       \--sweep cancelled--> cancelled
// A lease token is drawn per attempt; a message carrying any other token is stale.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <tuple>
#include <random>
#include <string>
#include <vector>

#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/proto/protocol.pb.h"
#include "soilsweep/scheduler/clock.hpp"
#include "soilsweep/scheduler/config.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::scheduler {

class JobBook {
 public:
  JobBook(db::Database& db, const Config& cfg, const Clock& clock);

  // Expands the (resolved) sweep and writes it with its jobs. Throws spec::SpecError for a bad sweep
  // and db::Error for a conflicting one; nothing is written then.
  v1::SubmitReply submit(const v1::SubmitRequest& req);

  // Where a worker's prepared beds are (bed reuse, docs/DESIGN.md "Bed reuse").
  struct BedPlacement {
    int threads = 1;                                // the worker's threads (bed keys depend on them)
    std::string engine_version;                     // the worker's engine
    const std::set<std::string>* mine = nullptr;    // beds this worker holds or is making
    const std::set<std::string>* others = nullptr;  // beds any other worker holds or is making
  };
  // Rank of a job for a worker (higher first; equal ranks oldest first): 4 its final bed (the
  // pre-compressed one, or the settled one when there is no pre-compression) is the worker's; 2 the
  // worker has its settled bed and no other worker has its pre-compressed bed; 1 no other worker has
  // its settled bed; 0 otherwise (the worker would prepare a bed that another one holds).
  static int placement_rank(const spec::BedKeys& k, const BedPlacement& p);

  // Leases a runnable job to `worker_id` (committed before it returns), or nullopt: the oldest one,
  // or with `place` the oldest of the best placement rank among the oldest kPlacementWindow.
  std::optional<v1::Assign> lease(const std::string& worker_id, const BedPlacement* place = nullptr);
  static constexpr std::int64_t kPlacementWindow = 4096;
  // Bed keys of a queued job's stored spec for a worker with `threads` (cached).
  const spec::BedKeys* job_bed_keys(const db::JobRow& j, int threads, const std::string& engine_version);

  // Each returns the reply to send (committed first), or nullopt when the message must be dropped
  // (unknown job): `why` then says what was wrong.
  std::optional<v1::SchedulerMessage> on_result(const std::string& worker_id, const v1::WorkerResult& m,
                                                std::string& why);
  std::optional<v1::SchedulerMessage> on_failure(const std::string& worker_id, const v1::WorkerFailure& m,
                                                 std::string& why);
  std::optional<v1::SchedulerMessage> on_hand_back(const std::string& worker_id, const v1::WorkerHandBack& m,
                                                   std::string& why);

  enum class Renewal {
    Renewed,   // the lease is held under this token; its expiry moved to now + lease_grace_s
    Finished,  // its result is stored under this token (the worker will get the Ack on re-send)
    Revoke,    // the token is stale or the job is no longer running: tell the worker to stop
    Unknown,   // no such job
  };
  Renewal renew(const std::string& worker_id, const std::string& job_key, std::uint64_t token);

  // Re-queues (or fails) jobs whose lease expired; returns them as they were before.
  std::vector<db::JobRow> expire_leases();

  db::CancelOutcome cancel(const std::string& sweep_name);
  std::vector<db::SweepCounts> counts(const std::string& sweep_name = {});
  std::int64_t queued();

  std::int64_t results_stored() const { return results_stored_; }

 private:
  // Applies the retry policy to a job whose attempt ended without a result.
  void end_attempt(db::JobRow& j, const std::string& error, bool deterministic);

  std::optional<db::JobRow> pick(const BedPlacement* place);

  std::map<std::tuple<std::int64_t, int, std::string>, spec::BedKeys> bed_keys_;
  db::Database& db_;
  const Config& cfg_;
  const Clock& clock_;
  std::mt19937_64 rng_;
  std::int64_t results_stored_ = 0;
};

// The one writer of a finished attempt (JobBook::on_result and the local runs of `diagnose
// --extend` both store through these; call inside the caller's transaction): the result row and its
// curve, the job done (or failed for good) with its finish time, and the sweep's state refreshed.
void store_result(db::Database& db, db::JobRow& j, std::uint64_t lease_token, const std::string& worker_id,
                  const v1::JobResult& result, double now);
void store_final_failure(db::Database& db, db::JobRow& j, const std::string& error, double now);
// A job run in this process rather than leased to a worker: one attempt under token 1.
void begin_local_attempt(db::JobRow& j, double now);

// The jobs-table row of a resolved spec: its grid coordinates, seed and canonical text (no axis values).
db::NewJob job_row(const v1::SimSpec& spec, const std::string& job_key, const std::string& engine_version);

v1::SchedulerMessage make_ack(const std::string& job_key, std::uint64_t token, v1::Ack::Kind kind);
v1::SchedulerMessage make_reject(const std::string& job_key, std::uint64_t token, const std::string& reason);
v1::SchedulerMessage make_revoke(const std::string& job_key, std::uint64_t token, const std::string& reason);

}  // namespace soilsweep::scheduler
