// Local worker processes of the embedded service (local_workers.hpp).
#include "local_workers.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "common.hpp"

extern char** environ;

namespace soilsweep::cli {

double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

namespace {
std::string self_exe() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("soilsweep") : p.string();
}
}  // namespace

pid_t spawn_worker(const LocalWorkerOptions& a, const std::string& endpoint, int index) {
  std::vector<std::string> args = {"soilsweep", "worker", "--connect", endpoint,
                                   "--threads", std::to_string(a.threads), "--jobs", std::to_string(a.jobs),
                                   "--heartbeat", std::to_string(a.heartbeat_s),
                                   "--liveness", std::to_string(a.liveness),
                                   "--id", "local-" + std::to_string(getpid()) + "-w" + std::to_string(index),
                                   "--log-level", a.log_level};
  if (!a.spool.empty()) {
    args.push_back("--spool");
    args.push_back(a.spool);
  }
  if (!a.bed_cache.empty()) {
    args.push_back("--bed-cache");
    args.push_back(a.bed_cache);
  }
  if (a.bed_cache_mb >= 0) {
    args.push_back("--bed-cache-mb");
    args.push_back(std::to_string(a.bed_cache_mb));
  }
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const std::string exe = self_exe();
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    throw ExitCode{fail("sweep: cannot start a worker process (" + exe + ")")};
  }
  return pid;
}

void stop_workers(std::vector<pid_t>& pids, double wait_s) {
  for (pid_t p : pids)
    if (p > 0) kill(p, SIGTERM);
  const double until = mono_s() + wait_s;
  for (pid_t& p : pids) {
    while (p > 0) {
      int st = 0;
      const pid_t r = waitpid(p, &st, WNOHANG);
      if (r == p || r < 0) {
        p = 0;
        break;
      }
      if (mono_s() > until) {
        kill(p, SIGKILL);
        waitpid(p, &st, 0);
        p = 0;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

}  // namespace soilsweep::cli
