#pragma once
// Encoding and checked decoding of the wire protocol (protocol.proto): one Protobuf envelope per
// ZeroMQ frame. Shared by the scheduler, the worker and the clients so that every side applies the
// same rules: a frame that does not parse, is larger than allowed, or has another protocol version
// is refused with a one-line reason (the caller logs it and drops the frame).
#include <cstddef>
#include <string>
#include <string_view>

#include "soilsweep/proto/protocol.pb.h"

namespace soilsweep::protocol {

inline constexpr v1::ProtocolVersion kVersion = v1::PROTOCOL_VERSION_1;

// Largest frame a soilsweep socket accepts (ZMQ_MAXMSGSIZE; a larger frame makes ZeroMQ drop the
// connection). A paper-size job result (1,000 trace points) is ~60 kB; a 288-job sweep spec ~10 kB.
inline constexpr std::int64_t kDefaultMaxMessageBytes = 16 * 1024 * 1024;

// The heartbeat's queued_jobs counts, besides the queue, the leases of workers the scheduler has not
// heard from for more than kOrphanAfterBeats heartbeat intervals (a kill -9 closes the connection at
// once, but the worker is declared lost only after `liveness` beats): those jobs come back to the queue
// later, and a `worker --until-empty` must stay for them.
inline constexpr double kOrphanAfterBeats = 1.5;
// So an --until-empty worker leaves only after this many consecutive heartbeats saying nothing is
// queued while it holds nothing. It must exceed the orphan delay by a whole beat whatever the phase:
// a worker killed at t_k last beat at t_0 > t_k - h, so its leases are counted from the first
// scheduler tick after t_0 + 1.5 h, before t_k + 2.5 h; a survivor whose first idle beat came just
// before the kill gets its 4th at t_k + 3 h - epsilon at the earliest. With 2 (as before) it could leave
// at t_k + h, with the killed worker's job still leased and nobody left to run it once re-queued.
inline constexpr int kUntilEmptyIdleBeats = 4;
static_assert(kUntilEmptyIdleBeats - 1 > kOrphanAfterBeats + 1, "idle beats must outlast the orphan delay");

template <class Envelope>
std::string encode(Envelope msg) {
  msg.set_protocol_version(kVersion);
  return msg.SerializeAsString();
}

// Parses `bytes` into `out`. Returns an empty string on success, else why it was refused.
template <class Envelope>
std::string decode(std::string_view bytes, Envelope& out, std::size_t max_bytes = kDefaultMaxMessageBytes) {
  if (bytes.size() > max_bytes) return "frame of " + std::to_string(bytes.size()) + " bytes exceeds the limit";
  if (!out.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return "frame of " + std::to_string(bytes.size()) + " bytes is not a " + out.GetTypeName();
  }
  if (out.protocol_version() != kVersion) {
    return "protocol version " + std::to_string(static_cast<int>(out.protocol_version())) + ", expected " +
           std::to_string(static_cast<int>(kVersion));
  }
  if (out.body_case() == 0) return "envelope without a body";
  return {};
}

}  // namespace soilsweep::protocol
