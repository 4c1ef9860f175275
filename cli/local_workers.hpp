#pragma once
// The local worker processes of the embedded service (`soilsweep sweep`): `soilsweep worker`
// started from this executable and stopped with SIGTERM, then SIGKILL after a grace time.
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace soilsweep::cli {

struct LocalWorkerOptions {
  int threads = 1, jobs = 1;
  double heartbeat_s = 1;
  int liveness = 5;
  std::string log_level = "warn", spool, bed_cache;
  std::int64_t bed_cache_mb = -1;  // -1 = the worker's default
};

// Starts `soilsweep worker --connect endpoint ...` with the id local-<pid>-w<index>; ExitCode on failure.
pid_t spawn_worker(const LocalWorkerOptions& o, const std::string& endpoint, int index);
// SIGTERM to every worker, SIGKILL to those still running after wait_s; the pids are zeroed.
void stop_workers(std::vector<pid_t>& pids, double wait_s);
double mono_s();  // monotonic seconds

}  // namespace soilsweep::cli
