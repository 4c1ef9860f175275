// The job state machine (see job_book.hpp).
#include "soilsweep/scheduler/job_book.hpp"

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <sstream>

#include "soilsweep/db/results.hpp"
#include "soilsweep/scheduler/expand.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::scheduler {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) out.push_back(part);
  return out;
}

}  // namespace

v1::SchedulerMessage make_ack(const std::string& job_key, std::uint64_t token, v1::Ack::Kind kind) {
  v1::SchedulerMessage m;
  auto* a = m.mutable_ack();
  a->set_job_key(job_key);
  a->set_lease_token(token);
  a->set_kind(kind);
  return m;
}

v1::SchedulerMessage make_reject(const std::string& job_key, std::uint64_t token, const std::string& reason) {
  v1::SchedulerMessage m;
  auto* r = m.mutable_reject();
  r->set_job_key(job_key);
  r->set_lease_token(token);
  r->set_reason(reason);
  return m;
}

v1::SchedulerMessage make_revoke(const std::string& job_key, std::uint64_t token, const std::string& reason) {
  v1::SchedulerMessage m;
  auto* r = m.mutable_revoke();
  r->set_job_key(job_key);
  r->set_lease_token(token);
  r->set_reason(reason);
  return m;
}

JobBook::JobBook(db::Database& db, const Config& cfg, const Clock& clock)
    : db_(db), cfg_(cfg), clock_(clock), rng_(std::random_device{}()) {}

void store_result(db::Database& db, db::JobRow& j, std::uint64_t lease_token, const std::string& worker_id,
                  const v1::JobResult& result, double now) {
  db::insert_result(db, j.id, lease_token, worker_id, result, now);
  j.state = db::JobState::Done;
  j.finished_at = now;
  j.lease_expiry = 0;
  j.last_error.clear();
  j.worker_id = worker_id;
  db::write_job(db, j);
  db::refresh_sweep_states(db, now);
}

void store_final_failure(db::Database& db, db::JobRow& j, const std::string& error, double now) {
  j.state = db::JobState::Failed;
  j.finished_at = now;
  j.lease_expiry = 0;
  j.last_error = error;
  db::write_job(db, j);
  db::refresh_sweep_states(db, now);
}

void begin_local_attempt(db::JobRow& j, double now) {
  j.attempts += 1;
  j.lease_token = 1;
  if (j.started_at == 0) j.started_at = now;
}

db::NewJob job_row(const v1::SimSpec& s, const std::string& job_key, const std::string& engine_version) {
  db::NewJob n;
  n.job_key = job_key;
  n.static_friction = s.material().static_friction();
  n.pull_off_force_n = s.material().eepa().pull_off_force_n();
  n.precompression_m = s.bed().precompression_m();
  n.diameter_m = s.bevameter().diameter_m();
  n.seed = s.numerics().seed();
  n.spec_text = spec::canonical_text(s);
  n.engine_version = engine_version;
  return n;
}

v1::SubmitReply JobBook::submit(const v1::SubmitRequest& req) {
  const std::string where = req.source_path().empty() ? "submitted sweep" : req.source_path();
  const auto jobs = expand_sweep(req.sweep(), where, cfg_.engine_version, "");
  std::vector<db::NewJob> rows;
  rows.reserve(jobs.size());
  for (const auto& js : jobs) {
    db::NewJob n = job_row(js.spec(), js.job_key(), cfg_.engine_version);
    for (int a = 0; a < js.axis_values_size() && a < req.sweep().axes_size(); ++a) {
      if (a) n.axis_values += ';';
      n.axis_values += req.sweep().axes(a).path() + "=" + js.axis_values(a);
    }
    rows.push_back(std::move(n));
  }
  db::SweepRow sw{req.sweep().name(), req.source_text(), req.source_path(), spec::canonical_text(req.sweep())};
  const auto c = db::submit_sweep(db_, sw, rows, clock_.now_s());
  v1::SubmitReply r;
  r.set_sweep_name(req.sweep().name());
  r.set_jobs_total(c.total);
  r.set_jobs_new(c.queued_new);
  r.set_jobs_reused(c.reused);
  r.set_jobs_pending(c.pending);
  r.set_jobs_failed_before(c.failed_before);
  spdlog::info("sweep '{}' submitted: {} jobs, {} new, {} reused, {} pending, {} failed before", sw.name, c.total,
               c.queued_new, c.reused, c.pending, c.failed_before);
  return r;
}

int JobBook::placement_rank(const spec::BedKeys& k, const BedPlacement& p) {
  const auto has = [](const std::set<std::string>* s, const std::string& key) {
    return s && !key.empty() && s->count(key) != 0;
  };
  const std::string& final_bed = k.precompressed.empty() ? k.settled : k.precompressed;
  if (has(p.mine, final_bed)) return 4;
  if (has(p.mine, k.settled) && !has(p.others, k.precompressed)) return 2;
  if (!has(p.others, k.settled)) return 1;
  return 0;
}

const spec::BedKeys* JobBook::job_bed_keys(const db::JobRow& j, int threads, const std::string& engine_version) {
  const auto key = std::make_tuple(j.id, threads, engine_version);
  auto it = bed_keys_.find(key);
  if (it != bed_keys_.end()) return &it->second;
  v1::SimSpec s;
  if (!google::protobuf::TextFormat::ParseFromString(j.spec_text, &s)) return nullptr;
  if (bed_keys_.size() > 100000) bed_keys_.clear();
  return &bed_keys_.emplace(key, spec::bed_keys(s, threads, engine_version)).first->second;
}

std::optional<db::JobRow> JobBook::pick(const BedPlacement* place) {
  if (!place) return db::next_queued_job(db_);
  auto jobs = db::queued_jobs(db_, kPlacementWindow);
  if (jobs.empty()) return std::nullopt;
  std::size_t best = 0;
  int best_rank = -1;
  for (std::size_t i = 0; i < jobs.size() && best_rank < 4; ++i) {
    const spec::BedKeys* k = job_bed_keys(jobs[i], place->threads, place->engine_version);
    const int r = k ? placement_rank(*k, *place) : 5;  // unparsable: take it now, it is failed below
    if (r > best_rank) {
      best_rank = r;
      best = i;
    }
  }
  return std::move(jobs[best]);
}

std::optional<v1::Assign> JobBook::lease(const std::string& worker_id, const BedPlacement* place) {
  for (;;) {
    const double now = clock_.now_s();
    db::Transaction tx(db_);
    auto j = pick(place);
    if (!j) return std::nullopt;
    v1::JobSpec js;
    if (!google::protobuf::TextFormat::ParseFromString(j->spec_text, js.mutable_spec())) {
      j->state = db::JobState::Failed;
      j->last_error = "stored spec text does not parse";
      j->finished_at = now;
      db::write_job(db_, *j);
      db::refresh_sweep_states(db_, now);
      tx.commit();
      spdlog::error("job {}: stored spec text does not parse; marked failed", j->job_key);
      continue;
    }
    std::uint64_t token = 0;
    while (token == 0 || token == j->lease_token) token = rng_() >> 1;  // fits SQLite's signed 64 bits
    j->state = db::JobState::Leased;
    j->attempts += 1;
    j->lease_token = token;
    j->worker_id = worker_id;
    j->lease_expiry = now + cfg_.lease_grace_s;
    if (j->started_at == 0) j->started_at = now;
    db::write_job(db_, *j);
    const auto origin = db::job_origin(db_, j->id);
    tx.commit();
    js.set_job_key(j->job_key);
    js.set_sweep_name(origin.sweep_name);
    for (const auto& kv : split(origin.axis_values, ';')) {
      const auto eq = kv.find('=');
      js.add_axis_values(eq == std::string::npos ? kv : kv.substr(eq + 1));
    }
    v1::Assign a;
    *a.mutable_job() = std::move(js);
    a.set_lease_token(token);
    a.set_attempt(j->attempts);
    return a;
  }
}

std::optional<v1::SchedulerMessage> JobBook::on_result(const std::string& worker_id, const v1::WorkerResult& m,
                                                       std::string& why) {
  const double now = clock_.now_s();
  db::Transaction tx(db_);
  auto j = db::find_job(db_, m.job_key());
  if (!j) {
    why = "result for unknown job '" + m.job_key() + "'";
    return std::nullopt;
  }
  if (m.result().job_key() != m.job_key()) {
    why = "result envelope for job '" + m.job_key() + "' carries a result for '" + m.result().job_key() + "'";
    return std::nullopt;
  }
  if (auto tok = db::stored_result_token(db_, j->id)) {
    if (*tok == m.lease_token()) {
      why = "duplicate result (already stored)";
      return make_ack(m.job_key(), m.lease_token(), v1::Ack::RESULT_STORED);
    }
    why = "stale lease token: the job's result came from another attempt";
    return make_reject(m.job_key(), m.lease_token(), why);
  }
  // The current attempt, also after its lease expired as long as no other attempt was leased, and
  // after a cancel (the work is done; keep it).
  const bool live = j->state == db::JobState::Leased || j->state == db::JobState::Queued ||
                    j->state == db::JobState::Cancelled;
  if (!live || j->lease_token != m.lease_token()) {
    why = "stale lease token";
    return make_reject(m.job_key(), m.lease_token(), why);
  }
  store_result(db_, *j, m.lease_token(), worker_id, m.result(), now);
  tx.commit();
  ++results_stored_;
  return make_ack(m.job_key(), m.lease_token(), v1::Ack::RESULT_STORED);
}

void JobBook::end_attempt(db::JobRow& j, const std::string& error, bool deterministic) {
  j.last_error = error;
  j.lease_expiry = 0;
  if (deterministic) ++j.failures;
  const bool give_up =
      j.attempts >= cfg_.max_attempts || (deterministic && j.failures >= cfg_.max_deterministic_failures);
  if (give_up) {
    j.state = db::JobState::Failed;
    j.finished_at = clock_.now_s();
    spdlog::warn("job {} failed after {} attempt(s): {}", j.job_key, j.attempts, error);
  } else {
    j.state = db::JobState::Queued;
    spdlog::info("job {} re-queued after attempt {}: {}", j.job_key, j.attempts, error);
  }
}

std::optional<v1::SchedulerMessage> JobBook::on_failure(const std::string& worker_id, const v1::WorkerFailure& m,
                                                        std::string& why) {
  db::Transaction tx(db_);
  auto j = db::find_job(db_, m.job_key());
  if (!j) {
    why = "failure for unknown job '" + m.job_key() + "'";
    return std::nullopt;
  }
  if (j->state != db::JobState::Leased || j->lease_token != m.lease_token()) {
    why = "stale lease token";
    return make_reject(m.job_key(), m.lease_token(), why);
  }
  end_attempt(*j, m.error().empty() ? "failed (no message) on " + worker_id : m.error(), m.deterministic());
  db::write_job(db_, *j);
  db::refresh_sweep_states(db_, clock_.now_s());
  tx.commit();
  return make_ack(m.job_key(), m.lease_token(), v1::Ack::FAILURE_RECORDED);
}

std::optional<v1::SchedulerMessage> JobBook::on_hand_back(const std::string& worker_id,
                                                          const v1::WorkerHandBack& m, std::string& why) {
  db::Transaction tx(db_);
  auto j = db::find_job(db_, m.job_key());
  if (!j) {
    why = "hand-back of unknown job '" + m.job_key() + "'";
    return std::nullopt;
  }
  if (j->state != db::JobState::Leased || j->lease_token != m.lease_token()) {
    why = "stale lease token";
    return make_reject(m.job_key(), m.lease_token(), why);
  }
  j->state = db::JobState::Queued;
  j->attempts = std::max(0, j->attempts - 1);  // a hand-back is not a failed attempt
  j->lease_expiry = 0;
  j->last_error = "handed back by " + worker_id + (m.reason().empty() ? "" : ": " + m.reason());
  db::write_job(db_, *j);
  tx.commit();
  return make_ack(m.job_key(), m.lease_token(), v1::Ack::HANDED_BACK);
}

JobBook::Renewal JobBook::renew(const std::string& worker_id, const std::string& job_key, std::uint64_t token) {
  auto j = db::find_job(db_, job_key);
  if (!j) return Renewal::Unknown;
  if (j->state == db::JobState::Done) {
    auto tok = db::stored_result_token(db_, j->id);
    return tok && *tok == token ? Renewal::Finished : Renewal::Revoke;
  }
  if (j->lease_token != token) return Renewal::Revoke;
  if (j->state == db::JobState::Leased && j->worker_id == worker_id &&
      j->lease_expiry - clock_.now_s() > 0.75 * cfg_.lease_grace_s) {
    return Renewal::Renewed;  // renewed recently: spare the disk a commit per heartbeat
  }
  if (db::renew_lease(db_, j->id, token, worker_id, clock_.now_s() + cfg_.lease_grace_s)) {
    if (j->state == db::JobState::Queued) spdlog::info("job {}: lease re-adopted by {}", job_key, worker_id);
    return Renewal::Renewed;
  }
  return Renewal::Revoke;
}

std::vector<db::JobRow> JobBook::expire_leases() {
  const double now = clock_.now_s();
  db::Transaction tx(db_);
  auto expired = db::expired_leases(db_, now);
  for (auto j : expired) {
    end_attempt(j,
                "lease expired: no heartbeat from worker " + j.worker_id + " for " +
                    std::to_string(static_cast<int>(cfg_.lease_grace_s)) + " s (worker lost)",
                false);
    db::write_job(db_, j);
  }
  if (!expired.empty()) db::refresh_sweep_states(db_, now);
  tx.commit();
  return expired;
}

db::CancelOutcome JobBook::cancel(const std::string& sweep_name) {
  return db::cancel_sweep(db_, sweep_name, clock_.now_s());
}

std::vector<db::SweepCounts> JobBook::counts(const std::string& sweep_name) {
  return db::sweep_counts(db_, sweep_name);
}

std::int64_t JobBook::queued() { return db::count_queued_runnable(db_); }

}  // namespace soilsweep::scheduler
