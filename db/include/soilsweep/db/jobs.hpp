#pragma once
// Typed reads and writes of sweeps and jobs. The job state machine itself (which transition when)
// lives in scheduler/; these functions only read and write rows. Functions that change several
// rows open their own transaction; the single-row ones run inside the caller's (if any).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "soilsweep/db/database.hpp"

namespace soilsweep::db {

enum class JobState { Queued, Leased, Done, Failed, Cancelled };
const char* to_string(JobState s);
JobState job_state_from(std::string_view s);  // throws Error on an unknown name
inline bool is_terminal(JobState s) {
  return s == JobState::Done || s == JobState::Failed || s == JobState::Cancelled;
}

struct JobRow {
  std::int64_t id = 0;
  std::string job_key;
  double static_friction = 0, pull_off_force_n = 0, precompression_m = 0, diameter_m = 0;
  std::uint64_t seed = 0;
  std::string spec_text;  // canonical text of the resolved SimSpec
  std::string engine_version;
  JobState state = JobState::Queued;
  int attempts = 0;
  int failures = 0;
  std::string worker_id;
  std::uint64_t lease_token = 0;  // 0 = never leased
  double lease_expiry = 0;        // unix s, 0 = none
  std::string last_error;
  double created_at = 0, started_at = 0, finished_at = 0;
};

// A job as the expansion of a sweep produces it.
struct NewJob {
  std::string job_key;
  double static_friction = 0, pull_off_force_n = 0, precompression_m = 0, diameter_m = 0;
  std::uint64_t seed = 0;
  std::string spec_text;
  std::string engine_version;
  std::string axis_values;  // "path=value;path=value"
};

struct SweepRow {
  std::string name;
  std::string source_text;
  std::string source_path;
  std::string resolved_text;  // canonical text of the resolved SweepSpec
};

struct SubmitCounts {
  std::int64_t sweep_id = 0;
  std::int64_t total = 0;
  std::int64_t queued_new = 0;     // inserted, or re-queued after an earlier cancel
  std::int64_t reused = 0;         // a result with the same job key is already stored
  std::int64_t pending = 0;        // already queued or leased (another sweep, or a resubmission)
  std::int64_t failed_before = 0;  // ended failed before; not re-run
};

// Writes the sweep and all its jobs in one transaction. A job whose key already exists is shared,
// not duplicated. Re-submitting the same sweep (same name, same resolved text) is idempotent and
// re-queues its cancelled jobs; the same name with a different spec is an Error.
SubmitCounts submit_sweep(Database& db, const SweepRow& sweep, const std::vector<NewJob>& jobs,
                          double now);

std::optional<JobRow> find_job(Database& db, std::string_view job_key);
std::optional<JobRow> find_job(Database& db, std::int64_t id);

// The oldest queued job that belongs to at least one active sweep.
std::optional<JobRow> next_queued_job(Database& db);
// The oldest `limit` queued jobs of active sweeps, oldest first (job placement by held beds).
std::vector<JobRow> queued_jobs(Database& db, std::int64_t limit);

// Leased jobs whose lease expired before `now`.
std::vector<JobRow> expired_leases(Database& db, double now);
std::vector<JobRow> jobs_in_state(Database& db, JobState s);

// Writes the mutable columns of `job` (state, attempts, failures, worker, lease, error, times).
void write_job(Database& db, const JobRow& job);

// Only the lease expiry and holder of a leased (or expired-but-queued) job with this token; returns
// false when the job is not held under `token` any more.
bool renew_lease(Database& db, std::int64_t job_id, std::uint64_t token, std::string_view worker_id,
                 double expiry);

// The first sweep (name, axis values) a job belongs to, for the JobSpec sent to a worker.
struct JobOrigin {
  std::string sweep_name;
  std::string axis_values;
};
JobOrigin job_origin(Database& db, std::int64_t job_id);

// Marks sweeps whose jobs are all terminal as done (with finished_at); returns how many changed.
int refresh_sweep_states(Database& db, double now);

struct CancelOutcome {
  bool found = false;
  std::int64_t cancelled = 0;
  std::int64_t kept = 0;           // shared with another active sweep
  std::vector<JobRow> revoked;     // were leased: tell their workers to stop
};
// Cancels the sweep and every queued/leased job of it that no other active sweep needs.
CancelOutcome cancel_sweep(Database& db, std::string_view name, double now);

struct SweepCounts {
  std::int64_t id = 0;
  std::string name;
  std::string state;
  std::int64_t queued = 0, leased = 0, done = 0, failed = 0, cancelled = 0, total = 0;
  double created_at = 0, finished_at = 0;
};
// One entry per sweep (all sweeps when `name` is empty), ordered by creation.
std::vector<SweepCounts> sweep_counts(Database& db, std::string_view name = {});

std::int64_t count_queued_runnable(Database& db);  // queued jobs of active sweeps

// The jobs of one sweep, in expansion order.
std::vector<JobRow> jobs_of_sweep(Database& db, std::string_view sweep_name);

}  // namespace soilsweep::db
