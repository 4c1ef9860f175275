// The worker daemon (see daemon.hpp).
#include "soilsweep/worker/daemon.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <thread>
#include <zmq.hpp>

#include "soilsweep/worker/spool.hpp"

namespace soilsweep::worker {
namespace {

double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string hostname() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "localhost";
  return buf;
}

struct Running {
  v1::JobSpec job;
  std::uint64_t token = 0;
  std::atomic<bool> cancel{false};
  std::atomic<bool> finished{false};
  dem::Progress progress;
  RunOutcome outcome;
  std::thread thread;
  bool abandoned = false;  // handed back or revoked: its outcome is discarded
};

// A result or failure report waiting for the scheduler's acknowledgement.
struct Outgoing {
  v1::WorkerMessage msg;
  double last_sent = 0;
  bool spooled = false;
};

constexpr int kPollMs = 5;

std::string lease_id(const std::string& key, std::uint64_t token) { return key + "#" + std::to_string(token); }

class Daemon {
 public:
  Daemon(const Options& opt, JobRunner& runner)
      : opt_(opt),
        runner_(runner),
        spool_(opt.spool_dir.empty() ? default_spool_dir() : opt.spool_dir),
        id_(opt.worker_id.empty() ? default_worker_id() : opt.worker_id),
        host_(hostname()),
        ctx_(1),
        backoff_(opt.reconnect_initial_s) {}

  int run(const std::atomic<int>& term_signals) {
    for (auto& r : spool_.load_all()) {
      v1::WorkerMessage m;
      *m.mutable_result() = r;
      outgoing_[lease_id(r.job_key(), r.lease_token())] = {m, 0, true};
    }
    spdlog::info("worker {}: {} slot(s) x {} thread(s), engine {}, spool {} ({} result(s) to re-send), scheduler {}",
                 id_, opt_.slots, opt_.threads, runner_.engine_version(), spool_.dir(), outgoing_.size(),
                 opt_.endpoint);
    connect();
    last_contact_ = mono_s();
    int rc = 0;
    for (;;) {
      const int sig = term_signals.load();
      if (sig > handled_signals_) {
        handled_signals_ = sig;
        if (opt_.drain && sig == 1) {
          draining_ = true;
          spdlog::info("worker {}: SIGTERM: draining ({} job(s) to finish)", id_, running_.size());
          send_hello();
        } else if (!terminating_) {
          terminating_ = true;
          // Tell the scheduler first that this worker takes no more work (frames on one connection
          // arrive in order): otherwise it may lease the slot a hand-back frees to a worker that is
          // leaving, and that job would wait out the lease grace.
          send_hello();
          hand_back_all("worker stopping (SIGTERM)");
        }
      }
      reap();
      if (terminating_ && running_.empty()) break;
      if (draining_ && running_.empty() && outgoing_.empty()) break;
      if (opt_.until_empty && idle_beats_ >= protocol::kUntilEmptyIdleBeats && running_.empty() && outgoing_.empty()) {
        spdlog::info("worker {}: the scheduler has no queued jobs; exiting (--until-empty)", id_);
        break;
      }
      const double now = mono_s();
      if (opt_.give_up_after_s > 0 && now - last_contact_ > opt_.give_up_after_s && running_.empty()) {
        spdlog::warn("worker {}: no word from the scheduler at {} for {:.1f} s; giving up (exit {})", id_, opt_.endpoint,
                     now - last_contact_, kExitSchedulerLost);
        rc = kExitSchedulerLost;
        break;
      }
      if (now >= next_heartbeat_) {
        send_heartbeat();
        resend_due(now);
        next_heartbeat_ = now + opt_.heartbeat_interval_s;
      }
      if (now - last_heard_ > opt_.liveness * opt_.heartbeat_interval_s) {
        spdlog::warn("worker {}: scheduler silent for {:.1f} s; reconnecting in {:.1f} s", id_, now - last_heard_,
                     backoff_);
        const double until = mono_s() + backoff_;
        while (mono_s() < until && term_signals.load() == handled_signals_) {
          reap();
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        backoff_ = std::min(2 * backoff_, opt_.reconnect_max_s);
        connect();
        continue;
      }
      zmq::pollitem_t item{sock_->handle(), 0, ZMQ_POLLIN, 0};
      try {
        // Short, so a finished job's result leaves within a few ms (job threads do not touch the socket).
        zmq::poll(&item, 1, std::chrono::milliseconds(kPollMs));
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;
        throw;
      }
      if (item.revents & ZMQ_POLLIN) receive_all();
    }
    v1::WorkerMessage bye;
    bye.mutable_goodbye()->set_reason(rc ? "scheduler lost" : terminating_ ? "stopped" : draining_ ? "drained" : "queue empty");
    send(bye);
    if (!outgoing_.empty()) {
      spdlog::warn("worker {}: {} unacknowledged result(s) stay in {} and are re-sent by the next worker on it", id_,
                   outgoing_.size(), spool_.dir());
    }
    sock_->close();  // waits up to linger_ms for queued messages
    spdlog::info("worker {}: stopped", id_);
    return rc;
  }

 private:
  void connect() {
    if (sock_) sock_->close();
    sock_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::dealer);
    sock_->set(zmq::sockopt::linger, opt_.linger_ms);
    sock_->set(zmq::sockopt::maxmsgsize, opt_.max_message_bytes);
    transport::curve::apply_client(*sock_, opt_.curve);  // CURVE (deploy issue)
    sock_->set(zmq::sockopt::reconnect_ivl, static_cast<int>(opt_.reconnect_initial_s * 1000));
    sock_->set(zmq::sockopt::reconnect_ivl_max, static_cast<int>(opt_.reconnect_max_s * 1000));
    sock_->connect(opt_.endpoint);
    last_heard_ = mono_s();
    send_hello();
    send_heartbeat();
    next_heartbeat_ = mono_s() + opt_.heartbeat_interval_s;
    for (auto& [id, o] : outgoing_) {
      send(o.msg);
      o.last_sent = mono_s();
    }
  }

  void send(v1::WorkerMessage m) {
    m.set_worker_id(id_);
    const std::string bytes = protocol::encode(m);
    try {
      if (!sock_->send(zmq::buffer(bytes), zmq::send_flags::dontwait)) {
        spdlog::debug("worker {}: send queue full; message dropped (re-sent later)", id_);
      }
    } catch (const zmq::error_t& e) {
      spdlog::warn("worker {}: send failed: {}", id_, e.what());
    }
  }

  void send_hello() {
    v1::WorkerMessage m;
    auto* h = m.mutable_hello();
    h->set_threads(opt_.threads);
    h->set_slots(opt_.slots);
    h->set_host(host_);
    h->set_pid(static_cast<std::int64_t>(getpid()));
    h->set_engine_version(runner_.engine_version());
    h->set_draining(draining_ || terminating_);
    for (const auto& k : runner_.held_beds()) h->add_bed_keys(k);
    send(m);
  }

  void send_heartbeat() {
    v1::WorkerMessage m;
    auto* hb = m.mutable_heartbeat();
    hb->set_slots(opt_.slots);
    hb->set_threads(opt_.threads);
    hb->set_draining(draining_ || terminating_);
    for (const auto& k : runner_.held_beds()) hb->add_bed_keys(k);
    for (const auto& [key, r] : running_) {
      if (r->abandoned) continue;
      auto* lp = hb->add_leases();
      lp->set_job_key(key);
      lp->set_lease_token(r->token);
      lp->set_stage(r->progress.stage.load());
      lp->set_sim_time_s(r->progress.sim_time_s.load());
      lp->set_total_time_s(r->progress.total_time_s.load());
      lp->set_steps(r->progress.steps.load());
      lp->set_sphere_steps_per_s(r->progress.sphere_steps_per_s.load());
    }
    for (const auto& [id, o] : outgoing_) {
      if (!o.msg.has_result()) continue;
      auto* lp = hb->add_leases();
      lp->set_job_key(o.msg.result().job_key());
      lp->set_lease_token(o.msg.result().lease_token());
      lp->set_stage(static_cast<int>(dem::Stage::Done));
    }
    send(m);
  }

  void resend_due(double now) {
    for (auto& [id, o] : outgoing_) {
      if (now - o.last_sent >= opt_.result_resend_s) {
        spdlog::info("worker {}: re-sending unacknowledged {}", id_, id);
        send(o.msg);
        o.last_sent = now;
      }
    }
  }

  void hand_back_all(const std::string& reason) {
    for (auto& [key, r] : running_) {
      if (r->abandoned) continue;
      v1::WorkerMessage m;
      auto* hb = m.mutable_hand_back();
      hb->set_job_key(key);
      hb->set_lease_token(r->token);
      hb->set_reason(reason);
      send(m);
      r->abandoned = true;
      r->cancel = true;
      spdlog::info("worker {}: handed back {}", id_, key);
    }
  }

  void start(const v1::Assign& a) {
    auto r = std::make_unique<Running>();
    r->job = a.job();
    r->token = a.lease_token();
    Running* raw = r.get();
    const std::string key = a.job().job_key();
    running_[key] = std::move(r);
    spdlog::info("worker {}: running {} (sweep {}, attempt {})", id_, key, a.job().sweep_name(), a.attempt());
    raw->thread = std::thread([this, raw] {
      RunContext ctx;
      ctx.threads = opt_.threads;
      ctx.cancel = &raw->cancel;
      ctx.progress = &raw->progress;
      try {
        raw->outcome = runner_.run(raw->job, ctx);
      } catch (const std::exception& e) {
        raw->outcome.kind = RunOutcome::Kind::Failed;
        raw->outcome.error = e.what();
      }
      raw->finished = true;
    });
  }

  void reap() {
    for (auto it = running_.begin(); it != running_.end();) {
      Running& r = *it->second;
      if (!r.finished.load()) {
        ++it;
        continue;
      }
      r.thread.join();
      const std::string key = it->first;
      if (r.abandoned) {
        spdlog::info("worker {}: {} stopped (lease given up)", id_, key);
      } else if (r.outcome.kind == RunOutcome::Kind::Done) {
        v1::WorkerMessage m;
        auto* res = m.mutable_result();
        res->set_job_key(key);
        res->set_lease_token(r.token);
        *res->mutable_result() = std::move(r.outcome.result);
        Outgoing o{m, mono_s(), false};
        try {
          spool_.save(*res);
          o.spooled = true;
        } catch (const std::exception& e) {
          spdlog::error("worker {}: cannot keep the result of {} on disk: {}", id_, key, e.what());
        }
        spdlog::info("worker {}: {} done; sending its result", id_, key);
        send(m);
        outgoing_[lease_id(key, r.token)] = std::move(o);
      } else if (r.outcome.kind == RunOutcome::Kind::Failed) {
        v1::WorkerMessage m;
        auto* f = m.mutable_failure();
        f->set_job_key(key);
        f->set_lease_token(r.token);
        f->set_error(r.outcome.error);
        f->set_deterministic(r.outcome.deterministic);
        spdlog::warn("worker {}: {} failed{}: {}", id_, key, r.outcome.deterministic ? " (simulation)" : "",
                     r.outcome.error);
        send(m);
        outgoing_[lease_id(key, r.token)] = {m, mono_s(), false};
      } else {
        v1::WorkerMessage m;
        m.mutable_hand_back()->set_job_key(key);
        m.mutable_hand_back()->set_lease_token(r.token);
        m.mutable_hand_back()->set_reason("cancelled");
        send(m);
      }
      it = running_.erase(it);
    }
  }

  void receive_all() {
    for (;;) {
      zmq::message_t msg;
      std::optional<size_t> n;
      try {
        n = sock_->recv(msg, zmq::recv_flags::dontwait);
      } catch (const zmq::error_t& e) {
        spdlog::warn("worker {}: receive failed: {}", id_, e.what());
        return;
      }
      if (!n) return;
      v1::SchedulerMessage m;
      const std::string why = protocol::decode(msg.to_string_view(), m, static_cast<size_t>(opt_.max_message_bytes));
      if (!why.empty()) {
        spdlog::warn("worker {}: dropped a message from the scheduler: {}", id_, why);
        continue;
      }
      last_heard_ = mono_s();
      last_contact_ = last_heard_;
      backoff_ = opt_.reconnect_initial_s;
      handle(m);
    }
  }

  void hand_back(const v1::Assign& a, const std::string& reason) {
    v1::WorkerMessage m;
    m.mutable_hand_back()->set_job_key(a.job().job_key());
    m.mutable_hand_back()->set_lease_token(a.lease_token());
    m.mutable_hand_back()->set_reason(reason);
    send(m);
  }

  void forget(const std::string& key, std::uint64_t token) {
    auto it = outgoing_.find(lease_id(key, token));
    if (it == outgoing_.end()) return;
    if (it->second.spooled) spool_.remove(key, token);
    outgoing_.erase(it);
  }

  void handle(const v1::SchedulerMessage& m) {
    switch (m.body_case()) {
      case v1::SchedulerMessage::kHeartbeat: {
        const bool idle = m.heartbeat().queued_jobs() == 0 && running_.empty() && outgoing_.empty();
        idle_beats_ = idle ? idle_beats_ + 1 : 0;
        break;
      }
      case v1::SchedulerMessage::kAssign: {
        const auto& a = m.assign();
        const std::string& key = a.job().job_key();
        idle_beats_ = 0;
        if (draining_ || terminating_) {
          hand_back(a, "worker is stopping");
        } else if (running_.count(key)) {
          if (running_[key]->token != a.lease_token()) hand_back(a, "already running this job under another lease");
        } else if (static_cast<int>(running_.size()) >= opt_.slots) {
          hand_back(a, "no free slot");
        } else {
          start(a);
        }
        break;
      }
      case v1::SchedulerMessage::kAck:
        spdlog::info("worker {}: {} acknowledged ({})", id_, m.ack().job_key(), v1::Ack::Kind_Name(m.ack().kind()));
        forget(m.ack().job_key(), m.ack().lease_token());
        break;
      case v1::SchedulerMessage::kReject:
        spdlog::warn("worker {}: {} rejected: {}", id_, m.reject().job_key(), m.reject().reason());
        forget(m.reject().job_key(), m.reject().lease_token());
        break;
      case v1::SchedulerMessage::kRevoke: {
        auto it = running_.find(m.revoke().job_key());
        if (it != running_.end() && it->second->token == m.revoke().lease_token() && !it->second->abandoned) {
          spdlog::info("worker {}: {} revoked: {}", id_, it->first, m.revoke().reason());
          it->second->abandoned = true;
          it->second->cancel = true;
        }
        break;
      }
      default:
        spdlog::warn("worker {}: dropped a scheduler message of unknown type", id_);
        break;
    }
  }

  const Options& opt_;
  JobRunner& runner_;
  Spool spool_;
  std::string id_;
  std::string host_;
  zmq::context_t ctx_;
  std::unique_ptr<zmq::socket_t> sock_;
  std::map<std::string, std::unique_ptr<Running>> running_;
  std::map<std::string, Outgoing> outgoing_;
  double last_heard_ = 0;
  double last_contact_ = 0;  // last message received (connect() does not reset it)
  double next_heartbeat_ = 0;
  double backoff_;
  int idle_beats_ = 0;
  int handled_signals_ = 0;
  bool draining_ = false;
  bool terminating_ = false;
};

}  // namespace

std::string default_worker_id() {
  std::random_device rd;
  char suffix[8];
  std::snprintf(suffix, sizeof suffix, "%04x", static_cast<unsigned>(rd() & 0xffff));
  return hostname() + "-" + std::to_string(getpid()) + "-" + suffix;
}

std::string default_spool_dir() {
  const char* tmp = std::getenv("TMPDIR");
  return (std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / ("soilsweep-spool-" + std::to_string(getuid())))
      .string();
}

int run_worker(const Options& opt, JobRunner& runner, const std::atomic<int>& term_signals) {
  Daemon d(opt, runner);
  return d.run(term_signals);
}

}  // namespace soilsweep::worker
