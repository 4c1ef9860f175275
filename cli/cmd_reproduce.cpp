// soilsweep reproduce --db FILE [--sweep NAME] [--out docs/reproduction.md] [--figures docs/reproduction]
//                     [--paper-preset paper] [--zmax 0.1] [--fidelity-db DB] [--paper-job FILE] [--no-figures]
// The paper reproduction document and its figures from one sweep of a soil-response database
// (analysis/reproduce.hpp).
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/analysis/reproduce.hpp"

namespace soilsweep::cli {
void register_reproduce(CLI::App& app) {
  auto a = std::make_shared<analysis::reproduce::Request>();
  auto* cmd = app.add_subcommand("reproduce", "Write the paper reproduction (docs/reproduction.md, figures) from a database");
  cmd->add_option("--db", a->db, "SQLite soil-response database with the sweep's results")->required();
  cmd->add_option("--sweep", a->sweep, "Sweep to reproduce (default: the only sweep in the database)");
  cmd->add_option("--out", a->out, "Markdown document to write")->capture_default_str();
  cmd->add_option("--figures", a->figures, "Folder for the figures (PNG, gnuplot data and scripts)")->capture_default_str();
  cmd->add_option("--paper-preset", a->preset, "Paper-fidelity preset (name or file) for the fidelity table and the cost projection")
      ->capture_default_str();
  cmd->add_option("--zmax", a->zmax, "Deepest sinkage of the Figure 14 match, m (capped at the shallowest fit)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--job-threads", a->job_threads,
                  "Threads each job ran with where its spec says numerics.threads = 0 (the workers' --threads), for the "
                  "per-core rate")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fidelity-db", a->fidelity_db,
                  "Database with the fidelity study (sweeps fidelity-*: sweeps/fidelity/, bench/study/run-fidelity-study.sh)");
  cmd->add_option("--paper-job", a->paper_job,
                  "A paper-fidelity job measured by bench/paper_job --json, for the cost section's measurement and projection");
  cmd->add_flag("--no-figures", a->no_figures, "Write the document without making the figures");
  cmd->callback([a] {
    auto res = analysis::reproduce::reproduce(*a);
    if (!res) throw ExitCode{fail(res.error().message, res.error().code)};
    std::printf("wrote %s: sweep '%s', %zu results, %d claims agree, %d differ%s\n", a->out.c_str(), res->sweep.c_str(),
                res->results, res->agree, res->differ,
                res->figures_made ? "" : (" (" + res->figures_problem + ")").c_str());
    if (res->exit_code != 0) {
      std::fprintf(stderr, "soilsweep: %s\n", res->figures_problem.c_str());
      throw ExitCode{res->exit_code};
    }
  });
}

}  // namespace soilsweep::cli
