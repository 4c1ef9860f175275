#pragma once
// Typed reads and writes of results and their raw curves.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "soilsweep/db/database.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::db {

// Inserts the result row and its curve (call inside the caller's transaction, with the job update).
// The trace is stored once, as the curve rows; the result blob holds everything else.
void insert_result(Database& db, std::int64_t job_id, std::uint64_t lease_token,
                   std::string_view worker_id, const v1::JobResult& r, double now);

// Token of the attempt whose result is stored, or nullopt when the job has no result.
std::optional<std::uint64_t> stored_result_token(Database& db, std::int64_t job_id);

// As received (the trace read back from the curve rows); with_trace = false leaves the trace empty
// and does not read the curve rows (fit, porosity and counts only).
std::optional<v1::JobResult> stored_result(Database& db, std::int64_t job_id, bool with_trace = true);

// One result joined with its job: what `query` and `export` show. SI units.
struct ResultView {
  std::int64_t job_id = 0;
  std::string job_key;
  double static_friction = 0, pull_off_force_n = 0, precompression_m = 0, diameter_m = 0;
  std::uint64_t seed = 0;
  bool fit_ok = false;
  std::string fit_message;
  double k_si = 0, k_lo_si = 0, k_hi_si = 0, n = 0, n_lo = 0, n_hi = 0;  // NaN when the fit failed
  double r2 = 0, rmse_pa = 0;
  double porosity = 0;
  std::int64_t spheres = 0, steps = 0;
  double wall_s = 0;
  std::string engine_version;
  std::string worker_id;
  double stored_at = 0;
};

// Filters of `soilsweep query`; unset bounds do not filter. k in SI (N/m^(n+2)).
struct ResultFilter {
  std::optional<double> n_min, n_max, k_min_si, k_max_si, porosity_min, porosity_max;
  std::optional<double> friction, pull_off_force_n, precompression_m, diameter_m;  // exact (1e-9 rel)
  std::string sweep;  // only jobs of this sweep (empty = all)
};

std::vector<ResultView> query_results(Database& db, const ResultFilter& f = {});

// The stored trace of a job in the wire form (one trace type from the worker to the database: the
// engine's dem::TraceSample becomes a v1::TracePoint once, in worker::make_job_result).
std::vector<v1::TracePoint> curve(Database& db, std::int64_t job_id);

}  // namespace soilsweep::db
