#pragma once
// The worker daemon: a DEALER connected to the scheduler's ROUTER (zguide Paranoid Pirate worker).
// It announces its capacity, runs leased jobs on their own threads through a JobRunner, sends
// heartbeats with the progress of every lease it holds, keeps finished results on local disk and
// re-sends them until acknowledged, and reconnects with exponential back-off when the scheduler
// falls silent. SIGTERM hands running jobs back at once (unless --drain: finish them first).
#include <atomic>
#include <cstdint>
#include <string>

#include "soilsweep/proto/protocol.hpp"
#include "soilsweep/transport/curve_keys.hpp"  // header-only (soilsweep_transport), no scheduler link
#include "soilsweep/worker/job_runner.hpp"

namespace soilsweep::worker {

inline constexpr double kDefaultHeartbeatIntervalS = 1.0;  // must match the scheduler's
inline constexpr int kDefaultLiveness = 5;                 // missed scheduler heartbeats before reconnecting
inline constexpr double kDefaultReconnectInitialS = 1.0;   // first back-off
inline constexpr double kDefaultReconnectMaxS = 32.0;      // back-off doubles up to this
inline constexpr double kDefaultResultResendS = 5.0;       // re-send an unacknowledged result after this
inline constexpr int kDefaultLingerMs = 1000;
// Exit status after give_up_after_s without a word from the scheduler (EX_TEMPFAIL): the scheduler
// moved or is gone; a wrapper looks up its new address and starts the worker again.
inline constexpr int kExitSchedulerLost = 75;

struct Options {
  std::string endpoint;        // tcp://HOST:PORT of the scheduler's worker socket
  std::string worker_id;       // empty = <host>-<pid>-<random>
  int threads = 1;             // OpenMP threads for a job whose spec says numerics.threads = 0
  int slots = 1;               // jobs run at once
  bool drain = false;          // SIGTERM: finish held jobs (and get their results acknowledged) first
  bool until_empty = false;    // exit once the scheduler has no queued job and nothing is held
  std::string spool_dir;       // empty = $TMPDIR/soilsweep-spool
  double heartbeat_interval_s = kDefaultHeartbeatIntervalS;
  int liveness = kDefaultLiveness;
  double reconnect_initial_s = kDefaultReconnectInitialS;
  double reconnect_max_s = kDefaultReconnectMaxS;
  double result_resend_s = kDefaultResultResendS;
  double give_up_after_s = 0;  // > 0: exit kExitSchedulerLost after this long unheard and holding no running job
  int linger_ms = kDefaultLingerMs;
  std::int64_t max_message_bytes = protocol::kDefaultMaxMessageBytes;
  transport::curve::ClientKeys curve;  // CURVE keys (deploy issue); default = plain socket
};

std::string default_worker_id();
std::string default_spool_dir();

// Runs until told to stop. `term_signals` counts SIGTERM/SIGINT received (the caller's signal
// handler increments it): 1 = stop as configured (hand back, or drain), 2 = hand back at once.
// Returns the process exit status (0 after a clean stop).
int run_worker(const Options& opt, JobRunner& runner, const std::atomic<int>& term_signals);

}  // namespace soilsweep::worker
