#pragma once
// The two ways cli/ gets an analysis's simulations done (analysis/run_service.hpp): in this process
// through the worker's job runner, stored through the scheduler's one writer of job state; or
// submitted to a running scheduler as one sweep per job.
#include <memory>
#include <string>

#include "soilsweep/analysis/run_service.hpp"

namespace soilsweep::cli {

// mode "local" (threads per run) or "submit" (the scheduler's client address).
std::unique_ptr<analysis::RunService> make_run_service(const std::string& mode, const std::string& scheduler,
                                                       int threads);

}  // namespace soilsweep::cli
