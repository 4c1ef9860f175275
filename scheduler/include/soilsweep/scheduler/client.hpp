#pragma once
// Client side of the scheduler's client socket (submit, status, cancel): one request, one reply.
#include <stdexcept>
#include <string>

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

}  // namespace soilsweep::scheduler
