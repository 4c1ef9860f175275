// soilsweep calibrate [MEASURED.csv | --k K --n N --plate D | --kc KC --kphi KPHI --n N [--plates D1,D2]]
//                     --sweep FILE (--db FILE [--workers N] | --scheduler tcp://HOST:PORT) [--budget 30]
//                     [--initial N] [--tolerance X] [--json] [--plot out.png]
// The DEM soil of a calibration sweep that reproduces a target response, by an adaptive search
// (analysis/calibrate.hpp) whose simulations run on the embedded or a running scheduler.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "calibrate_runs.hpp"
#include "commands.hpp"
#include "curve_options.hpp"
#include "embedded_service.hpp"
#include "service_common.hpp"
#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/analysis/gnuplot.hpp"
#include "soilsweep/dem/engine.hpp"

namespace soilsweep::cli {
namespace {

namespace cal = analysis::calibrate;

struct CalibrateArgs {
  std::string measured, sweep, db, scheduler, plot, log_level = "warn", spool, bed_cache;
  std::optional<double> k_kn, n, plate, kc_kn, kphi_kn, zmax;
  std::vector<double> plates;
  int workers = 2, threads = 1;
  cal::Options opt;
  bool json = false;
  scheduler::Config cfg;
  scheduler::curve::ClientKeyFiles keys;
};

cal::Target target_of(const CalibrateArgs& a, const cal::Space& s) {
  const double zmax = a.zmax.value_or(cal::penetration_depth_m(s.base));
  analysis::Result<cal::Target> t = analysis::Error{"give a measured curve file, --k/--n/--plate, or --kc/--kphi/--n"};
  if (!a.measured.empty()) {
    t = cal::target_from_measured(a.measured, a.plates);
  } else if (a.kc_kn || a.kphi_kn) {
    if (!a.kc_kn || !a.kphi_kn || !a.n) throw ExitCode{fail("--kc, --kphi and --n go together (Bekker)", 2)};
    std::vector<double> plates = a.plates;
    for (const auto& p : a.plates.empty() ? s.plates : std::vector<std::string>{}) plates.push_back(std::stod(p));
    t = cal::target_from_bekker(*a.kc_kn * 1e3, *a.kphi_kn * 1e3, *a.n, plates, zmax);
  } else if (a.k_kn || a.n) {
    if (!a.k_kn || !a.n || !a.plate) throw ExitCode{fail("--k, --n and --plate go together (p = k z^n on one plate)", 2)};
    t = cal::target_from_law(*a.k_kn * 1e3, *a.n, *a.plate, zmax);
  }
  if (!t) throw ExitCode{fail(t.error().message, t.error().code)};
  return *t;
}

void progress_line(const cal::Progress& p, bool tty) {
  if (p.phase.find("(waiting)") != std::string::npos) {
    if (tty)
      std::fprintf(stderr, "\r  %s: %d/%d jobs finished   ", p.phase.c_str(), p.waiting_done, p.waiting_total);
    return;
  }
  std::fprintf(stderr, "%scalibrate: %s: %d soils evaluated; runs %d new, %d reused, %d failed; best misfit %.4g",
               tty ? "\r" : "", p.phase.c_str(), p.points, p.runs_new, p.runs_reused, p.runs_failed, p.best_misfit);
  if (p.expected_improvement > 0 && std::isfinite(p.expected_improvement))
    std::fprintf(stderr, "; expected improvement %.3g", p.expected_improvement);
  std::fprintf(stderr, "\n");
}

void run_calibrate(CalibrateArgs& a) {
  if (a.db.empty() == a.scheduler.empty())
    throw ExitCode{fail("give --db FILE (embedded scheduler and local workers) or --scheduler ENDPOINT", 2)};
  if (!a.measured.empty() && (a.k_kn || a.kc_kn || a.kphi_kn || a.n))
    throw ExitCode{fail("give either a measured curve file or a law (--k/--n/--plate, --kc/--kphi/--n), not both", 2)};
  service::setup_logging(a.log_level);
  service::install_signal_handlers();
  const v1::SubmitRequest sub = service::load_submission(a.sweep, dem::engine_version());
  auto space = cal::make_space(sub.sweep(), a.sweep);
  if (!space) throw ExitCode{fail(space.error().message, space.error().code)};
  const cal::Target target = target_of(a, *space);

  std::unique_ptr<EmbeddedService> svc;
  SchedulerRunsOptions ro;
  ro.interrupted = [] { return service::stop_requested().load(); };
  if (!a.db.empty()) {
    a.cfg.db_path = a.db;
    svc = std::make_unique<EmbeddedService>(a.cfg);
    svc->start_workers({a.threads, 1, a.cfg.heartbeat_interval_s, a.cfg.liveness, a.log_level, a.spool, a.bed_cache, -1},
                       a.workers);
    ro.endpoint = svc->client_endpoint();
    ro.poll_s = 0.25;
    ro.tend = [&svc] { return svc->tend(); };
  } else {
    ro.endpoint = a.scheduler;
    ro.keys = load_curve_client_keys(a.keys);
  }
  auto runs = make_scheduler_runs(ro);
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::fprintf(stderr, "calibrate: %s against %s: %zu axes, %zu lattice soils, %zu plate(s); budget %d simulations\n",
               a.sweep.c_str(), target.source.c_str(), space->axes.size(), space->lattice_size(), target.plates.size(),
               a.opt.budget);
  auto rep = cal::calibrate(*space, target, *runs, a.opt, [tty](const cal::Progress& p) { progress_line(p, tty); });
  if (svc) svc->stop(10.0);
  if (!rep) throw ExitCode{fail(rep.error().message, rep.error().code)};
  if (a.json) {
    std::printf("%s\n", cal::report_json(*rep).c_str());
  } else {
    std::printf("%s", cal::report_text(*rep).c_str());
  }
  if (!a.plot.empty()) {
    const std::string stem = (std::filesystem::path(a.plot).parent_path() / std::filesystem::path(a.plot).stem()).string();
    const std::string script = cal::write_plot(*rep, a.plot, stem);
    const std::string gp = analysis::gnuplot::find();
    if (gp.empty()) throw ExitCode{fail("gnuplot not found: wrote " + script + " and its data; the plot is not drawn", 2)};
    if (analysis::gnuplot::run(gp, script) != 0) throw ExitCode{fail("gnuplot failed on " + script)};
    std::fprintf(stderr, "calibrate: wrote %s\n", a.plot.c_str());
  }
  if (rep->best < 0) throw ExitCode{fail("calibrate: no soil of the lattice was simulated successfully")};
}

}  // namespace

void register_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand("calibrate", "Find the DEM soil of a calibration sweep that reproduces a target response");
  cmd->add_option("measured", a->measured, "Measured curve CSV (data/shared/data/README.md format)");
  cmd->add_option("--sweep", a->sweep, "Calibration sweep: base and fixed values, and the axes' candidate values")->required();
  cmd->add_option("--k", a->k_kn, "Target k of p = k z^n, kN/m^(n+2)");
  cmd->add_option("--n", a->n, "Target n (with --k or with --kc/--kphi)");
  cmd->add_option("--plate", a->plate, "Plate diameter of the --k/--n law, m");
  cmd->add_option("--kc", a->kc_kn, "Target Bekker kc, kN/m^(n+1)");
  cmd->add_option("--kphi", a->kphi_kn, "Target Bekker kphi, kN/m^(n+2)");
  cmd->add_option("--plates", a->plates, "Plate diameters, m (Bekker target; or which measured plates to use)")->delimiter(',');
  cmd->add_option("--zmax", a->zmax, "Depth range of a law target, m (default: the sweep's penetration)");
  cmd->add_option("--db", a->db, "Database of the embedded scheduler (created if missing; stored soils are reused)");
  cmd->add_option("--scheduler", a->scheduler, "Client endpoint of a running scheduler");
  cmd->add_option("--workers", a->workers, "Local worker processes (with --db)")->default_val(a->workers)->check(CLI::PositiveNumber);
  cmd->add_option("--threads", a->threads, "OpenMP threads per job (with --db)")->default_val(a->threads);
  cmd->add_option("--spool", a->spool, "Local workers' result spool directory");
  cmd->add_option("--bed-cache", a->bed_cache, "Local workers' prepared-bed directory");
  cmd->add_option("--budget", a->opt.budget, "New simulations this run may start")->default_val(a->opt.budget)->check(CLI::PositiveNumber);
  cmd->add_option("--initial", a->opt.initial, "Latin-hypercube soils (0: axes + 3)")->default_val(0)->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance", a->opt.tolerance,
                  "Stop when the expected improvement (ln p) is below this (default: the target's scatter, >= 0.005)");
  cmd->add_option("--max-batch", a->opt.max_batch, "Soils per batch at most (0: as many as idle workers)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", a->opt.seed, "Seed of the Latin hypercube")->default_val(a->opt.seed);
  cmd->add_option("--sim-noise", a->opt.sim_noise,
                  "Smallest seed-to-seed scatter of one simulation's ln p the surrogate assumes")
      ->default_val(a->opt.sim_noise)
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", a->json, "JSON report (docs/calibration.md)");
  cmd->add_option("--plot", a->plot, "PNG of the best soil's curves against the target (gnuplot)");
  cmd->add_option("--log-level", a->log_level, "Log level of the embedded scheduler and workers")->default_val(a->log_level);
  add_scheduler_tuning(cmd, a->cfg);
  add_curve_client_options(cmd, a->keys);
  cmd->callback([a] { run_calibrate(*a); });
}

}  // namespace soilsweep::cli
