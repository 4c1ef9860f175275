// soilsweep health --scheduler ADDR [--timeout S]: one real round trip (a Status request) to the
// scheduler's client socket; exit 0 when it answers within the timeout, 1 otherwise. Used by the
// Kubernetes probes, systemd ExecStartPost and the Slurm script to wait for the scheduler.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "curve_options.hpp"
#include "soilsweep/scheduler/client.hpp"

namespace soilsweep::cli {

namespace {
struct HealthArgs {
  std::string scheduler = "tcp://127.0.0.1:5556";
  double timeout_s = 5.0;
  bool quiet = false;
  scheduler::curve::ClientKeyFiles keys;
};
}  // namespace

void register_health(CLI::App& app) {
  auto args = std::make_shared<HealthArgs>();
  auto* cmd = app.add_subcommand("health", "Check that the scheduler answers on its client socket (exit 0 = healthy)");
  cmd->add_option("--scheduler", args->scheduler, "The scheduler's client endpoint (default tcp://127.0.0.1:5556)")
      ->envname("SOILSWEEP_SCHEDULER");
  cmd->add_option("--timeout", args->timeout_s, "Seconds to wait for the answer (default 5)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing when healthy");
  add_curve_client_options(cmd, args->keys);
  cmd->callback([args] {
    const auto keys = load_curve_client_keys(args->keys);
    v1::ClientRequest req;
    req.mutable_status();  // all sweeps: the cheapest request that goes through the event loop and the database
    const auto t0 = std::chrono::steady_clock::now();
    v1::ClientReply reply;
    try {
      reply = scheduler::call_scheduler(args->scheduler, req, args->timeout_s, keys);
    } catch (const scheduler::ClientError& e) {
      throw ExitCode{fail(std::string("health: ") + e.what() +
                          (keys.enabled ? " (or this key is not in the scheduler's --curve-allow directory)"
                                        : " (if the scheduler uses CURVE, pass --curve-secret/--curve-server-key)"))};
    }
    if (!reply.has_status()) throw ExitCode{fail("health: the scheduler at " + args->scheduler + " sent no status")};
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (args->quiet) return;
    long long queued = 0, leased = 0;
    for (const auto& s : reply.status().sweeps()) {
      queued += s.queued();
      leased += s.leased();
    }
    std::printf("ok: scheduler %s answered in %.1f ms; up %.0f s, %d worker(s), %lld job(s) queued, %lld leased\n",
                args->scheduler.c_str(), ms, reply.status().uptime_s(), reply.status().workers_size(), queued, leased);
  });
}

}  // namespace soilsweep::cli
