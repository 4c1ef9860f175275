// The embedded service (embedded_service.hpp).
#include "embedded_service.hpp"

#include <sys/wait.h>

#include <algorithm>

#include <spdlog/spdlog.h>

#include "common.hpp"
#include "soilsweep/dem/engine.hpp"

namespace soilsweep::cli {

EmbeddedService::EmbeddedService(scheduler::Config cfg) {
  cfg.worker_endpoint = "tcp://127.0.0.1:*";
  cfg.client_endpoint = "tcp://127.0.0.1:*";
  cfg.engine_version = dem::engine_version();
  try {
    broker_ = std::make_unique<scheduler::Broker>(cfg);
  } catch (const std::exception& e) {
    throw ExitCode{fail("--db " + cfg.db_path + ": " + e.what())};
  }
  thread_ = std::thread([this] { broker_->run(stop_); });
}

EmbeddedService::~EmbeddedService() { stop(); }

void EmbeddedService::start_workers(const LocalWorkerOptions& o, int n) {
  opts_ = o;
  for (int i = 0; i < n; ++i) pids_.push_back(spawn_worker(o, broker_->worker_endpoint(), i));
}

bool EmbeddedService::tend() {
  const int n = static_cast<int>(pids_.size());
  for (auto& pid : pids_) {
    int st = 0;
    if (pid > 0 && waitpid(pid, &st, WNOHANG) == pid) {
      if (respawns_ >= 2 * n) {
        pid = 0;
        continue;
      }
      ++respawns_;
      spdlog::warn("worker process {} ended (status {}); starting another", pid, st);
      pid = spawn_worker(opts_, broker_->worker_endpoint(), n + respawns_);
    }
  }
  return std::any_of(pids_.begin(), pids_.end(), [](pid_t p) { return p != 0; });
}

void EmbeddedService::stop(double wait_s) {
  if (stopped_) return;
  stopped_ = true;
  stop_workers(pids_, wait_s);
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace soilsweep::cli
