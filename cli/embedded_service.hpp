#pragma once
// The embedded service of `sweep` and `calibrate`: a scheduler on loopback in this process (its own
// thread) and N local `soilsweep worker` processes, which it restarts when one dies (at most twice
// the worker count in all). Clients talk to it over its client endpoint like to any scheduler.
#include <sys/types.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "local_workers.hpp"
#include "soilsweep/scheduler/broker.hpp"
#include "soilsweep/scheduler/config.hpp"

namespace soilsweep::cli {

class EmbeddedService {
 public:
  // Starts the scheduler on cfg.db_path (endpoints and engine version are set here) and no worker
  // yet; ExitCode naming --db when the database cannot be opened.
  explicit EmbeddedService(scheduler::Config cfg);
  ~EmbeddedService();  // stops the workers (SIGTERM: they hand their jobs back), then the scheduler
  EmbeddedService(const EmbeddedService&) = delete;
  EmbeddedService& operator=(const EmbeddedService&) = delete;

  void start_workers(const LocalWorkerOptions& o, int n);
  // Restarts workers that ended; false when every worker is gone and no restart is left.
  bool tend();
  // Stops the workers (wait_s before SIGKILL) and then the scheduler; idempotent.
  void stop(double wait_s = 10.0);

  std::string client_endpoint() const { return broker_->client_endpoint(); }
  int workers() const { return static_cast<int>(pids_.size()); }

 private:
  std::unique_ptr<scheduler::Broker> broker_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  LocalWorkerOptions opts_;
  std::vector<pid_t> pids_;
  int respawns_ = 0;
  bool stopped_ = false;
};

}  // namespace soilsweep::cli
