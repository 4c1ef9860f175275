// The scheduler's client socket: submit, status, cancel, results (see broker.hpp).
#include <google/protobuf/io/coded_stream.h>
#include <spdlog/spdlog.h>
#include <zmq_addon.hpp>

#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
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
      case v1::ClientRequest::kResults:
        *reply.mutable_results() = results(r.results());
        break;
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

namespace {

// A job key as spec::job_key writes it: 64 lowercase hex digits (SHA-256).
bool is_job_key(const std::string& k) {
  if (k.size() != 64) return false;
  for (const char c : k)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

// A peer's string quoted in a one-line error: at most 80 characters, anything unprintable as '?'.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < 80; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  return out + (s.size() > 80 ? "...'" : "'");
}

}  // namespace

v1::ResultsReply Broker::results(const v1::ResultsRequest& r) {
  const int n = r.job_keys_size();
  if (n == 0) {
    throw std::runtime_error("results request without job keys: expected 1 to " + std::to_string(kMaxResultKeys));
  }
  if (n > kMaxResultKeys) {
    throw std::runtime_error("results request with " + std::to_string(n) + " job keys: expected at most " +
                             std::to_string(kMaxResultKeys) + " per request");
  }
  for (int i = 0; i < n; ++i) {
    if (!is_job_key(r.job_keys(i))) {
      throw std::runtime_error("results request: job key " + std::to_string(i + 1) + " " + quoted(r.job_keys(i)) +
                               " is not a job key (expected 64 lowercase hex digits)");
    }
  }
  // The encoded ClientReply: protocol_version (2 bytes), the results field (tag, length) and one
  // length-delimited JobOutcome per key; refused before it grows past what a peer may receive.
  using google::protobuf::io::CodedOutputStream;
  const auto limit = static_cast<std::uint64_t>(cfg_.max_message_bytes);
  std::uint64_t body = 0;
  auto encoded = [&](std::uint64_t b) { return 2 + 1 + CodedOutputStream::VarintSize64(b) + b; };

  v1::ResultsReply out;
  db::ReadTransaction snapshot(db_);
  for (int i = 0; i < n; ++i) {
    const std::string& key = r.job_keys(i);
    auto* o = out.add_jobs();
    o->set_job_key(key);
    const auto j = db::find_job(db_, key);
    if (!j) {
      o->set_state("unknown");
    } else {
      o->set_state(db::to_string(j->state));
      o->set_spec_text(j->spec_text);
      if (j->state == db::JobState::Failed) o->set_error(j->last_error);
      if (j->state == db::JobState::Done) {
        if (auto res = db::stored_result(db_, j->id, r.with_trace())) {
          *o->mutable_result() = std::move(*res);
        } else {
          o->set_error("done, but no result is stored");
        }
      }
    }
    const std::uint64_t size = o->ByteSizeLong();
    body += 1 + CodedOutputStream::VarintSize64(size) + size;
    if (encoded(body) > limit) {
      throw std::runtime_error("results reply for " + std::to_string(n) + " job keys" +
                               (r.with_trace() ? " with traces" : "") + " would exceed the scheduler's " +
                               std::to_string(limit) + "-byte message limit (the first " + std::to_string(i) +
                               " fit): " + kResultsTooLargeHint);
    }
  }
  return out;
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
