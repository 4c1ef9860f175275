#pragma once
// Rendering of stored results for `query`, `export` and the summary of `sweep` (k in kN/m^(n+2)).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "service_common.hpp"
#include "soilsweep/analysis/json.hpp"
#include "soilsweep/db/results.hpp"

namespace soilsweep::cli::service {

inline constexpr double kPerKilo = 1e-3;  // N/m^(n+2) -> kN/m^(n+2)

// One stored result as a JSON object (numbers unrounded; `query --json` prints one per line, `export`
// adds the curve).
inline analysis::Json result_json(const db::ResultView& v) {
  auto num = [](double x) { return analysis::json_number(x); };
  return {{"job", v.job_key},
          {"static_friction", num(v.static_friction)},
          {"pull_off_force_n", num(v.pull_off_force_n)},
          {"precompression_m", num(v.precompression_m)},
          {"diameter_m", num(v.diameter_m)},
          {"seed", v.seed},
          {"k_kN_per_m_n2", num(v.k_si * kPerKilo)},
          {"k_ci95_lo_kN_per_m_n2", num(v.k_lo_si * kPerKilo)},
          {"k_ci95_hi_kN_per_m_n2", num(v.k_hi_si * kPerKilo)},
          {"n", num(v.n)},
          {"n_ci95_lo", num(v.n_lo)},
          {"n_ci95_hi", num(v.n_hi)},
          {"porosity", num(v.porosity)},
          {"r2", num(v.r2)},
          {"rmse_pa", num(v.rmse_pa)},
          {"fit_ok", v.fit_ok},
          {"spheres", v.spheres},
          {"steps", v.steps},
          {"wall_s", num(v.wall_s)},
          {"engine_version", v.engine_version}};
}

// A number of the CSV outputs: the shortest %g text (at least 6 digits) that reads back as `v`;
// `missing` when not finite (the results CSV leaves the field empty, the curves CSV writes null).
inline std::string csv_num(double v, const char* missing = "") {
  if (!std::isfinite(v)) return missing;
  char s[40];
  for (int p = 6; p < 17; ++p) {
    std::snprintf(s, sizeof s, "%.*g", p, v);
    if (std::strtod(s, nullptr) == v) return s;
  }
  std::snprintf(s, sizeof s, "%.17g", v);
  return s;
}

inline const char* result_csv_header() {
  return "job,static_friction,pull_off_force_n,precompression_m,diameter_m,seed,k_kN_per_m_n2,"
         "k_ci95_lo_kN_per_m_n2,k_ci95_hi_kN_per_m_n2,n,n_ci95_lo,n_ci95_hi,porosity,r2,rmse_pa,fit_ok,spheres,"
         "steps,wall_s,engine_version";
}

inline std::string result_csv(const db::ResultView& v) {
  auto num = [](double x) { return csv_num(x); };
  return v.job_key + "," + num(v.static_friction) + "," + num(v.pull_off_force_n) + "," + num(v.precompression_m) +
         "," + num(v.diameter_m) + "," + std::to_string(v.seed) + "," + num(v.k_si * kPerKilo) + "," +
         num(v.k_lo_si * kPerKilo) + "," + num(v.k_hi_si * kPerKilo) + "," + num(v.n) + "," + num(v.n_lo) + "," +
         num(v.n_hi) + "," + num(v.porosity) + "," + num(v.r2) + "," + num(v.rmse_pa) + "," + (v.fit_ok ? "1" : "0") +
         "," + std::to_string(v.spheres) + "," + std::to_string(v.steps) + "," + num(v.wall_s) + "," +
         v.engine_version;
}

inline const char* result_table_header() {
  return "job           friction  pull-off N  precomp m  diameter m  k kN/m^(n+2)       n  porosity      R2";
}

inline std::string result_table_row(const db::ResultView& v) {
  char b[256];
  std::snprintf(b, sizeof b, "%-12s  %8.3g  %10.4g  %9.4g  %10.4g  %12.5g  %6.3f  %8.4f  %6.4f", v.job_key.substr(0, 12).c_str(),
                v.static_friction, v.pull_off_force_n, v.precompression_m, v.diameter_m, v.k_si * kPerKilo, v.n,
                v.porosity, v.r2);
  return b;
}

}  // namespace soilsweep::cli::service
