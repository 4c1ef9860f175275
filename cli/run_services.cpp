// RunService implementations (run_services.hpp): local runs and scheduler submissions.
#include "run_services.hpp"

#include <cstdio>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "soilsweep/db/jobs.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/scheduler/job_book.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep::cli {
namespace {

using analysis::Error;
using analysis::Result;
using analysis::RunReply;
using analysis::RunRequest;

// Runs the job here with the worker's job code and stores it as the scheduler would.
class LocalRuns final : public analysis::RunService {
 public:
  explicit LocalRuns(int threads) : threads_(threads) {}
  std::string engine_version() const override { return runner_.engine_version(); }

  Result<RunReply> run(db::Database& dbh, const RunRequest& req) override {
    const db::NewJob nj = scheduler::job_row(req.spec, req.job_key, engine_version());
    db::submit_sweep(dbh, {req.sweep_name, "soilsweep diagnose --extend local", "", nj.spec_text}, {nj},
                     db::now_unix_s());
    auto job = db::find_job(dbh, req.job_key);
    if (!job) return Error{"--db " + dbh.path() + ": extension job not stored"};
    if (!logger_set_) {  // the engine logs its stages; keep stdout for the report (--json)
      spdlog::set_default_logger(spdlog::stderr_color_mt("diagnose-extend"));
      logger_set_ = true;
    }
    std::fprintf(stderr, "diagnose: running %s (%s) locally, job %lld\n", req.effect.c_str(), req.what.c_str(),
                 static_cast<long long>(job->id));
    v1::JobSpec js;
    js.set_job_key(req.job_key);
    js.set_sweep_name(req.sweep_name);
    *js.mutable_spec() = req.spec;
    worker::RunContext ctx;
    ctx.threads = threads_;
    const worker::RunOutcome out = runner_.run(js, ctx);
    const double now = db::now_unix_s();
    RunReply rep;
    db::Transaction tx(dbh);
    scheduler::begin_local_attempt(*job, now);
    if (out.kind != worker::RunOutcome::Kind::Done) {
      scheduler::store_final_failure(dbh, *job, out.error, now);
      tx.commit();
      rep.kind = RunReply::Kind::Failed;
      rep.message = req.effect + " (" + req.what + "): extension run failed: " + out.error;
      return rep;
    }
    scheduler::store_result(dbh, *job, 1, "diagnose-local", out.result, now);
    tx.commit();
    rep.kind = RunReply::Kind::Done;
    rep.job = std::to_string(job->id);
    rep.result = out.result;
    return rep;
  }

 private:
  int threads_;
  worker::DemJobRunner runner_;
  bool logger_set_ = false;
};

// Submits the job to a running scheduler as a sweep of one; a rerun reuses the stored result.
class SubmittedRuns final : public analysis::RunService {
 public:
  explicit SubmittedRuns(std::string endpoint) : endpoint_(std::move(endpoint)) {}
  std::string engine_version() const override { return runner_.engine_version(); }

  Result<RunReply> run(db::Database&, const RunRequest& req) override {
    v1::ClientRequest creq;
    auto* sub = creq.mutable_submit();
    sub->mutable_sweep()->set_name(req.sweep_name);
    sub->mutable_sweep()->set_description(req.description);
    *sub->mutable_sweep()->mutable_base() = req.spec;
    sub->set_source_text(spec::canonical_text(req.spec));
    try {
      const v1::ClientReply rep = scheduler::call_scheduler(endpoint_, creq);
      RunReply r;
      r.kind = RunReply::Kind::Submitted;
      r.message = "submitted sweep " + req.sweep_name + " (" + req.effect + ": " + req.what + ", " +
                  std::to_string(rep.submit().jobs_total()) +
                  " job); rerun once it is done to report the gain (the stored result is reused)";
      return r;
    } catch (const scheduler::ClientError& ex) {
      return Error{std::string("--extend submit: ") + ex.what()};
    }
  }

 private:
  std::string endpoint_;
  worker::DemJobRunner runner_;  // only for its engine version (the job key)
};

}  // namespace

std::unique_ptr<analysis::RunService> make_run_service(const std::string& mode, const std::string& scheduler,
                                                       int threads) {
  if (mode == "local") return std::make_unique<LocalRuns>(threads);
  if (mode == "submit") return std::make_unique<SubmittedRuns>(scheduler);
  return nullptr;
}

}  // namespace soilsweep::cli
