#pragma once
// Rendering of stored results for `query`, `export` and the summary of `sweep` (k in kN/m^(n+2)).
#include <string>

#include "service_common.hpp"
#include "soilsweep/db/results.hpp"

namespace soilsweep::cli::service {

inline constexpr double kPerKilo = 1e-3;  // N/m^(n+2) -> kN/m^(n+2)

inline std::string result_json(const db::ResultView& v) {
  std::string o = "{\"job\": " + json_str(v.job_key);
  auto num = [&](const char* k, double x) { o += std::string(", \"") + k + "\": " + json_num(x); };
  num("static_friction", v.static_friction);
  num("pull_off_force_n", v.pull_off_force_n);
  num("precompression_m", v.precompression_m);
  num("diameter_m", v.diameter_m);
  o += ", \"seed\": " + std::to_string(v.seed);
  num("k_kN_per_m_n2", v.k_si * kPerKilo);
  num("k_ci95_lo_kN_per_m_n2", v.k_lo_si * kPerKilo);
  num("k_ci95_hi_kN_per_m_n2", v.k_hi_si * kPerKilo);
  num("n", v.n);
  num("n_ci95_lo", v.n_lo);
  num("n_ci95_hi", v.n_hi);
  num("porosity", v.porosity);
  num("r2", v.r2);
  num("rmse_pa", v.rmse_pa);
  o += std::string(", \"fit_ok\": ") + (v.fit_ok ? "true" : "false");
  o += ", \"spheres\": " + std::to_string(v.spheres) + ", \"steps\": " + std::to_string(v.steps);
  num("wall_s", v.wall_s);
  o += ", \"engine_version\": " + json_str(v.engine_version) + "}";
  return o;
}

inline const char* result_csv_header() {
  return "job,static_friction,pull_off_force_n,precompression_m,diameter_m,seed,k_kN_per_m_n2,"
         "k_ci95_lo_kN_per_m_n2,k_ci95_hi_kN_per_m_n2,n,n_ci95_lo,n_ci95_hi,porosity,r2,rmse_pa,fit_ok,spheres,"
         "steps,wall_s,engine_version";
}

inline std::string result_csv(const db::ResultView& v) {
  auto num = [](double x) { return std::isfinite(x) ? json_num(x) : std::string(); };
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
