#include "soilsweep/scheduler/client.hpp"

#include <zmq.hpp>

#include <chrono>

#include "soilsweep/proto/protocol.hpp"

namespace soilsweep::scheduler {

v1::ClientReply call_scheduler(const std::string& endpoint, const v1::ClientRequest& req, double timeout_s,
                               const curve::ClientKeys& keys) {
  zmq::context_t ctx(1);
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::maxmsgsize, protocol::kDefaultMaxMessageBytes);
  curve::apply_client(s, keys);  // CURVE (deploy issue)
  try {
    s.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw ClientError("scheduler address '" + endpoint + "': " + e.what());
  }
  const std::string bytes = protocol::encode(req);
  s.send(zmq::buffer(bytes), zmq::send_flags::none);
  zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
  if (!(item.revents & ZMQ_POLLIN)) {
    throw ClientError("no reply from the scheduler at " + endpoint + " within " +
                      std::to_string(static_cast<int>(timeout_s)) + " s (is it running? check --scheduler)");
  }
  zmq::message_t msg;
  (void)s.recv(msg, zmq::recv_flags::none);
  v1::ClientReply reply;
  const std::string why = protocol::decode(msg.to_string_view(), reply);
  if (!why.empty()) throw ClientError("unreadable reply from the scheduler at " + endpoint + ": " + why);
  if (!reply.error().empty()) throw ClientError("scheduler at " + endpoint + ": " + reply.error());
  return reply;
}

}  // namespace soilsweep::scheduler
