#include "soilsweep/scheduler/client.hpp"

#include <zmq.hpp>

#include <chrono>
#include <algorithm>

#include "soilsweep/proto/protocol.hpp"
#include "soilsweep/scheduler/config.hpp"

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
  // A refusal is a reply with `error` and no body (broker_client.cpp), which decode calls "without
  // a body": it is read when the rest of the envelope is valid.
  const bool refusal = !reply.error().empty() && reply.body_case() == v1::ClientReply::BODY_NOT_SET &&
                       reply.protocol_version() == protocol::kVersion;
  if (!why.empty() && !refusal) throw ClientError("unreadable reply from the scheduler at " + endpoint + ": " + why);
  if (!reply.error().empty()) throw ClientError("scheduler at " + endpoint + ": " + reply.error());
  return reply;
}

namespace {

// keys[begin, end) into `out`, in order; a reply too large for the scheduler's limit is asked again
// in two halves.
void fetch_range(const std::string& endpoint, const std::vector<std::string>& keys, size_t begin, size_t end,
                 bool with_trace, double timeout_s, const curve::ClientKeys& curve_keys,
                 std::vector<v1::JobOutcome>& out) {
  v1::ClientRequest req;
  auto* r = req.mutable_results();
  r->set_with_trace(with_trace);
  for (size_t i = begin; i < end; ++i) r->add_job_keys(keys[i]);
  v1::ClientReply reply;
  try {
    reply = call_scheduler(endpoint, req, timeout_s, curve_keys);
  } catch (const ClientError& e) {
    const std::string what = e.what();
    const std::string hint = kResultsTooLargeHint;
    const bool too_large = what.size() >= hint.size() && what.compare(what.size() - hint.size(), hint.size(), hint) == 0;
    if (!too_large || end - begin < 2) throw;
    const size_t mid = begin + (end - begin) / 2;
    fetch_range(endpoint, keys, begin, mid, with_trace, timeout_s, curve_keys, out);
    fetch_range(endpoint, keys, mid, end, with_trace, timeout_s, curve_keys, out);
    return;
  }
  const auto& jobs = reply.results().jobs();
  if (!reply.has_results() || static_cast<size_t>(jobs.size()) != end - begin) {
    throw ClientError("scheduler at " + endpoint + ": results reply with " + std::to_string(jobs.size()) +
                      " outcome(s) for " + std::to_string(end - begin) + " job key(s)");
  }
  for (int i = 0; i < jobs.size(); ++i) {
    if (jobs[i].job_key() != keys[begin + static_cast<size_t>(i)]) {
      throw ClientError("scheduler at " + endpoint + ": results reply out of order (outcome " + std::to_string(i + 1) +
                        " is for job " + jobs[i].job_key() + ")");
    }
  }
  out.insert(out.end(), jobs.begin(), jobs.end());
}

}  // namespace

std::vector<v1::JobOutcome> fetch_results(const std::string& endpoint, const std::vector<std::string>& keys,
                                          bool with_trace, double timeout_s, const curve::ClientKeys& curve_keys) {
  std::vector<v1::JobOutcome> out;
  out.reserve(keys.size());
  for (size_t begin = 0; begin < keys.size(); begin += kResultsKeysPerRequest) {
    const size_t end = std::min(keys.size(), begin + static_cast<size_t>(kResultsKeysPerRequest));
    fetch_range(endpoint, keys, begin, end, with_trace, timeout_s, curve_keys, out);
  }
  return out;
}

}  // namespace soilsweep::scheduler
