#pragma once
// The job code of a soilsweep worker: SimSpec -> dem::Config -> run_bevameter -> fit_bernstein ->
// JobResult. The same function runs in `soilsweep worker` and in the tests.
#include "soilsweep/worker/job_runner.hpp"

namespace soilsweep::worker {

class DemJobRunner final : public JobRunner {
 public:
  RunOutcome run(const v1::JobSpec& job, const RunContext& ctx) override;
  std::string engine_version() const override;
};

// Builds the JobResult of a finished run: trace, porosity, timings and the Bernstein fit p = k z^n.
v1::JobResult make_job_result(const std::string& job_key, const dem::Result& r);

}  // namespace soilsweep::worker
