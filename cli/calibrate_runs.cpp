// Scheduler-backed BatchRuns of `calibrate` (calibrate_runs.hpp).
#include "calibrate_runs.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::cli {
namespace {

using analysis::Error;
using analysis::Result;
using analysis::RunRequest;
using analysis::calibrate::JobOutcome;
using analysis::calibrate::PointRequest;

class SchedulerRuns final : public analysis::calibrate::BatchRuns {
 public:
  explicit SchedulerRuns(SchedulerRunsOptions o) : o_(std::move(o)) {}
  // The job keys are made with this binary's engine version, as `submit` checks sweeps with it.
  std::string engine_version() const override { return dem::engine_version(); }

  int free_slots() override {
    v1::ClientRequest req;
    req.mutable_status();
    try {
      const v1::StatusReply s = scheduler::call_scheduler(o_.endpoint, req, o_.timeout_s, o_.keys).status();
      long long free = 0, queued = 0;
      for (const auto& w : s.workers())
        if (!w.draining()) free += std::max(0, w.slots() - w.leases());
      for (const auto& sw : s.sweeps())
        if (sw.state() == "active") queued += sw.queued();
      return static_cast<int>(std::max<long long>(1, free - queued));
    } catch (const std::exception&) {  // ClientError, or ZeroMQ interrupted by a signal
      return 1;  // the next request reports the error
    }
  }

  Result<std::vector<JobOutcome>> stored(const std::vector<RunRequest>& jobs) override {
    std::vector<std::string> keys;
    for (const auto& j : jobs) keys.push_back(j.job_key);
    try {
      // The calibration's own soil sweeps (an earlier run of it): their soils count against its budget.
      std::set<std::string> sweeps;
      v1::ClientRequest sreq;
      sreq.mutable_status();
      const v1::ClientReply status = scheduler::call_scheduler(o_.endpoint, sreq, o_.timeout_s, o_.keys);
      for (const auto& sw : status.status().sweeps()) sweeps.insert(sw.name());
      const auto got = scheduler::fetch_results(o_.endpoint, keys, true, o_.timeout_s, o_.keys);
      std::vector<JobOutcome> out;
      for (size_t i = 0; i < got.size(); ++i) {
        out.push_back(outcome(got[i]));
        out.back().own = sweeps.count(jobs[i].sweep_name) > 0;
      }
      return out;
    } catch (const scheduler::ClientError& e) {
      return failure(e);
    } catch (const std::exception& e) {  // e.g. ZeroMQ's EINTR when Ctrl-C lands in a receive
      return failure(e);
    }
  }

  Result<std::vector<std::vector<JobOutcome>>> run(const std::vector<PointRequest>& pts,
                                                   const std::function<void(int, int)>& waiting) override {
    std::set<std::string> names;
    std::map<std::string, bool> was_done;  // job key -> stored before this submission
    try {
      {
        std::vector<std::string> keys;
        for (const auto& p : pts)
          for (const auto& j : p.jobs) keys.push_back(j.job_key);
        for (const auto& g : scheduler::fetch_results(o_.endpoint, keys, false, o_.timeout_s, o_.keys))
          was_done[g.job_key()] = g.state() == "done";
      }
      for (const auto& p : pts) {
        v1::ClientRequest req;
        *req.mutable_submit()->mutable_sweep() = p.sweep;
        req.mutable_submit()->set_source_text(spec::canonical_text(p.sweep));
        req.mutable_submit()->set_source_path("soilsweep calibrate");
        (void)scheduler::call_scheduler(o_.endpoint, req, o_.timeout_s, o_.keys);
        names.insert(p.sweep.name());
      }
      v1::ClientRequest sreq;
      sreq.mutable_status();
      for (;;) {
        if (o_.interrupted && o_.interrupted()) return interrupted_error();
        if (o_.tend && !o_.tend()) return Error{"calibrate: every local worker process died; a rerun resumes"};
        const v1::StatusReply s = scheduler::call_scheduler(o_.endpoint, sreq, o_.timeout_s, o_.keys).status();
        long long done = 0, total = 0;
        bool active = false;
        for (const auto& sw : s.sweeps()) {
          if (!names.count(sw.name())) continue;
          done += sw.done() + sw.failed() + sw.cancelled();
          total += sw.total();
          active = active || sw.state() == "active";
        }
        if (waiting) waiting(static_cast<int>(done), static_cast<int>(total));
        if (!active) break;
        std::this_thread::sleep_for(std::chrono::duration<double>(o_.poll_s));
      }
      std::vector<std::vector<JobOutcome>> out;
      for (const auto& p : pts) {
        std::vector<std::string> keys;
        for (const auto& j : p.jobs) keys.push_back(j.job_key);
        out.emplace_back();
        for (const auto& g : scheduler::fetch_results(o_.endpoint, keys, true, o_.timeout_s, o_.keys)) {
          JobOutcome oc = outcome(g);
          oc.reused = was_done[g.job_key()];
          out.back().push_back(std::move(oc));
        }
      }
      return out;
    } catch (const scheduler::ClientError& e) {
      return failure(e);
    } catch (const std::exception& e) {  // e.g. ZeroMQ's EINTR when Ctrl-C lands in a receive
      return failure(e);
    }
  }

 private:
  Error failure(const std::exception& e) const {
    if (o_.interrupted && o_.interrupted()) return interrupted_error();
    return Error{std::string("--scheduler: ") + e.what()};
  }
  static Error interrupted_error() {
    return Error{"calibrate: interrupted; the submitted soils stay in the database (or run on) and a rerun resumes "
                 "from them",
                 130};
  }
  static JobOutcome outcome(const v1::JobOutcome& g) {
    JobOutcome o;
    if (g.state() == "done") {
      o.state = JobOutcome::State::Done;
      o.result = g.result();
    } else if (g.state() == "failed" || g.state() == "cancelled") {
      o.state = JobOutcome::State::Failed;
      o.error = g.error().empty() ? g.state() : g.error();
    }
    return o;
  }
  SchedulerRunsOptions o_;
};

}  // namespace

std::unique_ptr<analysis::calibrate::BatchRuns> make_scheduler_runs(SchedulerRunsOptions o) {
  return std::make_unique<SchedulerRuns>(std::move(o));
}

}  // namespace soilsweep::cli
