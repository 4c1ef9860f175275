// `soilsweep diagnose` as one library call (diagnose.hpp): the measured files, the diagnosis of the
// measured data (fitting/diagnose), the database comparison and the extension runs with their gain.
#include "soilsweep/analysis/diagnose.hpp"

#include <filesystem>

#include "soilsweep/fitting/measured_csv.hpp"

namespace soilsweep::analysis {
namespace dg = fitting::diagnose;

Result<std::vector<dg::Trial>> read_trials(const std::vector<std::string>& files) {
  std::vector<dg::Trial> out;
  for (const auto& f : files) {
    fitting::MeasuredData data;
    try {
      data = fitting::read_measured_csv(f);
    } catch (const fitting::MeasuredCsvError& e) {
      return Error{e.what()};
    }
    if (data.trials.empty()) return Error{f + ": no data rows"};
    const std::string base = std::filesystem::path(f).filename().string();
    for (const auto& t : data.trials) {
      if (!(t.plate_diameter_m > 0))
        return Error{f + ": column plate_diameter_m (> 0) is required by diagnose (plate size effects and "
                         "pressures need it)"};
      out.push_back({base + ":" + (t.name.empty() ? std::string("trial") : t.name), t.plate_diameter_m, t.sinkage_m,
                     t.pressure_pa});
    }
  }
  return out;
}

Result<DiagnoseOutcome> diagnose(const DiagnoseRequest& req, RunService* runs) {
  auto trials = read_trials(req.files);
  if (!trials) return trials.error();
  DiagnoseOutcome out;
  out.diagnosis = dg::diagnose_measured(*trials);
  out.gain.mode = req.extend;
  if (req.db.empty()) {
    out.sim.reason = "not evaluated: no --db given (measured-data half only)";
    if (req.extend != "none")
      return Error{"--extend " + req.extend + " needs --db (the base soils and where results are stored)"};
    out.gain.reason = "not evaluated: no --db given";
    return out;
  }
  if (Status st = compare_with_database(out.diagnosis, req.db, out.sim)) return *st;
  if (req.extend == "none") {
    out.gain.reason = "not run (--extend none)";
  } else {
    if (!runs) return Error{"--extend " + req.extend + ": no way to run simulations was given"};
    if (Status st = run_extensions(out.diagnosis, req.db, *runs, out.sim, out.gain)) return *st;
  }
  return out;
}

}  // namespace soilsweep::analysis
