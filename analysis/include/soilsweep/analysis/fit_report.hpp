#pragma once
// The report of `soilsweep fit` (docs/fitting.md): a p-z law fitted to each plate of a measured
// curve file (Bernstein, offset, two-segment; Bekker and Reece jointly over the plates; or the AIC/BIC
// comparison of the laws), as the JSON document of --json and as the text. cli/ parses the options,
// reads and prepares the plates, and prints one of the two.
#include <optional>
#include <string>
#include <vector>

#include "soilsweep/analysis/json.hpp"
#include "soilsweep/analysis/result.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/model_fit.hpp"
#include "soilsweep/fitting/preprocess.hpp"

namespace soilsweep::analysis {

struct FitRequest {
  std::string source;             // the curve file, as named in the report
  std::string law = "bernstein";  // bernstein | bekker | reece | offset | two-segment | compare
  std::string zero = "estimate";  // the sinkage-zero rule the plates were prepared with (reported)
  bool pool = false;              // one fit of all trial points instead of fitting each trial
  std::optional<double> c_kpa, gamma_kn_m3;  // Reece: cohesion (kPa) and unit weight (kN/m^3)
  fitting::FitOptions fit;        // depth window, noise model, robust weights
};

struct FitReport {
  Json json;         // the --json document (schema in docs/fitting.md; numbers to 10 digits)
  std::string text;  // the same fits as text
};

// Fits `req.law` to the prepared plates. Errors (a failed Bekker or Reece fit, Reece without c and
// gamma) name the file or option.
Result<FitReport> fit_report(const FitRequest& req, const std::vector<fitting::PlateData>& plates);

}  // namespace soilsweep::analysis
