// soilsweep scheduler --db FILE [--bind tcp://*:5555] [--client-bind tcp://*:5556] [tuning options]
// Runs the sweep scheduler: workers connect to --bind, submit/status/cancel to --client-bind.
#include <memory>

#include "commands.hpp"
#include "service_common.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/broker.hpp"

namespace soilsweep::cli {

// The tuning options shared by `scheduler` and the embedded scheduler of `sweep`.
void add_scheduler_tuning(CLI::App* cmd, scheduler::Config& c) {
  cmd->add_option("--heartbeat", c.heartbeat_interval_s, "Heartbeat interval, s (both directions)")
      ->default_val(c.heartbeat_interval_s);
  cmd->add_option("--liveness", c.liveness, "Missed heartbeats before a worker is declared lost")
      ->default_val(c.liveness);
  cmd->add_option("--lease-grace", c.lease_grace_s,
                  "A lease is kept this long after its worker's last heartbeat before the job is re-queued, s")
      ->default_val(c.lease_grace_s);
  cmd->add_option("--max-attempts", c.max_attempts, "Leases per job before it ends failed (hand-backs do not count)")
      ->default_val(c.max_attempts);
  cmd->add_option("--max-failures", c.max_deterministic_failures,
                  "Reported simulation failures (deterministic) before a job ends failed")
      ->default_val(c.max_deterministic_failures);
  cmd->add_option("--stop-wait", c.stop_wait_s, "On SIGTERM, wait this long for results of held leases, s")
      ->default_val(c.stop_wait_s);
  cmd->add_option("--resume-grace", c.resume_grace_s,
                  "At start, keep a lease from a previous run at most this long for its worker to re-adopt, s")
      ->default_val(c.resume_grace_s);
  cmd->add_option("--linger-ms", c.linger_ms, "Socket linger on close, ms")->default_val(c.linger_ms);
  cmd->add_option("--max-message-bytes", c.max_message_bytes, "Largest accepted frame (ZMQ_MAXMSGSIZE), bytes")
      ->default_val(c.max_message_bytes);
}

namespace {
struct SchedulerArgs {
  scheduler::Config cfg;
  std::string log_level = "info";
};
}  // namespace

void register_scheduler(CLI::App& app) {
  auto a = std::make_shared<SchedulerArgs>();
  a->cfg.worker_endpoint = service::kDefaultWorkerBind;
  a->cfg.client_endpoint = service::kDefaultClientBind;
  auto* cmd = app.add_subcommand("scheduler", "Run the sweep scheduler (workers connect to it; submit/status/cancel talk to it)");
  cmd->add_option("--db", a->cfg.db_path, "SQLite soil-response database (created if missing)")->required();
  cmd->add_option("--bind", a->cfg.worker_endpoint, "Worker endpoint (ZeroMQ ROUTER)")->default_val(a->cfg.worker_endpoint);
  cmd->add_option("--client-bind", a->cfg.client_endpoint, "Client endpoint for submit, status, cancel")
      ->default_val(a->cfg.client_endpoint);
  // CURVE (deploy issue): both = authenticated, encrypted sockets; neither = loopback only.
  cmd->add_option("--curve-secret", a->cfg.curve_secret_file,
                  "CURVE key pair of the scheduler (.key_secret from 'soilsweep keygen'); needs --curve-allow");
  cmd->add_option("--curve-allow", a->cfg.curve_allow_dir,
                  "Directory of the *.key public keys of admitted workers and clients; needs --curve-secret");
  cmd->add_option("--endpoints-file", a->cfg.endpoints_file,
                  "After binding, write the endpoints peers connect to here ('worker tcp://HOST:PORT', 'client ...'); "
                  "with --bind tcp://*:0 the ports are chosen by the system");
  cmd->add_option("--advertise-host", a->cfg.advertise_host,
                  "HOST written to --endpoints-file for a wildcard bind (default: this host's name)");
  add_scheduler_tuning(cmd, a->cfg);
  cmd->add_option("--log-level", a->log_level, "trace, debug, info, warn, error, off")->default_val(a->log_level);
  cmd->callback([a] {
    service::setup_logging(a->log_level);
    service::install_signal_handlers();
    a->cfg.engine_version = dem::engine_version();
    std::unique_ptr<scheduler::Broker> b;
    try {
      b = std::make_unique<scheduler::Broker>(a->cfg);
    } catch (const db::Error& e) {
      throw ExitCode{fail("--db " + a->cfg.db_path + ": " + e.what())};
    } catch (const std::exception& e) {
      throw ExitCode{fail(e.what())};
    }
    b->run(service::stop_requested());
    // The exit status says whether the sweep finished (batch scripts pass it on to the cluster engine).
    const std::int64_t left = b->unfinished_jobs();
    if (left > 0) {
      spdlog::warn("scheduler: stopped with {} job(s) of active sweeps still queued or running (exit {})", left,
                   service::kExitUnfinished);
      throw ExitCode{service::kExitUnfinished};
    }
  });
}

}  // namespace soilsweep::cli
