#pragma once
// The BatchRuns of `calibrate` (analysis/calibrate.hpp): every lattice point is a sweep submitted to
// a scheduler (a running one, or the embedded one of this process); results come back over the
// client socket (the `results` request), so the client needs no access to the scheduler's database.
#include <functional>
#include <memory>
#include <string>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/scheduler/curve_keys.hpp"

namespace soilsweep::cli {

struct SchedulerRunsOptions {
  std::string endpoint;
  scheduler::curve::ClientKeys keys;
  double poll_s = 1.0;
  double timeout_s = 30.0;               // per request
  std::function<bool()> tend;            // embedded: restart dead workers; false = none left
  std::function<bool()> interrupted;     // Ctrl-C seen
};

std::unique_ptr<analysis::calibrate::BatchRuns> make_scheduler_runs(SchedulerRunsOptions o);

}  // namespace soilsweep::cli
