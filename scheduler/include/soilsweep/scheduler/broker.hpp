#pragma once
// The scheduler process: a ZeroMQ ROUTER for workers, a ROUTER for clients, the job book on SQLite,
// and one event loop that owns all three. Nothing a peer sends can crash it: frames that do not
// parse, are too large (ZMQ_MAXMSGSIZE), have another protocol version or name an unknown job are
// logged and dropped.
#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>

#include <zmq.hpp>

#include "soilsweep/db/database.hpp"
#include "soilsweep/proto/protocol.pb.h"
#include "soilsweep/scheduler/clock.hpp"
#include "soilsweep/scheduler/config.hpp"
#include "soilsweep/scheduler/curve_auth.hpp"
#include "soilsweep/scheduler/job_book.hpp"

namespace soilsweep::scheduler {

class Broker {
 public:
  // Opens (and migrates) the database and binds both sockets; throws on failure.
  explicit Broker(Config cfg, const Clock& clock = default_clock());
  ~Broker();
  Broker(const Broker&) = delete;
  Broker& operator=(const Broker&) = delete;

  // The endpoints actually bound (a "*" port resolved to the port chosen by the system).
  const std::string& worker_endpoint() const { return worker_ep_; }
  const std::string& client_endpoint() const { return client_ep_; }

  // Runs until `stop` becomes true, then stops leasing, waits up to stop_wait_s for the results of
  // held leases, and returns with the database consistent (leases still held stay in the database
  // and expire or are re-adopted after a restart).
  void run(const std::atomic<bool>& stop);

  // Jobs of active sweeps still queued or leased: 0 = every submitted sweep has finished (the
  // `scheduler` command's exit status says which).
  std::int64_t unfinished_jobs();

  static const Clock& default_clock();

 private:
  struct Worker {
    std::string routing_id;
    std::string host;
    std::int64_t pid = 0;
    int slots = 0;
    int threads = 0;
    bool draining = false;
    bool compatible = true;
    double last_seen = 0;
    double joined = 0;
    std::set<std::string> leases;  // job keys this worker holds, as far as the scheduler knows
    std::map<std::string, v1::LeaseProgress> progress;
    std::string engine_version;
    std::set<std::string> beds_reported;  // prepared beds it last said it holds
    std::set<std::string> beds_planned;   // beds of jobs leased to it (it will hold them)
  };

  void on_worker_frames();
  void on_client_frames();
  void handle_worker(const std::string& rid, const v1::WorkerMessage& m);
  void handle_client(const std::string& rid, const v1::ClientRequest& r);
  void tick();
  void dispatch();
  void send_worker(const std::string& rid, const v1::SchedulerMessage& m);
  void release(Worker& w, const std::string& job_key);
  v1::StatusReply status(const std::string& sweep_name);
  v1::ResultsReply results(const v1::ResultsRequest& r);  // throws a one-line error for a bad request
  std::int64_t orphan_leases();  // leased jobs whose worker is not connected (they return to the queue)
  void write_endpoints_file();

  Config cfg_;
  const Clock& clock_;
  db::Database db_;
  JobBook book_;
  zmq::context_t ctx_;
  std::unique_ptr<CurveAuthenticator> auth_;  // ZAP handler when CURVE is on (lives as long as the sockets)
  zmq::socket_t workers_sock_;
  zmq::socket_t clients_sock_;
  std::string worker_ep_, client_ep_;
  std::map<std::string, Worker> workers_;  // by worker id
  bool stopping_ = false;
  bool queue_may_have_work_ = true;
  double started_ = 0;
  double next_tick_ = 0;
  std::deque<double> completions_;  // times of stored results (throughput window)
  std::int64_t dropped_frames_ = 0;
};

}  // namespace soilsweep::scheduler
