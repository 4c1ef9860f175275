// soilsweep sweep SWEEP --workers N --db FILE: the embedded service. An in-process scheduler on
// loopback and N local `soilsweep worker` processes run the sweep to the end; a progress bar while
// it runs, a summary table at the end; exit 0 when every job is done (3 when some failed).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "embedded_service.hpp"
#include "result_format.hpp"
#include "service_common.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/broker.hpp"
#include "soilsweep/scheduler/client.hpp"

namespace soilsweep::cli {
namespace {

struct SweepArgs {
  std::string file, db;
  int workers = 2;
  int threads = 1;
  int jobs = 1;
  scheduler::Config cfg;
  std::string log_level = "warn";
  std::string spool;
  std::string bed_cache;
  std::int64_t bed_cache_mb = -1;  // -1 = the worker's default
};

LocalWorkerOptions worker_options(const SweepArgs& a) {
  return {a.threads, a.jobs, a.cfg.heartbeat_interval_s, a.cfg.liveness, a.log_level, a.spool, a.bed_cache, a.bed_cache_mb};
}

int summary(const SweepArgs& a, const std::string& name, double wall_s) {
  auto d = db::Database::open(a.db, {db::OpenMode::ReadOnly});
  db::ReadTransaction snapshot(d);
  const auto counts = db::sweep_counts(d, name);
  db::ResultFilter f;
  f.sweep = name;
  const auto rows = db::query_results(d, f);
  std::printf("%s\n", service::result_table_header());
  for (const auto& r : rows) std::printf("%s\n", service::result_table_row(r).c_str());
  int bad = 0;
  for (const auto& j : db::jobs_of_sweep(d, name)) {
    if (j.state == db::JobState::Failed || j.state == db::JobState::Cancelled) {
      std::printf("%-12s  %s after %d attempt(s): %s\n", j.job_key.substr(0, 12).c_str(), db::to_string(j.state),
                  j.attempts, j.last_error.c_str());
      ++bad;
    }
  }
  if (!counts.empty()) {
    const auto& c = counts.front();
    std::printf("sweep '%s': %lld jobs: %lld done, %lld failed, %lld cancelled in %s (%d worker(s)); database %s\n",
                name.c_str(), static_cast<long long>(c.total), static_cast<long long>(c.done),
                static_cast<long long>(c.failed), static_cast<long long>(c.cancelled),
                service::duration_text(wall_s).c_str(), a.workers, a.db.c_str());
  }
  return bad == 0 ? 0 : 3;
}

void run_sweep(SweepArgs& a) {
  if (a.file.empty() || a.db.empty())
    throw ExitCode{fail("sweep: give a sweep file and --db FILE (or use 'sweep expand FILE')", 2)};
  service::setup_logging(a.log_level);
  service::install_signal_handlers();
  const double t0 = mono_s();
  v1::ClientRequest req;
  *req.mutable_submit() = service::load_submission(a.file, dem::engine_version());
  const std::string name = req.submit().sweep().name();

  a.cfg.db_path = a.db;
  EmbeddedService svc(a.cfg);
  v1::SubmitReply sub;
  try {
    sub = scheduler::call_scheduler(svc.client_endpoint(), req).submit();
  } catch (const scheduler::ClientError& e) {
    throw ExitCode{fail(e.what())};
  }
  std::fprintf(stderr, "sweep '%s': %lld jobs: %lld to run, %lld reused from %s, %lld failed before; %d worker(s)\n",
               name.c_str(), static_cast<long long>(sub.jobs_total()),
               static_cast<long long>(sub.jobs_new() + sub.jobs_pending()), static_cast<long long>(sub.jobs_reused()),
               a.db.c_str(), static_cast<long long>(sub.jobs_failed_before()), a.workers);

  svc.start_workers(worker_options(a), a.workers);
  const bool tty = isatty(STDERR_FILENO) != 0;
  long long last_done = -1;
  v1::ClientRequest sreq;
  sreq.mutable_status()->set_sweep_name(name);
  int rc = 0;
  for (;;) {
    if (service::stop_requested()) {
      std::fprintf(stderr, "\nsweep: interrupted; workers hand their jobs back (the sweep resumes when run again)\n");
      rc = 130;
      break;
    }
    v1::StatusReply s;
    try {
      s = scheduler::call_scheduler(svc.client_endpoint(), sreq).status();
    } catch (const scheduler::ClientError& e) {
      spdlog::warn("sweep: {}", e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    const auto& c = s.sweeps(0);
    const long long finished = c.done() + c.failed() + c.cancelled();
    if (tty) {
      std::fprintf(stderr, "\r%s %lld/%lld done, %lld running, %lld failed, ETA %s   ",
                   service::progress_bar(c.total() ? static_cast<double>(finished) / static_cast<double>(c.total()) : 1).c_str(),
                   static_cast<long long>(c.done()), static_cast<long long>(c.total()),
                   static_cast<long long>(c.leased()), static_cast<long long>(c.failed()),
                   service::duration_text(s.eta_s()).c_str());
    } else if (finished != last_done) {
      std::fprintf(stderr, "progress: %lld/%lld finished (%lld done, %lld failed)\n", finished,
                   static_cast<long long>(c.total()), static_cast<long long>(c.done()),
                   static_cast<long long>(c.failed()));
    }
    last_done = finished;
    if (c.state() != "active") break;
    if (!svc.tend()) {
      std::fprintf(stderr, "\nsweep: every worker process died; giving up (the sweep resumes when run again)\n");
      rc = 1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  if (tty) std::fprintf(stderr, "\n");
  svc.stop(10.0);
  if (rc != 0) throw ExitCode{rc};
  const int s = summary(a, name, mono_s() - t0);
  if (s != 0) throw ExitCode{s};
}

}  // namespace

void register_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App& cmd = sweep_command(app);
  cmd.add_option("sweep", a->file, "SweepSpec file to run (text format or .json)");
  cmd.add_option("--db", a->db, "SQLite soil-response database (created if missing; results are reused)");
  cmd.add_option("--workers", a->workers, "Local worker processes")->default_val(a->workers)->check(CLI::PositiveNumber);
  cmd.add_option("--threads", a->threads, "OpenMP threads per job (specs with numerics.threads = 0)")
      ->default_val(a->threads);
  cmd.add_option("--jobs-per-worker", a->jobs, "Jobs each worker runs at once")->default_val(a->jobs);
  cmd.add_option("--spool", a->spool, "Workers' result spool directory (default $TMPDIR/soilsweep-spool-UID)");
  cmd.add_option("--bed-cache", a->bed_cache,
                 "Workers' directory of prepared beds for reuse (default $TMPDIR/soilsweep-beds-UID)");
  cmd.add_option("--bed-cache-mb", a->bed_cache_mb, "Workers' bed cache size limit, MB (0 = no bed reuse)")
      ->check(CLI::NonNegativeNumber);
  add_scheduler_tuning(&cmd, a->cfg);
  cmd.add_option("--log-level", a->log_level, "Log level of the scheduler and the workers")->default_val(a->log_level);
  cmd.callback([a, &cmd] {
    if (cmd.got_subcommand("expand")) return;
    run_sweep(*a);
  });
}

}  // namespace soilsweep::cli
