#include "soilsweep/db/jobs.hpp"

#include <array>

namespace soilsweep::db {
namespace {

constexpr std::array<const char*, 5> kStateNames = {"queued", "leased", "done", "failed", "cancelled"};

constexpr const char* kJobColumns =
    "id, job_key, static_friction, pull_off_force_n, precompression_m, diameter_m, seed, spec_text, "
    "engine_version, state, attempts, failures, worker_id, lease_token, lease_expiry, last_error, "
    "created_at, started_at, finished_at";

double or_zero(const Statement& st, int c) { return st.is_null(c) ? 0.0 : st.f64(c); }

JobRow read_job(const Statement& st) {
  JobRow j;
  j.id = st.i64(0);
  j.job_key = st.text(1);
  j.static_friction = st.f64(2);
  j.pull_off_force_n = st.f64(3);
  j.precompression_m = st.f64(4);
  j.diameter_m = st.f64(5);
  j.seed = static_cast<std::uint64_t>(st.i64(6));
  j.spec_text = st.text(7);
  j.engine_version = st.text(8);
  j.state = job_state_from(st.text(9));
  j.attempts = static_cast<int>(st.i64(10));
  j.failures = static_cast<int>(st.i64(11));
  j.worker_id = st.text(12);
  j.lease_token = static_cast<std::uint64_t>(st.i64(13));
  j.lease_expiry = or_zero(st, 14);
  j.last_error = st.text(15);
  j.created_at = or_zero(st, 16);
  j.started_at = or_zero(st, 17);
  j.finished_at = or_zero(st, 18);
  return j;
}

std::optional<double> nonzero(double v) {
  if (v == 0) return std::nullopt;
  return v;
}

std::vector<JobRow> read_jobs(Statement& st) {
  std::vector<JobRow> out;
  while (st.step()) out.push_back(read_job(st));
  return out;
}

}  // namespace

const char* to_string(JobState s) { return kStateNames[static_cast<size_t>(s)]; }

JobState job_state_from(std::string_view s) {
  for (size_t i = 0; i < kStateNames.size(); ++i) {
    if (s == kStateNames[i]) return static_cast<JobState>(i);
  }
  throw Error("unknown job state '" + std::string(s) + "'");
}

SubmitCounts submit_sweep(Database& db, const SweepRow& sweep, const std::vector<NewJob>& jobs,
                          double now) {
  Transaction tx(db);
  SubmitCounts c;
  {
    Statement st(db, "SELECT id, resolved_text FROM sweeps WHERE name = ?");
    st.bind(1, sweep.name);
    if (st.step()) {
      if (st.text(1) != sweep.resolved_text) {
        throw Error("sweep '" + sweep.name +
                    "' already exists with a different spec; give the new sweep another name");
      }
      c.sweep_id = st.i64(0);
    }
  }
  if (c.sweep_id == 0) {
    Statement ins(db,
                  "INSERT INTO sweeps (name, source_text, source_path, resolved_text, state, created_at) "
                  "VALUES (?, ?, ?, ?, 'active', ?)");
    ins.bind(1, sweep.name).bind(2, sweep.source_text).bind(3, sweep.source_path);
    ins.bind(4, sweep.resolved_text).bind(5, now).run();
    c.sweep_id = db.last_insert_rowid();
  } else {
    Statement up(db, "UPDATE sweeps SET state = 'active', finished_at = NULL WHERE id = ?");
    up.bind(1, c.sweep_id).run();
  }

  Statement find(db, "SELECT id, state FROM jobs WHERE job_key = ?");
  Statement ins(db,
                "INSERT INTO jobs (job_key, static_friction, pull_off_force_n, precompression_m, "
                "diameter_m, seed, spec_text, engine_version, state, created_at) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, 'queued', ?)");
  Statement requeue(db,
                    "UPDATE jobs SET state = 'queued', attempts = 0, failures = 0, last_error = NULL, "
                    "lease_expiry = NULL, finished_at = NULL WHERE id = ?");
  Statement link(db,
                 "INSERT INTO sweep_jobs (sweep_id, job_id, ordinal, axis_values) VALUES (?, ?, ?, ?) "
                 "ON CONFLICT (sweep_id, job_id) DO NOTHING");
  std::int64_t ordinal = 0;
  for (const NewJob& j : jobs) {
    std::int64_t id = 0;
    find.reset();
    find.bind(1, j.job_key);
    if (find.step()) {
      id = find.i64(0);
      switch (job_state_from(find.text(1))) {
        case JobState::Done: ++c.reused; break;
        case JobState::Queued:
        case JobState::Leased: ++c.pending; break;
        case JobState::Failed: ++c.failed_before; break;
        case JobState::Cancelled:
          requeue.reset();
          requeue.bind(1, id).run();
          ++c.queued_new;
          break;
      }
    } else {
      ins.reset();
      ins.bind(1, j.job_key).bind(2, j.static_friction).bind(3, j.pull_off_force_n);
      ins.bind(4, j.precompression_m).bind(5, j.diameter_m).bind(6, static_cast<std::int64_t>(j.seed));
      ins.bind(7, j.spec_text).bind(8, j.engine_version).bind(9, now).run();
      id = db.last_insert_rowid();
      ++c.queued_new;
    }
    link.reset();
    link.bind(1, c.sweep_id).bind(2, id).bind(3, ordinal++).bind(4, j.axis_values).run();
    ++c.total;
  }
  refresh_sweep_states(db, now);
  tx.commit();
  return c;
}

std::optional<JobRow> find_job(Database& db, std::string_view job_key) {
  Statement st(db, std::string("SELECT ") + kJobColumns + " FROM jobs WHERE job_key = ?");
  st.bind(1, job_key);
  if (!st.step()) return std::nullopt;
  return read_job(st);
}

std::optional<JobRow> find_job(Database& db, std::int64_t id) {
  Statement st(db, std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return read_job(st);
}

std::optional<JobRow> next_queued_job(Database& db) {
  Statement st(db, std::string("SELECT ") + kJobColumns +
                       " FROM jobs j WHERE state = 'queued' AND EXISTS (SELECT 1 FROM sweep_jobs sj "
                       "JOIN sweeps s ON s.id = sj.sweep_id WHERE sj.job_id = j.id AND s.state = 'active') "
                       "ORDER BY id LIMIT 1");
  if (!st.step()) return std::nullopt;
  return read_job(st);
}

std::vector<JobRow> queued_jobs(Database& db, std::int64_t limit) {
  Statement st(db, std::string("SELECT ") + kJobColumns +
                       " FROM jobs j WHERE state = 'queued' AND EXISTS (SELECT 1 FROM sweep_jobs sj "
                       "JOIN sweeps s ON s.id = sj.sweep_id WHERE sj.job_id = j.id AND s.state = 'active') "
                       "ORDER BY id LIMIT ?");
  st.bind(1, limit);
  return read_jobs(st);
}

std::vector<JobRow> expired_leases(Database& db, double now) {
  Statement st(db, std::string("SELECT ") + kJobColumns +
                       " FROM jobs WHERE state = 'leased' AND lease_expiry < ? ORDER BY id");
  st.bind(1, now);
  return read_jobs(st);
}

std::vector<JobRow> jobs_in_state(Database& db, JobState s) {
  Statement st(db, std::string("SELECT ") + kJobColumns + " FROM jobs WHERE state = ? ORDER BY id");
  st.bind(1, to_string(s));
  return read_jobs(st);
}

void write_job(Database& db, const JobRow& j) {
  Statement st(db,
               "UPDATE jobs SET state = ?, attempts = ?, failures = ?, worker_id = ?, lease_token = ?, "
               "lease_expiry = ?, last_error = ?, started_at = ?, finished_at = ? WHERE id = ?");
  st.bind(1, to_string(j.state)).bind(2, j.attempts).bind(3, j.failures);
  if (j.worker_id.empty()) {
    st.bind_null(4);
  } else {
    st.bind(4, j.worker_id);
  }
  st.bind(5, static_cast<std::int64_t>(j.lease_token));
  st.bind(6, nonzero(j.lease_expiry));
  if (j.last_error.empty()) {
    st.bind_null(7);
  } else {
    st.bind(7, j.last_error);
  }
  st.bind(8, nonzero(j.started_at)).bind(9, nonzero(j.finished_at)).bind(10, j.id);
  st.run();
  if (db.changes() != 1) throw Error("write_job: no job with id " + std::to_string(j.id));
}

bool renew_lease(Database& db, std::int64_t job_id, std::uint64_t token, std::string_view worker_id,
                 double expiry) {
  Statement st(db,
               "UPDATE jobs SET state = 'leased', worker_id = ?, lease_expiry = ? "
               "WHERE id = ? AND lease_token = ? AND state IN ('leased', 'queued')");
  st.bind(1, worker_id).bind(2, expiry).bind(3, job_id).bind(4, static_cast<std::int64_t>(token)).run();
  return db.changes() == 1;
}

JobOrigin job_origin(Database& db, std::int64_t job_id) {
  Statement st(db,
               "SELECT s.name, sj.axis_values FROM sweep_jobs sj JOIN sweeps s ON s.id = sj.sweep_id "
               "WHERE sj.job_id = ? ORDER BY (s.state = 'active') DESC, s.id LIMIT 1");
  st.bind(1, job_id);
  if (!st.step()) return {};
  return {st.text(0), st.text(1)};
}

int refresh_sweep_states(Database& db, double now) {
  Statement st(db,
               "UPDATE sweeps SET state = 'done', finished_at = ? WHERE state = 'active' AND NOT EXISTS "
               "(SELECT 1 FROM sweep_jobs sj JOIN jobs j ON j.id = sj.job_id WHERE sj.sweep_id = sweeps.id "
               "AND j.state IN ('queued', 'leased'))");
  st.bind(1, now).run();
  return db.changes();
}

CancelOutcome cancel_sweep(Database& db, std::string_view name, double now) {
  Transaction tx(db);
  CancelOutcome out;
  std::int64_t sweep_id = 0;
  {
    Statement st(db, "SELECT id FROM sweeps WHERE name = ?");
    st.bind(1, name);
    if (!st.step()) return out;
    sweep_id = st.i64(0);
  }
  out.found = true;
  Statement sel(db, std::string("SELECT ") + kJobColumns +
                        " FROM jobs j WHERE state IN ('queued', 'leased') AND id IN "
                        "(SELECT job_id FROM sweep_jobs WHERE sweep_id = ?1) AND EXISTS "
                        "(SELECT 1 FROM sweep_jobs sj JOIN sweeps s ON s.id = sj.sweep_id WHERE "
                        "sj.job_id = j.id AND s.id != ?1 AND s.state = 'active')");
  sel.bind(1, sweep_id);
  out.kept = static_cast<std::int64_t>(read_jobs(sel).size());
  Statement mine(db, std::string("SELECT ") + kJobColumns +
                         " FROM jobs j WHERE state IN ('queued', 'leased') AND id IN "
                         "(SELECT job_id FROM sweep_jobs WHERE sweep_id = ?1) AND NOT EXISTS "
                         "(SELECT 1 FROM sweep_jobs sj JOIN sweeps s ON s.id = sj.sweep_id WHERE "
                         "sj.job_id = j.id AND s.id != ?1 AND s.state = 'active')");
  mine.bind(1, sweep_id);
  for (JobRow& j : read_jobs(mine)) {
    if (j.state == JobState::Leased) out.revoked.push_back(j);
    j.state = JobState::Cancelled;
    j.lease_expiry = 0;
    j.finished_at = now;
    j.last_error = "cancelled";
    write_job(db, j);
    ++out.cancelled;
  }
  Statement up(db, "UPDATE sweeps SET state = 'cancelled', finished_at = ? WHERE id = ? AND state = 'active'");
  up.bind(1, now).bind(2, sweep_id).run();
  tx.commit();
  return out;
}

std::vector<SweepCounts> sweep_counts(Database& db, std::string_view name) {
  Statement st(db,
               "SELECT s.id, s.name, s.state, s.created_at, s.finished_at, "
               "SUM(j.state = 'queued'), SUM(j.state = 'leased'), SUM(j.state = 'done'), "
               "SUM(j.state = 'failed'), SUM(j.state = 'cancelled'), COUNT(j.id) "
               "FROM sweeps s LEFT JOIN sweep_jobs sj ON sj.sweep_id = s.id LEFT JOIN jobs j ON j.id = sj.job_id "
               "WHERE ?1 = '' OR s.name = ?1 GROUP BY s.id ORDER BY s.id");
  st.bind(1, name);
  std::vector<SweepCounts> out;
  while (st.step()) {
    SweepCounts c;
    c.id = st.i64(0);
    c.name = st.text(1);
    c.state = st.text(2);
    c.created_at = or_zero(st, 3);
    c.finished_at = or_zero(st, 4);
    c.queued = st.i64(5);
    c.leased = st.i64(6);
    c.done = st.i64(7);
    c.failed = st.i64(8);
    c.cancelled = st.i64(9);
    c.total = st.i64(10);
    out.push_back(c);
  }
  return out;
}

std::int64_t count_queued_runnable(Database& db) {
  Statement st(db,
               "SELECT COUNT(*) FROM jobs j WHERE state = 'queued' AND EXISTS (SELECT 1 FROM sweep_jobs sj "
               "JOIN sweeps s ON s.id = sj.sweep_id WHERE sj.job_id = j.id AND s.state = 'active')");
  st.step();
  return st.i64(0);
}

std::vector<JobRow> jobs_of_sweep(Database& db, std::string_view sweep_name) {
  Statement q(db,
              "SELECT j.id FROM jobs j JOIN sweep_jobs sj ON sj.job_id = j.id JOIN sweeps s ON s.id = sj.sweep_id "
              "WHERE s.name = ? ORDER BY sj.ordinal");
  q.bind(1, sweep_name);
  std::vector<JobRow> out;
  while (q.step()) {
    if (auto j = find_job(db, q.i64(0))) out.push_back(std::move(*j));
  }
  return out;
}

}  // namespace soilsweep::db
