// The scheduler's client socket: submit, status, cancel (see broker.hpp).
#include <spdlog/spdlog.h>
#include <zmq_addon.hpp>

#include "soilsweep/proto/protocol.hpp"
#include "soilsweep/scheduler/broker.hpp"

namespace soilsweep::scheduler {

void Broker::on_client_frames() {
  for (int budget = 0; budget < 100; ++budget) {
    std::vector<zmq::message_t> frames;
    std::optional<size_t> n;
    try {
      n = zmq::recv_multipart(clients_sock_, std::back_inserter(frames), zmq::recv_flags::dontwait);
    } catch (const zmq::error_t& e) {
      spdlog::warn("scheduler: receive from clients failed: {}", e.what());
      return;
    }
    if (!n) return;
    if (frames.size() != 2) {
      ++dropped_frames_;
      spdlog::warn("scheduler: dropped a client message of {} frames", frames.size() - 1);
      continue;
    }
    v1::ClientRequest req;
    const std::string why = protocol::decode(frames[1].to_string_view(), req, static_cast<size_t>(cfg_.max_message_bytes));
    if (!why.empty()) {
      ++dropped_frames_;
      spdlog::warn("scheduler: dropped a client request: {}", why);
      continue;
    }
    handle_client(frames[0].to_string(), req);
  }
}

void Broker::handle_client(const std::string& rid, const v1::ClientRequest& r) {
  v1::ClientReply reply;
  try {
    switch (r.body_case()) {
      case v1::ClientRequest::kSubmit:
        if (stopping_) throw std::runtime_error("the scheduler is shutting down");
        *reply.mutable_submit() = book_.submit(r.submit());
        queue_may_have_work_ = true;
        break;
      case v1::ClientRequest::kStatus:
        *reply.mutable_status() = status(r.status().sweep_name());
        break;
      case v1::ClientRequest::kCancel: {
        const auto out = book_.cancel(r.cancel().sweep_name());
        if (!out.found) throw std::runtime_error("no sweep named '" + r.cancel().sweep_name() + "'");
        for (const auto& j : out.revoked) {
          auto w = workers_.find(j.worker_id);
          if (w == workers_.end()) continue;
          release(w->second, j.job_key);
          send_worker(w->second.routing_id, make_revoke(j.job_key, j.lease_token, "sweep cancelled"));
        }
        auto* c = reply.mutable_cancel();
        c->set_sweep_name(r.cancel().sweep_name());
        c->set_jobs_cancelled(out.cancelled);
        c->set_jobs_kept(out.kept);
        spdlog::info("scheduler: sweep '{}' cancelled: {} job(s) cancelled, {} kept for other sweeps",
                     r.cancel().sweep_name(), out.cancelled, out.kept);
        break;
      }
      default:
        throw std::runtime_error("unknown request");
    }
  } catch (const std::exception& e) {
    reply.Clear();
    reply.set_error(e.what());
    spdlog::warn("scheduler: client request refused: {}", e.what());
  }
  const std::string bytes = protocol::encode(reply);
  std::array<zmq::const_buffer, 2> frames = {zmq::buffer(rid), zmq::buffer(bytes)};
  try {
    (void)zmq::send_multipart(clients_sock_, frames, zmq::send_flags::dontwait);
  } catch (const zmq::error_t& e) {
    spdlog::warn("scheduler: reply to client failed: {}", e.what());
  }
}

v1::StatusReply Broker::status(const std::string& sweep_name) {
  const double now = clock_.now_s();
  v1::StatusReply s;
  std::int64_t remaining = 0;
  const auto counts = book_.counts(sweep_name);
  if (!sweep_name.empty() && counts.empty()) throw std::runtime_error("no sweep named '" + sweep_name + "'");
  for (const auto& c : counts) {
    auto* o = s.add_sweeps();
    o->set_name(c.name);
    o->set_state(c.state);
    o->set_queued(c.queued);
    o->set_leased(c.leased);
    o->set_done(c.done);
    o->set_failed(c.failed);
    o->set_cancelled(c.cancelled);
    o->set_total(c.total);
    o->set_created_at_unix_s(c.created_at);
    o->set_finished_at_unix_s(c.finished_at);
    if (c.state == "active") remaining += c.queued + c.leased;
  }
  for (const auto& [id, w] : workers_) {
    auto* o = s.add_workers();
    o->set_worker_id(id);
    o->set_host(w.host);
    o->set_slots(w.slots);
    o->set_threads(w.threads);
    o->set_leases(static_cast<int>(w.leases.size()));
    o->set_last_seen_s_ago(now - w.last_seen);
    o->set_draining(w.draining);
    for (const auto& [key, p] : w.progress) *o->add_progress() = p;
  }
  // Throughput over the last completions (at most 10 minutes back).
  double rate = 0;
  if (completions_.size() >= 2) {
    const double span = std::max(now - completions_.front(), 1e-3);
    rate = static_cast<double>(completions_.size()) / span;
  }
  s.set_jobs_per_min(rate * 60);
  s.set_eta_s(rate > 0 ? static_cast<double>(remaining) / rate : (remaining == 0 ? 0 : -1));
  s.set_uptime_s(now - started_);
  return s;
}

}  // namespace soilsweep::scheduler
