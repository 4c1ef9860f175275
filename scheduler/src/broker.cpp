// The scheduler's event loop (see broker.hpp).
#include "soilsweep/scheduler/broker.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>
#include <zmq_addon.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

#include "soilsweep/proto/protocol.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::scheduler {
namespace {

std::string last_endpoint(zmq::socket_t& s) { return s.get(zmq::sockopt::last_endpoint); }

// "tcp://0.0.0.0:5555" -> "tcp://127.0.0.1:5555" so a local client can use it as is.
std::string connectable(std::string ep) {
  const std::string any = "tcp://0.0.0.0:";
  if (ep.rfind(any, 0) == 0) ep = "tcp://127.0.0.1:" + ep.substr(any.size());
  return ep;
}

// "tcp://0.0.0.0:5555" -> "tcp://HOST:5555" for peers on other hosts; a specific address is kept.
std::string advertised(std::string ep, const std::string& host) {
  const std::string any = "tcp://0.0.0.0:";
  if (ep.rfind(any, 0) == 0) ep = "tcp://" + host + ":" + ep.substr(any.size());
  return ep;
}

std::string printable_id(const std::string& rid) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : rid) {
    out += hex[c >> 4];
    out += hex[c & 15];
  }
  return out;
}

}  // namespace

const Clock& Broker::default_clock() {
  static const SystemClock c;
  return c;
}

Broker::Broker(Config cfg, const Clock& clock)
    : cfg_(std::move(cfg)),
      clock_(clock),
      db_(db::Database::open(cfg_.db_path, {db::OpenMode::ReadWrite, cfg_.db_busy_timeout_ms})),
      book_(db_, cfg_, clock_),
      ctx_(1),
      workers_sock_(ctx_, zmq::socket_type::router),
      clients_sock_(ctx_, zmq::socket_type::router) {
  for (auto* s : {&workers_sock_, &clients_sock_}) {
    s->set(zmq::sockopt::linger, cfg_.linger_ms);
    s->set(zmq::sockopt::maxmsgsize, cfg_.max_message_bytes);
    s->set(zmq::sockopt::rcvhwm, 10000);
    s->set(zmq::sockopt::sndhwm, 10000);
  }
  // Transport security (deploy issue): CURVE + ZAP allow-list, or loopback only without keys.
  try {
    auth_ = secure_server_sockets(ctx_, cfg_.curve_secret_file, cfg_.curve_allow_dir, {workers_sock_, clients_sock_},
                                  {&cfg_.worker_endpoint, &cfg_.client_endpoint});
  } catch (const curve::KeyError& e) {
    throw std::runtime_error(e.what());
  }
  try {
    workers_sock_.bind(cfg_.worker_endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("--bind " + cfg_.worker_endpoint + ": " + e.what());
  }
  try {
    clients_sock_.bind(cfg_.client_endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("--client-bind " + cfg_.client_endpoint + ": " + e.what());
  }
  const std::string worker_bound = last_endpoint(workers_sock_), client_bound = last_endpoint(clients_sock_);
  worker_ep_ = connectable(worker_bound);
  client_ep_ = connectable(client_bound);
  started_ = clock_.now_s();
  // Leases held when a previous scheduler stopped stay valid for resume_grace_s at most (or until
  // they expire, if sooner); workers that still run them re-adopt them with their next heartbeat,
  // the others' jobs are re-queued then.
  auto held = db::jobs_in_state(db_, db::JobState::Leased);
  {
    db::Transaction tx(db_);
    for (auto& j : held) {
      if (j.lease_expiry <= started_ + cfg_.resume_grace_s) continue;
      j.lease_expiry = started_ + cfg_.resume_grace_s;
      db::write_job(db_, j);
    }
    tx.commit();
  }
  spdlog::info("scheduler: database {} (schema {}), {} queued, {} leased from before (re-queued unless re-adopted "
               "within {:.0f} s); workers on {}, clients on {}",
               cfg_.db_path, db_.user_version(), book_.queued(), held.size(), cfg_.resume_grace_s, worker_bound,
               client_bound);
  if (!cfg_.endpoints_file.empty()) write_endpoints_file();
}

void Broker::write_endpoints_file() {
  std::string host = cfg_.advertise_host;
  if (host.empty()) {
    char buf[256] = {};
    gethostname(buf, sizeof buf - 1);
    host = buf;
  }
  const std::string tmp = cfg_.endpoints_file + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << "worker " << advertised(last_endpoint(workers_sock_), host) << "\n"
      << "client " << advertised(last_endpoint(clients_sock_), host) << "\n";
    if (!f.flush()) throw std::runtime_error("--endpoints-file " + cfg_.endpoints_file + ": cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), cfg_.endpoints_file.c_str()) != 0)
    throw std::runtime_error("--endpoints-file " + cfg_.endpoints_file + ": cannot rename " + tmp);
}

std::int64_t Broker::orphan_leases() {
  // A worker that missed more than protocol::kOrphanAfterBeats heartbeats may be dead (kill -9 closes
  // its connection at once; it is declared lost only after `liveness` beats): count its leases already,
  // so that an --until-empty worker that runs out of work meanwhile does not leave.
  using protocol::kOrphanAfterBeats;
  const double now = clock_.now_s();
  std::int64_t n = 0;
  for (const auto& j : db::jobs_in_state(db_, db::JobState::Leased)) {
    const auto w = workers_.find(j.worker_id);
    if (w == workers_.end() || now - w->second.last_seen > kOrphanAfterBeats * cfg_.heartbeat_interval_s) ++n;
  }
  return n;
}

std::int64_t Broker::unfinished_jobs() {
  std::int64_t n = 0;
  for (const auto& c : book_.counts())
    if (c.state == "active") n += c.queued + c.leased;
  return n;
}

Broker::~Broker() = default;

void Broker::send_worker(const std::string& rid, const v1::SchedulerMessage& m) {
  const std::string bytes = protocol::encode(m);
  std::array<zmq::const_buffer, 2> frames = {zmq::buffer(rid), zmq::buffer(bytes)};
  try {
    if (!zmq::send_multipart(workers_sock_, frames, zmq::send_flags::dontwait)) {
      spdlog::warn("scheduler: send queue full for worker {}; message dropped", printable_id(rid));
    }
  } catch (const zmq::error_t& e) {
    spdlog::warn("scheduler: send to worker {} failed: {}", printable_id(rid), e.what());
  }
}

void Broker::release(Worker& w, const std::string& job_key) {
  w.leases.erase(job_key);
  w.progress.erase(job_key);
}

void Broker::on_worker_frames() {
  for (int budget = 0; budget < 1000; ++budget) {
    std::vector<zmq::message_t> frames;
    std::optional<size_t> n;
    try {
      n = zmq::recv_multipart(workers_sock_, std::back_inserter(frames), zmq::recv_flags::dontwait);
    } catch (const zmq::error_t& e) {
      spdlog::warn("scheduler: receive from workers failed: {}", e.what());
      return;
    }
    if (!n) return;
    if (frames.size() != 2) {
      ++dropped_frames_;
      spdlog::warn("scheduler: dropped a worker message of {} frames (expected 1 after the routing id)",
                   frames.size() - 1);
      continue;
    }
    const std::string rid = frames[0].to_string();
    v1::WorkerMessage m;
    const std::string why = protocol::decode(frames[1].to_string_view(), m, static_cast<size_t>(cfg_.max_message_bytes));
    if (!why.empty()) {
      ++dropped_frames_;
      spdlog::warn("scheduler: dropped a message from peer {}: {}", printable_id(rid), why);
      continue;
    }
    if (m.worker_id().empty()) {
      ++dropped_frames_;
      spdlog::warn("scheduler: dropped a message from peer {}: no worker id", printable_id(rid));
      continue;
    }
    try {
      handle_worker(rid, m);
    } catch (const std::exception& e) {
      // A database error here is not the peer's fault; the message is not acknowledged, the worker
      // re-sends it.
      spdlog::error("scheduler: message from worker {} not processed: {}", m.worker_id(), e.what());
    }
  }
}

void Broker::handle_worker(const std::string& rid, const v1::WorkerMessage& m) {
  const double now = clock_.now_s();
  const bool known = workers_.count(m.worker_id()) != 0;
  Worker& w = workers_[m.worker_id()];
  if (!known) w.joined = now;
  w.routing_id = rid;
  w.last_seen = now;
  std::string why;
  switch (m.body_case()) {
    case v1::WorkerMessage::kHello: {
      const auto& h = m.hello();
      w.slots = std::max(0, h.slots());
      w.threads = h.threads();
      w.host = h.host();
      w.pid = h.pid();
      w.draining = h.draining();
      w.engine_version = h.engine_version();
      w.beds_reported = {h.bed_keys().begin(), h.bed_keys().end()};
      w.compatible = cfg_.engine_version.empty() || h.engine_version() == cfg_.engine_version;
      if (!w.compatible) {
        spdlog::warn("scheduler: worker {} runs engine {}, jobs are keyed for {}; it gets no jobs", m.worker_id(),
                     h.engine_version(), cfg_.engine_version);
      }
      spdlog::info("scheduler: worker {} ({} pid {}) {}: {} slot(s) x {} thread(s)", m.worker_id(), w.host, w.pid,
                   known ? "announced again" : "joined", w.slots, w.threads);
      break;
    }
    case v1::WorkerMessage::kHeartbeat: {
      const auto& hb = m.heartbeat();
      w.slots = std::max(0, hb.slots());
      w.threads = hb.threads();
      w.draining = hb.draining();
      w.beds_reported = {hb.bed_keys().begin(), hb.bed_keys().end()};
      std::set<std::string> listed;
      for (const auto& lp : hb.leases()) {
        listed.insert(lp.job_key());
        switch (book_.renew(m.worker_id(), lp.job_key(), lp.lease_token())) {
          case JobBook::Renewal::Renewed:
            w.leases.insert(lp.job_key());
            w.progress[lp.job_key()] = lp;
            break;
          case JobBook::Renewal::Finished:
            release(w, lp.job_key());
            break;
          case JobBook::Renewal::Revoke:
          case JobBook::Renewal::Unknown:
            spdlog::info("scheduler: revoking {} from {}: lease token not current", lp.job_key(), m.worker_id());
            release(w, lp.job_key());
            send_worker(rid, make_revoke(lp.job_key(), lp.lease_token(), "lease token is not current"));
            break;
        }
      }
      break;
    }
    case v1::WorkerMessage::kResult: {
      auto reply = book_.on_result(m.worker_id(), m.result(), why);
      if (!reply) {
        ++dropped_frames_;
        spdlog::warn("scheduler: dropped a result from {}: {}", m.worker_id(), why);
        break;
      }
      if (reply->has_ack()) {
        if (why.empty()) {
          completions_.push_back(now);
          queue_may_have_work_ = true;  // a finished sweep may unblock nothing, but costs one query
          spdlog::info("scheduler: result for {} stored (from {})", m.result().job_key(), m.worker_id());
        } else {
          spdlog::info("scheduler: {} for {} from {}: acknowledged again", why, m.result().job_key(), m.worker_id());
        }
      } else {
        spdlog::warn("scheduler: rejected a result for {} from {}: {}", m.result().job_key(), m.worker_id(), why);
      }
      release(w, m.result().job_key());
      send_worker(rid, *reply);
      break;
    }
    case v1::WorkerMessage::kFailure: {
      auto reply = book_.on_failure(m.worker_id(), m.failure(), why);
      if (!reply) {
        ++dropped_frames_;
        spdlog::warn("scheduler: dropped a failure report from {}: {}", m.worker_id(), why);
        break;
      }
      if (!why.empty()) spdlog::warn("scheduler: failure report for {}: {}", m.failure().job_key(), why);
      queue_may_have_work_ = true;
      release(w, m.failure().job_key());
      send_worker(rid, *reply);
      break;
    }
    case v1::WorkerMessage::kHandBack: {
      auto reply = book_.on_hand_back(m.worker_id(), m.hand_back(), why);
      if (!reply) {
        ++dropped_frames_;
        spdlog::warn("scheduler: dropped a hand-back from {}: {}", m.worker_id(), why);
        break;
      }
      spdlog::info("scheduler: {} handed back {}{}", m.worker_id(), m.hand_back().job_key(),
                   why.empty() ? "" : " (" + why + ")");
      queue_may_have_work_ = true;
      release(w, m.hand_back().job_key());
      send_worker(rid, *reply);
      break;
    }
    case v1::WorkerMessage::kGoodbye:
      spdlog::info("scheduler: worker {} left ({}), holding {} lease(s)", m.worker_id(), m.goodbye().reason(),
                   w.leases.size());
      workers_.erase(m.worker_id());
      return;
    default:
      ++dropped_frames_;
      spdlog::warn("scheduler: dropped a message of unknown type from {}", m.worker_id());
      break;
  }
}

void Broker::dispatch() {
  if (stopping_ || !queue_may_have_work_) return;
  for (;;) {
    // The idle worker with the most free slots, then the one that has waited longest.
    Worker* best = nullptr;
    std::string best_id;
    int best_free = 0;
    for (auto& [id, w] : workers_) {
      const int free = w.slots - static_cast<int>(w.leases.size());
      if (w.draining || !w.compatible || free <= 0) continue;
      if (free > best_free) {
        best = &w;
        best_id = id;
        best_free = free;
      }
    }
    if (!best) return;
    // bed reuse: prefer the job whose prepared bed this worker holds, and leave to each worker the
    // beds it holds (JobBook::placement_rank)
    std::set<std::string> mine = best->beds_reported, others;
    mine.insert(best->beds_planned.begin(), best->beds_planned.end());
    for (const auto& [id, w] : workers_) {
      if (&w == best) continue;
      others.insert(w.beds_reported.begin(), w.beds_reported.end());
      others.insert(w.beds_planned.begin(), w.beds_planned.end());
    }
    JobBook::BedPlacement place;
    place.threads = std::max(1, best->threads);
    place.engine_version = best->engine_version;
    place.mine = &mine;
    place.others = &others;
    auto a = book_.lease(best_id, &place);
    if (!a) {
      queue_may_have_work_ = false;
      return;
    }
    {
      const spec::BedKeys k = spec::bed_keys(a->job().spec(), place.threads, place.engine_version);
      best->beds_planned.insert(k.settled);
      if (!k.precompressed.empty()) best->beds_planned.insert(k.precompressed);
    }
    best->leases.insert(a->job().job_key());
    spdlog::info("scheduler: leased {} to {} (attempt {})", a->job().job_key(), best_id, a->attempt());
    v1::SchedulerMessage m;
    *m.mutable_assign() = std::move(*a);
    send_worker(best->routing_id, m);
  }
}

void Broker::tick() {
  const double now = clock_.now_s();
  const double silence = cfg_.liveness * cfg_.heartbeat_interval_s;
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (now - it->second.last_seen > silence) {
      spdlog::warn("scheduler: worker {} lost (silent for {:.1f} s); its {} lease(s) expire after the grace period",
                   it->first, now - it->second.last_seen, it->second.leases.size());
      it = workers_.erase(it);
    } else {
      ++it;
    }
  }
  for (const auto& j : book_.expire_leases()) {
    queue_may_have_work_ = true;
    auto w = workers_.find(j.worker_id);
    if (w != workers_.end()) {
      release(w->second, j.job_key);
      send_worker(w->second.routing_id, make_revoke(j.job_key, j.lease_token, "lease expired"));
    }
  }
  v1::SchedulerMessage hb;
  // A lease whose worker is gone comes back to the queue after its grace: counted as queued, so that
  // `worker --until-empty` stays for it instead of leaving a job nobody will run.
  hb.mutable_heartbeat()->set_queued_jobs(book_.queued() + orphan_leases());
  hb.mutable_heartbeat()->set_stopping(stopping_);
  for (auto& [id, w] : workers_) send_worker(w.routing_id, hb);
  if (hb.heartbeat().queued_jobs() > 0) queue_may_have_work_ = true;
  while (!completions_.empty() && now - completions_.front() > 600) completions_.pop_front();
}

void Broker::run(const std::atomic<bool>& stop) {
  zmq::socket_t mon_w(ctx_, zmq::socket_type::pair), mon_c(ctx_, zmq::socket_type::pair);
  // Monitors log connections that ZeroMQ closes itself (e.g. a frame above ZMQ_MAXMSGSIZE).
  zmq_socket_monitor(workers_sock_.handle(), "inproc://monitor-workers", ZMQ_EVENT_DISCONNECTED);
  zmq_socket_monitor(clients_sock_.handle(), "inproc://monitor-clients", ZMQ_EVENT_DISCONNECTED);
  mon_w.connect("inproc://monitor-workers");
  mon_c.connect("inproc://monitor-clients");
  double stop_deadline = 0;
  next_tick_ = clock_.now_s();
  for (;;) {
    double now = clock_.now_s();
    if (stop.load() && !stopping_) {
      stopping_ = true;
      stop_deadline = now + cfg_.stop_wait_s;
      size_t held = 0;
      for (auto& [id, w] : workers_) held += w.leases.size();
      spdlog::info("scheduler: stopping: no new leases; waiting up to {:.0f} s for {} held lease(s)", cfg_.stop_wait_s,
                   held);
      next_tick_ = now;  // tell the workers at once
    }
    if (stopping_) {
      size_t held = 0;
      for (auto& [id, w] : workers_) held += w.leases.size();
      if (held == 0 || now >= stop_deadline) {
        if (held) spdlog::warn("scheduler: stopped with {} lease(s) still held; they stay in the database", held);
        break;
      }
    }
    if (now >= next_tick_) {
      try {
        tick();
      } catch (const std::exception& e) {
        spdlog::error("scheduler: housekeeping failed: {}", e.what());
      }
      next_tick_ = now + cfg_.heartbeat_interval_s;
    }
    try {
      dispatch();
    } catch (const std::exception& e) {
      spdlog::error("scheduler: leasing failed: {}", e.what());
    }
    const double wait_s = std::clamp(next_tick_ - clock_.now_s(), 0.0, 0.1);
    std::array<zmq::pollitem_t, 4> items = {{{workers_sock_.handle(), 0, ZMQ_POLLIN, 0},
                                             {clients_sock_.handle(), 0, ZMQ_POLLIN, 0},
                                             {mon_w.handle(), 0, ZMQ_POLLIN, 0},
                                             {mon_c.handle(), 0, ZMQ_POLLIN, 0}}};
    try {
      zmq::poll(items.data(), items.size(), std::chrono::milliseconds(static_cast<int>(wait_s * 1000) + 1));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      throw;
    }
    if (items[0].revents & ZMQ_POLLIN) on_worker_frames();
    if (items[1].revents & ZMQ_POLLIN) on_client_frames();
    for (int k = 2; k < 4; ++k) {
      if (!(items[static_cast<size_t>(k)].revents & ZMQ_POLLIN)) continue;
      auto& mon = k == 2 ? mon_w : mon_c;
      std::vector<zmq::message_t> ev;
      if (zmq::recv_multipart(mon, std::back_inserter(ev), zmq::recv_flags::dontwait) && ev.size() == 2) {
        // every client request (submit, status, cancel, the sweep command's progress poll) is its
        // own connection: its close is routine, a worker's is news
        spdlog::log(k == 2 ? spdlog::level::info : spdlog::level::debug,
                    "scheduler: {} connection {} closed (peer left, or sent a frame above {} bytes)",
                    k == 2 ? "worker" : "client", ev[1].to_string(), cfg_.max_message_bytes);
      }
    }
  }
  zmq_socket_monitor(workers_sock_.handle(), nullptr, 0);
  zmq_socket_monitor(clients_sock_.handle(), nullptr, 0);
  mon_w.set(zmq::sockopt::linger, 0);
  mon_c.set(zmq::sockopt::linger, 0);
  mon_w.close();
  mon_c.close();
  db_.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  spdlog::info("scheduler: stopped; {} result(s) stored this run, {} message(s) dropped", book_.results_stored(),
               dropped_frames_);
}

}  // namespace soilsweep::scheduler
