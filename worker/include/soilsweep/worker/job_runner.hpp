#pragma once
// What the worker daemon runs for one job, behind a small interface: the daemon never touches the
// engine, and the job code never touches sockets (zguide: "job code never touches sockets").
#include <atomic>
#include <string>
#include <vector>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::worker {

struct RunContext {
  int threads = 1;                            // OpenMP threads for this job
  const std::atomic<bool>* cancel = nullptr;  // set by the daemon: stop as soon as possible
  dem::Progress* progress = nullptr;          // read by the daemon's heartbeat
};

struct RunOutcome {
  enum class Kind { Done, Failed, Cancelled };
  Kind kind = Kind::Failed;
  v1::JobResult result;        // Kind::Done
  std::string error;           // Kind::Failed: one line
  bool deterministic = false;  // Kind::Failed: the simulation itself failed (same input, same failure)
};

class JobRunner {
 public:
  virtual ~JobRunner() = default;
  // Runs one job to the end. Called from one thread per running job (several may run at once).
  // Must not throw: every failure becomes a RunOutcome.
  virtual RunOutcome run(const v1::JobSpec& job, const RunContext& ctx) = 0;
  virtual std::string engine_version() const = 0;
  // Keys of the prepared beds this runner holds (bed reuse); reported in hello and heartbeats.
  virtual std::vector<std::string> held_beds() const { return {}; }
};

}  // namespace soilsweep::worker
