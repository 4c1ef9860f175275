#pragma once
// "Getting a run done" for the analyses that need new simulations (diagnose --extend, calibrate):
// an interface with two implementations plugged in by cli/ (cli/run_services.cpp): run the job in
// this process through the worker's job runner and store it through the scheduler's one writer of
// job state, or submit it to a running scheduler. The analysis library itself has no ZeroMQ and no
// worker: it decides what to run, reuses what the database already has, and reads the results.
#include <string>

#include "soilsweep/analysis/result.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::analysis {

struct RunRequest {
  v1::SimSpec spec;
  std::string job_key;     // spec::job_key(spec, engine_version())
  std::string sweep_name;  // the sweep it is stored under (e.g. "diagnose-layered_bed-0123456789")
  std::string description;
  std::string effect, what;  // for messages: the analysis step and what the run is for
};

struct RunReply {
  enum class Kind { Done, Failed, Submitted };
  Kind kind = Kind::Failed;
  std::string job;         // Done: the job id in the database
  v1::JobResult result;    // Done: the result as stored
  std::string message;     // Failed: the error; Submitted: what was submitted and when to rerun
};

class RunService {
 public:
  virtual ~RunService() = default;
  // The engine version the job keys are made with (the one that would run the job).
  virtual std::string engine_version() const = 0;
  // Runs (or submits) one job that `d` does not hold as done yet. An Error ends the analysis (e.g.
  // the scheduler cannot be reached); a failed run is a RunReply of kind Failed.
  virtual Result<RunReply> run(db::Database& d, const RunRequest& req) = 0;
};

}  // namespace soilsweep::analysis
