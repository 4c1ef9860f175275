// soilsweep diagnose MEASURED.csv [MORE.csv ...] [--db soils.db] [--extend none|local|submit]
//                   [--json] [--report out.md]
// Names the effects of the catalogue found in measured bevameter data, compares the data with the
// simulated soils of a database and, with --extend, runs the extended simulations and reports the
// gain (docs/diagnosis.md). All files are one measured soil (e.g. one file per plate size).
#include <cstdio>
#include <fstream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "run_services.hpp"
#include "soilsweep/analysis/diagnose.hpp"

namespace soilsweep::cli {
namespace {

namespace dg = fitting::diagnose;

struct DiagnoseArgs {
  std::vector<std::string> files;
  std::string db, extend = "none", report, scheduler = "tcp://127.0.0.1:5555";
  bool json = false;
  int threads = 2;
};

void print_text(const dg::Diagnosis& d, const dg::SimulationReport& sim, const dg::GainReport& gain) {
  std::printf("%zu trials; shape model by BIC: %s; RMSE ln p %.4g (Bernstein) -> %.4g (extended)\n",
              d.trials.size(), d.best_model.c_str(), d.rmse_lnp_baseline, d.rmse_lnp_extended);
  for (const auto& e : d.effects) {
    std::printf("%-18s %-14s", e.id.c_str(), e.detected ? "DETECTED" : e.evaluable ? "not detected" : "not evaluable");
    for (const auto& p : e.parameters) {
      std::printf(" %s=%.4g", p.name.c_str(), p.value);
      if (p.has_interval) std::printf(" [%.4g, %.4g]", p.lo, p.hi);
    }
    for (const auto& en : e.evidence)
      if (en.key == "delta_bic" || en.key == "status" || en.key == "size_p_value" || en.key == "spikes") {
        if (const auto* v = std::get_if<double>(&en.value)) std::printf("  %s=%.4g", en.key.c_str(), *v);
        if (const auto* v = std::get_if<long>(&en.value)) std::printf("  %s=%ld", en.key.c_str(), *v);
        if (const auto* v = std::get_if<std::string>(&en.value)) std::printf("  (%s)", v->c_str());
      }
    std::printf("\n");
    if (e.detected) std::printf("    cause: %s\n    extension: %s\n", e.cause.c_str(), e.extension.c_str());
  }
  if (sim.evaluated) {
    std::printf("database %s: %ld simulated soils, n %.3g..%.3g\n", sim.database.c_str(), sim.soils,
                sim.db_n_min, sim.db_n_max);
    if (!sim.best_eq6.empty())
      std::printf("  best by Eq. 6: job %s (k %.4g kN/m^(n+2), n %.3g, Eq.6 %.3g, L2 %.3g)\n", sim.best_eq6[0].job.c_str(),
                  sim.best_eq6[0].k / 1e3, sim.best_eq6[0].n, sim.best_eq6[0].eq6_rel, sim.best_eq6[0].l2_log);
    if (!sim.best_l2.empty())
      std::printf("  best by L2:    job %s (k %.4g kN/m^(n+2), n %.3g, Eq.6 %.3g, L2 %.3g)\n", sim.best_l2[0].job.c_str(),
                  sim.best_l2[0].k / 1e3, sim.best_l2[0].n, sim.best_l2[0].eq6_rel, sim.best_l2[0].l2_log);
    for (const auto& u : sim.unreachable) std::printf("  no simulated soil produces: %s\n", u.c_str());
  } else {
    std::printf("simulation: %s\n", sim.reason.c_str());
  }
  for (const auto& r : gain.rows) {
    const std::string jobs = r.replicates > 1 ? "job " + r.job + ", mean of " + std::to_string(r.replicates) + " seeds"
                                              : "job " + r.job;
    std::printf("gain %s (%s): RMSE ln p %.4g -> %.4g, Eq. 6 %.4g -> %.4g (%s); held-out plate %.3g m: "
                "RMSE ln p %.4g -> %.4g\n", r.effect.c_str(), r.extension.c_str(), r.rmse_lnp_before, r.rmse_lnp_after,
                r.eq6_before, r.eq6_after, jobs.c_str(), r.heldout_diameter_m, r.heldout_before, r.heldout_after);
  }
  if (!gain.evaluated && !gain.reason.empty()) std::printf("gain: %s\n", gain.reason.c_str());
  for (const auto& n : gain.notes) std::printf("note: %s\n", n.c_str());
}

}  // namespace

void register_diagnose(CLI::App& app) {
  auto a = std::make_shared<DiagnoseArgs>();
  auto* cmd = app.add_subcommand("diagnose", "Name the effects in measured data, compare with the database, "
                                             "run extended models and report the gain");
  cmd->add_option("measured", a->files, "Measured curve CSV files (one soil)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--db", a->db, "SQLite soil-response database (simulated soils)");
  cmd->add_option("--extend", a->extend, "Run the extended simulations: none | local | submit")
      ->check(CLI::IsMember({"none", "local", "submit"}));
  cmd->add_option("--scheduler", a->scheduler, "Scheduler client address for --extend submit");
  cmd->add_option("--threads", a->threads, "Threads per local extension run")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", a->json, "JSON output (schema in docs/diagnosis.md)");
  cmd->add_option("--report", a->report, "Also write a Markdown report to this file");
  cmd->callback([a] {
    const auto runs = make_run_service(a->extend, a->scheduler, a->threads);
    auto res = analysis::diagnose({a->files, a->db, a->extend}, runs.get());
    if (!res) throw ExitCode{fail(res.error().message, res.error().code)};
    if (!a->report.empty()) {
      std::ofstream out(a->report);
      if (!out) throw ExitCode{fail("--report " + a->report + ": cannot write")};
      out << analysis::diagnosis_markdown(*res, a->files);
    }
    if (a->json) std::printf("%s\n", analysis::diagnosis_json(*res, a->files).dump(2).c_str());
    else print_text(res->diagnosis, res->sim, res->gain);
  });
}

}  // namespace soilsweep::cli
