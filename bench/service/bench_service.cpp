// bench_service [--jobs N] [--workers W]: measures the sweep service itself.
//  1. Overhead per job: one worker runs N minimal DEM jobs one after the other through an in-process
//     scheduler (real ZeroMQ on loopback, real SQLite file with synchronous=FULL). Overhead per job =
//     (time from submit to the last result stored) / N - mean engine+fit wall time per job: the lease
//     commit, Assign, result transfer, result commit, Ack and the next lease.
//  2. Throughput: W worker daemons (own DEALER sockets on loopback) on 8 x N jobs: jobs/s sustained.
// The jobs are real: the tiny preset with a very short penetration (0.05 s).
// 0. The state machine + SQLite alone (no sockets, no engine): the ceiling of one scheduler.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/scheduler/broker.hpp"
#include "soilsweep/scheduler/client.hpp"
#include "soilsweep/scheduler/job_book.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/daemon.hpp"
#include "soilsweep/worker/dem_job.hpp"

using namespace soilsweep;

namespace {

double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// N distinct minimal jobs (one axis of seeds, so each spec is different and nothing is reused).
v1::SubmitRequest minimal_sweep(const std::string& name, int n) {
  v1::SubmitRequest r;
  auto* s = r.mutable_sweep();
  s->set_name(name);
  v1::SimSpec b = spec::load_sim_spec("tiny");
  b.mutable_bevameter()->set_duration_s(0.05);  // the tiny bed, with a very short penetration
  *s->mutable_base() = b;
  for (int i = 0; i < n; ++i) s->add_seeds(static_cast<std::uint64_t>(1000 + i));
  r.set_source_text("bench");
  return r;
}

// The scheduler's own cost per job, without sockets or the engine: lease (one commit) + result with a
// 40-point curve (one commit), through the job state machine on a real SQLite file (synchronous=FULL).
// This bounds the jobs/s one scheduler sustains, whatever the workers.
double book_cost_per_job_s(const std::string& dir, int n) {
  scheduler::Config cfg;
  cfg.engine_version = "bench";
  scheduler::SystemClock clock;
  const std::string path = dir + "/book.db";
  std::filesystem::remove(path);
  auto d = db::Database::open(path);
  scheduler::JobBook book(d, cfg, clock);
  book.submit(minimal_sweep("book", n));
  const double t0 = mono_s();
  std::string why;
  int k = 0;
  while (auto a = book.lease("w")) {
    v1::WorkerResult w;
    w.set_job_key(a->job().job_key());
    w.set_lease_token(a->lease_token());
    auto* r = w.mutable_result();
    r->set_job_key(a->job().job_key());
    for (int i = 0; i < 40; ++i) r->add_trace()->set_pressure_pa(i);
    r->mutable_fit()->set_k_si(1e5);
    r->mutable_fit()->set_n(1);
    r->mutable_fit()->set_points(40);
    book.on_result("w", w, why);
    ++k;
  }
  return (mono_s() - t0) / std::max(1, k);
}

struct Run {
  double elapsed_s = 0, mean_job_wall_s = 0;
  int done = 0;
};

Run run_service(const std::string& dir, int jobs, int workers) {
  scheduler::Config cfg;
  cfg.db_path = dir + "/bench-" + std::to_string(workers) + ".db";
  std::filesystem::remove(cfg.db_path);
  cfg.worker_endpoint = "tcp://127.0.0.1:*";
  cfg.client_endpoint = "tcp://127.0.0.1:*";
  worker::DemJobRunner runner;
  cfg.engine_version = runner.engine_version();
  scheduler::Broker broker(cfg);
  std::atomic<bool> stop{false};
  std::thread bt([&] { broker.run(stop); });
  std::atomic<int> signals{0};
  std::vector<std::thread> ws;
  std::vector<worker::Options> opts(static_cast<size_t>(workers));
  for (int i = 0; i < workers; ++i) {
    auto& o = opts[static_cast<size_t>(i)];
    o.endpoint = broker.worker_endpoint();
    o.worker_id = "bench-w" + std::to_string(i);
    o.spool_dir = dir + "/spool-" + std::to_string(i);
    ws.emplace_back([&o, &runner, &signals] { worker::run_worker(o, runner, signals); });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // workers connected
  v1::ClientRequest req;
  *req.mutable_submit() = minimal_sweep("bench", jobs);
  const double t0 = mono_s();
  scheduler::call_scheduler(broker.client_endpoint(), req, 60);
  auto ro = db::Database::open(cfg.db_path, {db::OpenMode::ReadOnly});
  Run r;
  for (;;) {
    const auto c = db::sweep_counts(ro, "bench");
    if (!c.empty() && c[0].state != "active") {
      r.done = static_cast<int>(c[0].done);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.elapsed_s = mono_s() - t0;
  double wall = 0;
  const auto rows = db::query_results(ro);
  for (const auto& v : rows) wall += v.wall_s;
  r.mean_job_wall_s = rows.empty() ? 0 : wall / static_cast<double>(rows.size());
  signals = 1;
  for (auto& t : ws) t.join();
  stop = true;
  bt.join();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int jobs = 10, workers = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--jobs") jobs = std::atoi(argv[i + 1]);
    if (a == "--workers") workers = std::atoi(argv[i + 1]);
  }
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
  spdlog::set_level(spdlog::level::err);
  const std::string dir = (std::filesystem::temp_directory_path() / ("soilsweep-bench-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const unsigned cores = std::thread::hardware_concurrency();

  const double book = book_cost_per_job_s(dir, 200);
  std::printf("state machine + SQLite: %.2f ms per job (lease commit + result commit), i.e. at most %.0f jobs/s per scheduler\n",
              book * 1e3, 1 / book);
  const Run one = run_service(dir, jobs, 1);
  const double per_job = one.elapsed_s / one.done;
  std::printf("overhead: 1 worker, %d minimal DEM jobs in %.3f s: %.2f ms per job, of which engine+fit %.2f ms; "
              "scheduler overhead %.2f ms per job (enqueue -> result stored)\n",
              one.done, one.elapsed_s, per_job * 1e3, one.mean_job_wall_s * 1e3, (per_job - one.mean_job_wall_s) * 1e3);
  const Run many = run_service(dir, jobs * 2, workers);
  if (many.done != jobs * 2) std::printf("(%d of %d jobs done in the throughput run; the rest failed in the engine)\n", many.done, jobs * 2);
  std::printf("throughput: %d workers, %d minimal DEM jobs in %.3f s: %.1f jobs/s (mean engine+fit %.2f ms per job, %u cores)\n",
              workers, many.done, many.elapsed_s, many.done / many.elapsed_s, many.mean_job_wall_s * 1e3, cores);
  std::filesystem::remove_all(dir);
  return 0;
}
