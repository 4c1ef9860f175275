// soilsweep cancel SWEEP --scheduler tcp://HOST:PORT
// Cancels a sweep: its queued and running jobs that no other active sweep needs.
#include <memory>

#include "commands.hpp"
#include "curve_options.hpp"
#include "service_common.hpp"
#include "soilsweep/scheduler/client.hpp"

namespace soilsweep::cli {
namespace {
struct CancelArgs {
  std::string sweep;
  std::string scheduler = service::kDefaultScheduler;
  double timeout_s = 10;
  scheduler::curve::ClientKeyFiles keys;  // CURVE (deploy)
};
}  // namespace

void register_cancel(CLI::App& app) {
  auto a = std::make_shared<CancelArgs>();
  auto* cmd = app.add_subcommand("cancel", "Cancel a sweep on a running scheduler");
  cmd->add_option("sweep", a->sweep, "Sweep name (or the sweep file)")->required();
  cmd->add_option("--scheduler", a->scheduler, "Scheduler client endpoint")->default_val(a->scheduler);
  cmd->add_option("--timeout", a->timeout_s, "Seconds to wait for the scheduler's reply")->default_val(a->timeout_s);
  add_curve_client_options(cmd, a->keys);
  cmd->callback([a] {
    v1::ClientRequest req;
    req.mutable_cancel()->set_sweep_name(service::sweep_name_of(a->sweep));
    try {
      const auto r = scheduler::call_scheduler(a->scheduler, req, a->timeout_s, load_curve_client_keys(a->keys)).cancel();
      std::printf("sweep '%s' cancelled: %lld job(s) cancelled, %lld kept (needed by another sweep)\n",
                  r.sweep_name().c_str(), static_cast<long long>(r.jobs_cancelled()),
                  static_cast<long long>(r.jobs_kept()));
    } catch (const scheduler::ClientError& e) {
      throw ExitCode{fail(e.what())};
    }
  });
}

}  // namespace soilsweep::cli
