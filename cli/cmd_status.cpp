// soilsweep status [SWEEP] --scheduler tcp://HOST:PORT [--watch] [--json]
// Jobs by state, throughput, ETA and workers; a progress bar on a terminal.
#include <unistd.h>

#include <chrono>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "curve_options.hpp"
#include "service_common.hpp"
#include "soilsweep/analysis/json.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/client.hpp"

namespace soilsweep::cli {
namespace {
struct StatusArgs {
  std::string sweep;
  std::string scheduler = service::kDefaultScheduler;
  bool watch = false;
  bool json = false;
  double interval_s = 2;
  double timeout_s = 10;
  scheduler::curve::ClientKeyFiles keys;  // CURVE (deploy)
};

// One line per refresh: the counts per state of each sweep, workers, throughput and ETA (null when
// unknown).
analysis::Json status_json(const v1::StatusReply& s) {
  analysis::Json sweeps = analysis::Json::array();
  for (const auto& w : s.sweeps())
    sweeps.push_back({{"name", w.name()}, {"state", w.state()}, {"total", w.total()}, {"queued", w.queued()},
                      {"leased", w.leased()}, {"done", w.done()}, {"failed", w.failed()}, {"cancelled", w.cancelled()}});
  return {{"sweeps", std::move(sweeps)},
          {"workers", s.workers_size()},
          {"jobs_per_min", analysis::json_number(s.jobs_per_min())},
          {"eta_s", s.eta_s() < 0 ? analysis::Json() : analysis::json_number(s.eta_s())}};
}

std::string status_text(const v1::StatusReply& s, bool bar) {
  std::string o;
  char b[512];
  if (s.sweeps_size() == 0) o += "no sweeps\n";
  for (const auto& w : s.sweeps()) {
    const double frac = w.total() ? static_cast<double>(w.done() + w.failed() + w.cancelled()) / static_cast<double>(w.total()) : 1;
    std::snprintf(b, sizeof b, "sweep '%s' (%s): %lld/%lld done, %lld running, %lld queued, %lld failed, %lld cancelled",
                  w.name().c_str(), w.state().c_str(), static_cast<long long>(w.done()),
                  static_cast<long long>(w.total()), static_cast<long long>(w.leased()),
                  static_cast<long long>(w.queued()), static_cast<long long>(w.failed()),
                  static_cast<long long>(w.cancelled()));
    o += b;
    if (bar) o += "  " + service::progress_bar(frac);
    o += "\n";
  }
  std::snprintf(b, sizeof b, "throughput %.1f jobs/min, ETA %s, %d worker(s)\n", s.jobs_per_min(),
                service::duration_text(s.eta_s()).c_str(), s.workers_size());
  o += b;
  for (const auto& w : s.workers()) {
    std::snprintf(b, sizeof b, "  %s: %d/%d busy%s", w.worker_id().c_str(), w.leases(), w.slots(),
                  w.draining() ? " (draining)" : "");
    o += b;
    for (const auto& p : w.progress()) {
      std::snprintf(b, sizeof b, "  %s %s %.2f/%.2f s, %.2e sphere-steps/s", p.job_key().substr(0, 12).c_str(),
                    dem::stage_name(static_cast<dem::Stage>(p.stage())), p.sim_time_s(), p.total_time_s(),
                    p.sphere_steps_per_s());
      o += b;
    }
    o += "\n";
  }
  return o;
}

bool all_finished(const v1::StatusReply& s) {
  for (const auto& w : s.sweeps())
    if (w.state() == "active") return false;
  return true;
}
}  // namespace

void register_status(CLI::App& app) {
  auto a = std::make_shared<StatusArgs>();
  auto* cmd = app.add_subcommand("status", "Show jobs by state, throughput, ETA and workers of a running scheduler");
  cmd->add_option("sweep", a->sweep, "Only this sweep (name or sweep file)");
  cmd->add_option("--scheduler", a->scheduler, "Scheduler client endpoint")->default_val(a->scheduler);
  cmd->add_flag("--watch", a->watch, "Refresh until every shown sweep has finished");
  cmd->add_option("--interval", a->interval_s, "Refresh interval with --watch, s")->default_val(a->interval_s);
  cmd->add_option("--timeout", a->timeout_s, "Seconds to wait for the scheduler's reply")->default_val(a->timeout_s);
  cmd->add_flag("--json", a->json, "One JSON object (per refresh) with the counts per state");
  add_curve_client_options(cmd, a->keys);
  cmd->callback([a] {
    service::install_signal_handlers();
    const auto keys = load_curve_client_keys(a->keys);
    v1::ClientRequest req;
    req.mutable_status()->set_sweep_name(a->sweep.empty() ? "" : service::sweep_name_of(a->sweep));
    const bool tty = isatty(STDOUT_FILENO) != 0;
    for (;;) {
      v1::StatusReply s;
      try {
        s = scheduler::call_scheduler(a->scheduler, req, a->timeout_s, keys).status();
      } catch (const scheduler::ClientError& e) {
        throw ExitCode{fail(e.what())};
      }
      if (a->json) {
        std::printf("%s\n", status_json(s).dump().c_str());
      } else {
        if (a->watch && tty) std::printf("\033[H\033[J");
        std::printf("%s", status_text(s, tty).c_str());
      }
      std::fflush(stdout);
      if (!a->watch || all_finished(s) || service::stop_requested()) break;
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(a->interval_s * 1000));
      while (std::chrono::steady_clock::now() < until && !service::stop_requested())
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
}

}  // namespace soilsweep::cli
