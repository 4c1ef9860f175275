#pragma once
// Client side of the scheduler's client socket (submit, status, cancel, results): one request, one reply.
#include <stdexcept>
#include <string>
#include <vector>

#include "soilsweep/proto/protocol.pb.h"
#include "soilsweep/scheduler/curve_keys.hpp"  // transport/curve_keys.hpp and the scheduler::curve alias

namespace soilsweep::scheduler {

// The scheduler did not answer, answered with an error, or answered something unreadable.
class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr double kDefaultClientTimeoutS = 10.0;

// Sends `req` to the scheduler's client endpoint and waits up to `timeout_s` for the reply.
// Throws ClientError naming the endpoint when there is no usable reply or reply.error() is set.
// `keys`: CURVE keys of this client (deploy issue); default = plain socket.
v1::ClientReply call_scheduler(const std::string& endpoint, const v1::ClientRequest& req,
                               double timeout_s = kDefaultClientTimeoutS, const curve::ClientKeys& keys = {});

// Keys per results request of fetch_results: 256 paper-size traced results (~60 kB each) stay under
// the default 16 MiB message limit; the scheduler takes at most kMaxResultKeys (1024) per request.
inline constexpr int kResultsKeysPerRequest = 256;

// The stored outcome of each job key (protocol.proto JobOutcome: state, error, result, spec text),
// one per key in the order of `keys` (an unknown key has state "unknown"), fetched over the client
// socket in requests of at most kResultsKeysPerRequest keys. A request whose reply would exceed the
// scheduler's message limit (long traces) is split in halves and asked again, down to one key.
// `timeout_s` applies to each request. Throws ClientError like call_scheduler (a key that is not a
// job key, no reply, a single result larger than the limit). No keys: no request, an empty vector.
std::vector<v1::JobOutcome> fetch_results(const std::string& endpoint, const std::vector<std::string>& keys,
                                          bool with_trace, double timeout_s = kDefaultClientTimeoutS,
                                          const curve::ClientKeys& curve_keys = {});

}  // namespace soilsweep::scheduler
