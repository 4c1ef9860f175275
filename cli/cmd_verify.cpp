// soilsweep verify [--threads N] [--case K] [--precision double|mixed]
// Runs the DEM engine's canonical verification cases and prints measured value, analytic value,
// relative error and tolerance for each; exits non-zero when any check fails.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/dem/verify.hpp"

namespace soilsweep::cli {
namespace {

struct VerifyArgs {
  int threads = 1;
  int only = 0;
  std::string precision = "double";
};

std::vector<dem::Check> run_cases(const VerifyArgs& a) {
  dem::Precision p = dem::Precision::Double;
  dem::parse_precision(a.precision, p);  // CLI11 has checked the word
  switch (a.only) {
    case 1: return dem::verify_sphere_sphere_impact(p);
    case 2: return dem::verify_sphere_wall_impact(p);
    case 3: return dem::verify_eepa_loop(p);
    case 4: return dem::verify_inclined_clump(p);
    case 5: return dem::verify_rolling_friction(p);
    case 6: return dem::verify_energy_conservation(a.threads, p);
    case 7: return dem::verify_clump_mass_properties();
    case 8: return dem::verify_bed_at_rest(a.threads, p);
    default: return dem::verify_all(a.threads, p);
  }
}

}  // namespace

void register_verify(CLI::App& app) {
  auto a = std::make_shared<VerifyArgs>();
  auto* cmd = app.add_subcommand("verify", "Run the DEM engine's verification cases against analytic values");
  cmd->add_option("--threads", a->threads, "OpenMP threads for the multi-particle cases")->check(CLI::Range(1, 1024));
  cmd->add_option("--case", a->only, "Run only case K (1..8)")->check(CLI::Range(1, 8));
  cmd->add_option("--precision", a->precision, "Engine storage precision (numerics.precision): double or mixed")
      ->check(CLI::IsMember({"double", "mixed"}));
  cmd->callback([a] {
    const auto checks = run_cases(*a);
    if (a->precision == "mixed") std::printf("precision: mixed (the contact history stored in float)\n");
    int failed = 0;
    std::string last;
    for (const auto& c : checks) {
      if (c.case_name != last) {
        std::printf("\n%s\n", c.case_name.c_str());
        last = c.case_name;
      }
      std::printf("  %-4s %-58s measured %-13.6g analytic %-13.6g rel.err %-10.3g tol %-8.3g %s\n",
                  c.pass ? "ok" : "FAIL", c.quantity.c_str(), c.measured, c.analytic, c.rel_error, c.tolerance,
                  c.note.c_str());
      if (!c.pass) ++failed;
    }
    std::printf("\n%zu checks, %d failed\n", checks.size(), failed);
    if (failed) throw ExitCode{1};
  });
}

}  // namespace soilsweep::cli
