#pragma once
// Every number of the sweep service, with its default (documented in docs/service.md).
// In the spirit of the zguide's ppworker: named constants for heartbeat interval, liveness, back-off.
#include <cstdint>
#include <string>

#include "soilsweep/proto/protocol.hpp"

namespace soilsweep::scheduler {

inline constexpr double kDefaultHeartbeatIntervalS = 1.0;  // both directions
inline constexpr int kDefaultLiveness = 5;                 // missed heartbeats before a peer is lost
inline constexpr double kDefaultLeaseGraceS = 60.0;        // lease kept this long after the last heartbeat
inline constexpr int kDefaultMaxAttempts = 3;              // leases per job (hand-backs do not count)
inline constexpr int kDefaultMaxDeterministicFailures = 2; // reported simulation failures before `failed`
inline constexpr double kDefaultStopWaitS = 10.0;          // SIGTERM: wait this long for in-flight results
inline constexpr int kDefaultLingerMs = 1000;              // finite linger on every socket
// At start, a lease from a previous run is kept at most this long for its worker to come back (a
// live worker re-adopts it with its first heartbeat, within a few heartbeats of reconnecting); then
// the job is re-queued. Shorter than the lease grace: a restart usually means those workers are gone.
inline constexpr double kDefaultResumeGraceS = 15.0;
// A results request (protocol.proto ResultsRequest) names 1 to this many job keys; more is refused.
inline constexpr int kMaxResultKeys = 1024;
// The error of a results request whose reply would exceed max_message_bytes ends with this hint
// (scheduler::fetch_results splits the keys and asks again when it sees it).
inline constexpr const char* kResultsTooLargeHint = "ask for fewer keys";

struct Config {
  std::string db_path;
  std::string worker_endpoint = "tcp://*:5555";  // ROUTER for workers (bind)
  std::string client_endpoint = "tcp://*:5556";  // ROUTER for submit / status / cancel (bind)
  std::string engine_version;                    // job keys are computed with it; workers must match
  double heartbeat_interval_s = kDefaultHeartbeatIntervalS;
  int liveness = kDefaultLiveness;
  double lease_grace_s = kDefaultLeaseGraceS;
  int max_attempts = kDefaultMaxAttempts;
  int max_deterministic_failures = kDefaultMaxDeterministicFailures;
  double stop_wait_s = kDefaultStopWaitS;
  double resume_grace_s = kDefaultResumeGraceS;
  std::string endpoints_file;  // written after binding: "worker tcp://HOST:PORT" and "client ..." lines
  std::string advertise_host;  // HOST in endpoints_file for a wildcard bind (empty = this host's name)
  int linger_ms = kDefaultLingerMs;
  std::int64_t max_message_bytes = protocol::kDefaultMaxMessageBytes;
  int db_busy_timeout_ms = 10000;
  // Transport security (deploy issue, curve_auth.hpp): both set = CURVE with a ZAP allow-list;
  // neither = the sockets bind to loopback only.
  std::string curve_secret_file;  // the scheduler's .key_secret
  std::string curve_allow_dir;    // directory of the *.key files of admitted workers and clients
};

}  // namespace soilsweep::scheduler
