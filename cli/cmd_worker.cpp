// soilsweep worker --connect tcp://HOST:PORT [--threads N] [--jobs M] [--drain] [--until-empty]
//                  [--bed-cache DIR] [--bed-cache-mb MB]
// Runs a worker daemon: takes jobs from the scheduler, runs the DEM bevameter and the fit, returns results.
#include <memory>

#include "commands.hpp"
#include "curve_options.hpp"
#include "service_common.hpp"
#include "soilsweep/worker/bed_cache.hpp"
#include "soilsweep/worker/daemon.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep::cli {
namespace {
struct WorkerArgs {
  worker::Options opt;
  std::string log_level = "info";
  scheduler::curve::ClientKeyFiles keys;  // CURVE (deploy)
  std::string bed_cache;                  // empty = default_bed_cache_dir()
  std::int64_t bed_cache_mb = worker::kDefaultBedCacheMb;
};
}  // namespace

void register_worker(CLI::App& app) {
  auto a = std::make_shared<WorkerArgs>();
  a->opt.endpoint = service::kDefaultWorkerConnect;
  auto& o = a->opt;
  auto* cmd = app.add_subcommand("worker", "Run a worker daemon connected to a scheduler");
  cmd->add_option("--connect", o.endpoint, "Scheduler worker endpoint")->default_val(o.endpoint);
  cmd->add_option("--threads", o.threads, "OpenMP threads per job (for specs with numerics.threads = 0)")
      ->default_val(o.threads)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--jobs", o.slots, "Jobs run at once")->default_val(o.slots)->check(CLI::PositiveNumber);
  cmd->add_flag("--drain", o.drain, "On SIGTERM finish the held jobs first (default: hand them back at once)");
  cmd->add_flag("--until-empty,--once", o.until_empty,
                "Exit when the scheduler has no queued job and this worker holds nothing (Slurm job arrays)");
  cmd->add_option("--spool", o.spool_dir, "Directory keeping finished results until acknowledged (default $TMPDIR/soilsweep-spool-UID)");
  cmd->add_option("--bed-cache", a->bed_cache,
                  "Directory of prepared beds kept for reuse across jobs (default $TMPDIR/soilsweep-beds-UID)");
  cmd->add_option("--bed-cache-mb", a->bed_cache_mb, "Size limit of the bed cache, MB (0 = no bed reuse)")
      ->default_val(a->bed_cache_mb)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--id", o.worker_id, "Worker id (default HOST-PID-RANDOM)");
  cmd->add_option("--heartbeat", o.heartbeat_interval_s, "Heartbeat interval, s (as the scheduler's)")
      ->default_val(o.heartbeat_interval_s);
  cmd->add_option("--liveness", o.liveness, "Missed scheduler heartbeats before reconnecting")->default_val(o.liveness);
  cmd->add_option("--reconnect-initial", o.reconnect_initial_s, "First reconnect back-off, s")
      ->default_val(o.reconnect_initial_s);
  cmd->add_option("--reconnect-max", o.reconnect_max_s, "Largest reconnect back-off, s")->default_val(o.reconnect_max_s);
  cmd->add_option("--resend", o.result_resend_s, "Re-send an unacknowledged result after, s")
      ->default_val(o.result_resend_s);
  cmd->add_option("--give-up-after", o.give_up_after_s,
                  "Exit 75 after this long without a word from the scheduler, holding no running job (0 = never), s")
      ->default_val(o.give_up_after_s)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--linger-ms", o.linger_ms, "Socket linger on close, ms")->default_val(o.linger_ms);
  cmd->add_option("--log-level", a->log_level, "trace, debug, info, warn, error, off")->default_val(a->log_level);
  add_curve_client_options(cmd, a->keys);
  cmd->callback([a] {
    a->opt.curve = load_curve_client_keys(a->keys);
    service::setup_logging(a->log_level);
    service::install_signal_handlers();
    std::unique_ptr<worker::BedCache> beds;
    if (a->bed_cache_mb > 0) {
      try {
        beds = std::make_unique<worker::BedCache>(a->bed_cache.empty() ? worker::default_bed_cache_dir() : a->bed_cache,
                                                  a->bed_cache_mb * 1000000);
      } catch (const std::exception& e) {
        throw ExitCode{fail("worker: " + std::string(e.what()))};
      }
    }
    worker::DemJobRunner runner(beds.get());
    int rc = 0;
    try {
      rc = worker::run_worker(a->opt, runner, service::term_signals());
    } catch (const std::exception& e) {
      throw ExitCode{fail("worker: " + std::string(e.what()))};
    }
    if (rc != 0) throw ExitCode{rc};
  });
}

}  // namespace soilsweep::cli
