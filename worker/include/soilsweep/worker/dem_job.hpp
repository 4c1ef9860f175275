#pragma once
// The job code of a soilsweep worker: SimSpec -> dem::Config -> run_bevameter -> fit_bernstein ->
// JobResult, starting from a prepared bed when one is held (bed reuse). The same function runs in
// `soilsweep worker` and in the tests.
#include "soilsweep/worker/job_runner.hpp"

namespace soilsweep::worker {

class BedCache;

class DemJobRunner final : public JobRunner {
 public:
  // `beds`: where prepared beds are kept for reuse (not owned; nullptr = every run from scratch).
  explicit DemJobRunner(BedCache* beds = nullptr) : beds_(beds) {}
  RunOutcome run(const v1::JobSpec& job, const RunContext& ctx) override;
  std::string engine_version() const override;
  std::vector<std::string> held_beds() const override;

 private:
  BedCache* beds_;
};

// Builds the JobResult of a finished run: trace, porosity, timings and the Bernstein fit p = k z^n.
v1::JobResult make_job_result(const std::string& job_key, const dem::Result& r);

}  // namespace soilsweep::worker
