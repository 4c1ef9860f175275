// soilsweep sweep expand FILE [--show N] [--keys]: the job count and the first jobs of a sweep.
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/expand.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::cli {

CLI::App& sweep_command(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App* a) { return a->get_name() == "sweep"; })) return *sub;
  return *app.add_subcommand("sweep", "Sweeps: expand a sweep file into jobs, or run one locally");
}

namespace {
struct ExpandArgs {
  std::string file;
  int show = 5;
  bool keys = false;
};
}  // namespace

void register_sweep_expand(CLI::App& app) {
  auto args = std::make_shared<ExpandArgs>();
  auto* cmd = sweep_command(app).add_subcommand("expand", "Expand a SweepSpec: print the job count and the first jobs");
  cmd->add_option("file", args->file, "SweepSpec file (text format or .json)")->required();
  cmd->add_option("--show", args->show, "How many jobs to list (default 5; -1 = all)");
  cmd->add_flag("--keys", args->keys, "Print the full job keys");
  cmd->callback([args] {
    try {
      v1::SweepSpec sweep;
      auto jobs = scheduler::expand_sweep_file(args->file, dem::engine_version(), &sweep);
      std::printf("sweep '%s': %zu jobs", sweep.name().c_str(), jobs.size());
      if (sweep.axes_size() > 0) {
        std::printf(" (");
        for (int a = 0; a < sweep.axes_size(); ++a)
          std::printf("%s%d %s", a ? " x " : "", sweep.axes(a).values_size(), sweep.axes(a).path().c_str());
        if (sweep.seeds_size() > 0) std::printf(" x %d seeds", sweep.seeds_size());
        std::printf(")");
      }
      std::printf("\n");
      const size_t n = args->show < 0 ? jobs.size() : std::min(jobs.size(), static_cast<size_t>(args->show));
      for (size_t i = 0; i < n; ++i) {
        const auto& j = jobs[i];
        std::printf("  job %4zu  %s ", i, args->keys ? j.job_key().c_str() : j.job_key().substr(0, 12).c_str());
        for (int a = 0; a < sweep.axes_size(); ++a)
          std::printf(" %s=%s", sweep.axes(a).path().c_str(), j.axis_values(a).c_str());
        std::printf("  seed=%llu\n", static_cast<unsigned long long>(j.spec().numerics().seed()));
      }
      if (n < jobs.size()) std::printf("  ... %zu more\n", jobs.size() - n);
    } catch (const spec::SpecError& e) {
      throw ExitCode{fail(e.what())};
    }
  });
}

}  // namespace soilsweep::cli
