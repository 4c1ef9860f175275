// soilsweep submit SWEEP --scheduler tcp://HOST:PORT [--json]
// Sends a sweep to a running scheduler; prints how many jobs are new and how many were reused.
#include <memory>

#include "commands.hpp"
#include "curve_options.hpp"
#include "service_common.hpp"
#include "soilsweep/analysis/json.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/client.hpp"

namespace soilsweep::cli {
namespace {
struct SubmitArgs {
  std::string file;
  std::string scheduler = service::kDefaultScheduler;
  double timeout_s = 60;
  bool json = false;
  scheduler::curve::ClientKeyFiles keys;  // CURVE (deploy)
};
}  // namespace

void register_submit(CLI::App& app) {
  auto a = std::make_shared<SubmitArgs>();
  auto* cmd = app.add_subcommand("submit", "Submit a sweep to a running scheduler");
  cmd->add_option("sweep", a->file, "SweepSpec file (text format or .json)")->required();
  cmd->add_option("--scheduler", a->scheduler, "Scheduler client endpoint")->default_val(a->scheduler);
  cmd->add_option("--timeout", a->timeout_s, "Seconds to wait for the scheduler's reply")->default_val(a->timeout_s);
  cmd->add_flag("--json", a->json, "Print the reply as one JSON object");
  add_curve_client_options(cmd, a->keys);
  cmd->callback([a] {
    v1::ClientRequest req;
    *req.mutable_submit() = service::load_submission(a->file, dem::engine_version());
    v1::ClientReply reply;
    try {
      reply = scheduler::call_scheduler(a->scheduler, req, a->timeout_s, load_curve_client_keys(a->keys));
    } catch (const scheduler::ClientError& e) {
      throw ExitCode{fail(e.what())};
    }
    const auto& r = reply.submit();
    if (a->json) {
      const analysis::Json j = {{"sweep", r.sweep_name()},       {"jobs", r.jobs_total()},
                                {"new", r.jobs_new()},           {"reused", r.jobs_reused()},
                                {"pending", r.jobs_pending()},   {"failed_before", r.jobs_failed_before()}};
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("sweep '%s': %lld jobs: %lld queued, %lld reused (result already stored), %lld already pending, "
                  "%lld failed before\n",
                  r.sweep_name().c_str(), static_cast<long long>(r.jobs_total()), static_cast<long long>(r.jobs_new()),
                  static_cast<long long>(r.jobs_reused()), static_cast<long long>(r.jobs_pending()),
                  static_cast<long long>(r.jobs_failed_before()));
    }
  });
}

}  // namespace soilsweep::cli
