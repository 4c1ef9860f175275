// soilsweep fit CURVE.csv [--law bernstein|bekker|reece|offset|two-segment|compare] [--zmax Z] [--json]
// Fits a pressure-sinkage law to a measured (or exported simulated) curve file, one fit per plate
// size (Bekker and Reece: one joint fit over the plates). Bernstein, Bekker and Reece fit each
// trial and combine over trials (--pool: one fit of all points); the sinkage zero is estimated
// from the data (--zero paper|file: the paper's rule, the file's zero). The fits and their report
// are analysis::fit_report's; JSON schema: docs/fitting.md.
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "fit_common.hpp"
#include "soilsweep/analysis/fit_report.hpp"

namespace soilsweep::cli {
namespace {

using namespace soilsweep::fitting;

struct FitArgs {
  std::string file;
  std::string law = "bernstein";
  double zmax = 0;
  bool json = false;
  std::string errors = "absolute";
  std::string robust = "none";
  double threshold_kpa = 0.1;
  bool keep_zero = false;
  std::string zero = "estimate";
  bool pool = false;
  std::optional<double> c_kpa, gamma_kn_m3;
};

}  // namespace

void register_fit(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  auto* cmd = app.add_subcommand("fit", "Fit a p-z law (Bernstein, Bekker, Reece, offset, two-segment) to a curve CSV");
  cmd->add_option("curve", a->file, "Curve CSV (format: shared/data/README.md)")->required();
  cmd->add_option("--law", a->law, "bernstein | bekker | reece | offset | two-segment | compare (AIC/BIC)")
      ->check(CLI::IsMember({"bernstein", "bekker", "reece", "offset", "two-segment", "compare"}));
  cmd->add_option("--zmax", a->zmax, "Use sinkage up to this depth, m (0 = all)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", a->json, "JSON output (schema in docs/fitting.md)");
  cmd->add_option("--errors", a->errors, "Noise model: absolute (least squares in Pa) | relative (in log p)")
      ->check(CLI::IsMember({"absolute", "relative"}));
  cmd->add_option("--robust", a->robust, "Robust weights against outliers: none | huber | cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_option("--threshold-kpa", a->threshold_kpa, "Non-zero pressure threshold for first contact, kPa")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--zero", a->zero,
                  "Sinkage zero: estimate (contact from the data, default) | paper (z = 0 at the first sample above "
                  "the threshold, the paper's rule for simulated traces) | file (the file's zero)")
      ->check(CLI::IsMember({"estimate", "paper", "file"}));
  cmd->add_flag("--keep-zero", a->keep_zero, "The file's sinkage zero (already-zeroed curves); same as --zero file");
  cmd->add_flag("--pool", a->pool,
                "Fit all trial points of a plate in one least squares (the earlier rule; cluster-robust intervals) "
                "instead of fitting each trial and combining over trials");
  cmd->add_option("--c-kpa", a->c_kpa, "Reece: soil cohesion c, kPa");
  cmd->add_option("--gamma-kn-m3", a->gamma_kn_m3, "Reece: soil unit weight gamma, kN/m^3");
  cmd->callback([a] {
    const MeasuredData data = fitcmd::read_curve_file(a->file);
    PreprocessOptions pre;
    pre.contact_threshold_pa = a->threshold_kpa * 1e3;
    if (a->keep_zero) a->zero = "file";
    pre.zero = fitcmd::zero_rule_of(a->zero);
    analysis::FitRequest req{a->file, a->law, a->zero, a->pool, a->c_kpa, a->gamma_kn_m3, {}};
    req.fit.z_max_m = a->zmax;
    req.fit.errors = a->errors == "relative" ? ErrorModel::relative : ErrorModel::absolute;
    req.fit.robust = a->robust == "huber" ? Robust::huber : a->robust == "cauchy" ? Robust::cauchy : Robust::none;
    const auto r = analysis::fit_report(req, prepare_plates(data, pre));
    if (!r) throw ExitCode{fail(r.error().message, r.error().code)};
    if (a->json) std::printf("%s\n", r->json.dump(2).c_str());
    else std::printf("%s", r->text.c_str());
  });
}

}  // namespace soilsweep::cli
