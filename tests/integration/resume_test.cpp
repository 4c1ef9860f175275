// What the batch scripts (deploy/slurm) rely on, with real scheduler and worker processes: the
// scheduler's exit status says whether the sweep finished (0, or 3 with jobs left); a resumed
// scheduler re-queues the leases of workers that are gone after --resume-grace, not the lease grace,
// and meanwhile counts them as queued so an --until-empty worker stays for them; a worker gives up on
// a silent scheduler (--give-up-after, exit 75); --endpoints-file names the ports the system chose.
#include <csignal>

#include "../common/cluster.hpp"

namespace soilsweep::test {
namespace {

const char* kOneJob = "axes { path: \"material.static_friction\" values: [\"0.5\"] }";

// A scheduler of the cluster `c` with its own lease grace (the Cluster's is 2 s).
void start_scheduler(Cluster& c, const std::string& lease_grace, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"scheduler",    "--db",        c.db_path,   "--bind",      c.worker_ep(),
                                   "--client-bind", c.client_ep(), "--heartbeat", kHeartbeat, "--liveness",
                                   kLiveness,      "--lease-grace", lease_grace, "--stop-wait", "1"};
  args.insert(args.end(), extra.begin(), extra.end());
  const std::string log = c.dir / ("scheduler" + std::to_string(c.schedulers_started++));
  c.scheduler = std::make_unique<Process>(args, log + ".out", log + ".err");
}

TEST(Resume, SchedulerExitStatusSaysWhetherTheSweepFinished) {
  Cluster c("resume-exit");
  start_scheduler(c, "2");
  ASSERT_EQ(c.submit(c.write_sweep("one", kOneJob)).status, 0) << c.logs();
  c.scheduler->kill(SIGTERM);
  EXPECT_EQ(c.scheduler->wait(15), 3) << "stopped with the job queued";
  EXPECT_NE(read_file(c.dir / "scheduler0.err").find("1 job(s) of active sweeps still queued or running"),
            std::string::npos)
      << c.logs();

  start_scheduler(c, "2");
  c.start_worker("w", {"--until-empty"});
  ASSERT_TRUE(c.wait_sweep_finished("one", 120)) << c.logs();
  EXPECT_EQ(c.workers["w"]->wait(30), 0) << c.logs();
  c.scheduler->kill(SIGTERM);
  EXPECT_EQ(c.scheduler->wait(15), 0) << "the sweep finished";
}

TEST(Resume, StaleLeasesOfGoneWorkersAreRequeuedAfterTheResumeGraceAndUntilEmptyWorkersWait) {
  Cluster c("resume-stale");
  // A lease grace far longer than the test: only --resume-grace can bring the job back in time.
  const std::string long_grace = "600";
  start_scheduler(c, long_grace);
  c.start_worker("gone");
  ASSERT_EQ(c.submit(c.write_sweep("one", kOneJob)).status, 0) << c.logs();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto js = c.jobs("one");
        return !js.empty() && js[0].state == db::JobState::Leased;
      },
      60))
      << c.logs();
  c.workers["gone"]->kill(SIGKILL);
  c.workers["gone"]->wait(5);
  c.scheduler->kill(SIGTERM);
  EXPECT_EQ(c.scheduler->wait(15), 3) << c.logs();

  // Resumed: the lease stays in the database; a new --until-empty worker sees no queued job, but the
  // orphaned lease counts as queued, so it stays until the job comes back and runs it.
  const double t0 = mono_s();
  start_scheduler(c, long_grace, {"--resume-grace", "2"});
  c.start_worker("new", {"--until-empty"});
  ASSERT_TRUE(c.wait_sweep_finished("one", 120)) << c.logs() << read_file(c.dir / "scheduler1.err");
  EXPECT_LT(mono_s() - t0, 300) << "re-queued after the lease grace, not the resume grace";
  c.expect_all_done_once("one", 1);
  EXPECT_EQ(c.jobs("one")[0].worker_id, "new");
  EXPECT_EQ(c.workers["new"]->wait(30), 0) << c.logs();
  EXPECT_NE(read_file(c.dir / "scheduler1.err").find("1 leased from before (re-queued unless re-adopted within 2 s)"),
            std::string::npos)
      << read_file(c.dir / "scheduler1.err");
  c.scheduler->kill(SIGTERM);
  EXPECT_EQ(c.scheduler->wait(15), 0);
}

TEST(Resume, WorkerGivesUpOnASilentScheduler) {
  Cluster c("resume-give-up");  // nobody listens on its ports
  const double t0 = mono_s();
  auto& w = c.start_worker("lonely", {"--give-up-after", "1"});
  EXPECT_EQ(w.wait(30), 75) << w.err();
  EXPECT_GE(mono_s() - t0, 1.0);
  EXPECT_NE(w.err().find("giving up (exit 75)"), std::string::npos) << w.err();
}

TEST(Resume, EndpointsFileNamesThePortsTheSystemChose) {
  Cluster c("resume-endpoints");
  const std::string file = c.dir / "endpoints";
  Process s({"scheduler", "--db", c.db_path, "--bind", "tcp://*:*", "--client-bind", "tcp://*:*", "--endpoints-file",
             file, "--advertise-host", "node7"},
            c.dir / "s.out", c.dir / "s.err");
  ASSERT_TRUE(wait_until([&] { return !read_file(file).empty(); }, 30)) << s.err();
  // Without keys the sockets are bound to 127.0.0.1, so that is what peers are told (not node7).
  const std::string text = read_file(file);
  const auto client = text.find("client tcp://127.0.0.1:");
  ASSERT_NE(text.find("worker tcp://127.0.0.1:"), std::string::npos) << text;
  ASSERT_NE(client, std::string::npos) << text;
  const std::string ep = text.substr(client + 7, text.find('\n', client) - client - 7);
  EXPECT_EQ(run_soilsweep({"health", "--scheduler", ep, "--timeout", "10"}, c.dir.path().string()).status, 0) << ep;
  EXPECT_NE(s.err().find("workers on tcp://127.0.0.1:"), std::string::npos) << s.err();
  s.kill(SIGTERM);
  EXPECT_EQ(s.wait(15), 0) << "no sweep: nothing unfinished";
}

}  // namespace
}  // namespace soilsweep::test
