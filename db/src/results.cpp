#include "soilsweep/db/results.hpp"

#include <cmath>

namespace soilsweep::db {

void insert_result(Database& db, std::int64_t job_id, std::uint64_t lease_token,
                   std::string_view worker_id, const v1::JobResult& r, double now) {
  const auto& f = r.fit();
  // Whether the fit is usable was decided once, by the fitting stage: it fills the fit (points > 0)
  // only for a fit it accepts (worker/src/dem_job.cpp); db reads that decision.
  const bool ok = f.points() > 0;
  const double nan = NAN;
  auto fit = [&](double v) { return ok ? v : nan; };
  // The trace is stored once, as the curve rows; the blob holds the rest of the result.
  v1::JobResult rest = r;
  rest.clear_trace();
  std::string pb;
  if (!rest.SerializeToString(&pb)) throw Error("insert_result: cannot serialise JobResult");
  Statement st(db,
               "INSERT INTO results (job_id, lease_token, worker_id, fit_ok, fit_message, k_si, k_ci95_lo_si, "
               "k_ci95_hi_si, k_se_si, n, n_ci95_lo, n_ci95_hi, n_se, r2, rmse_pa, fit_points, fit_z_min_m, "
               "fit_z_max_m, porosity, porosity_stderr, porosity_mass_based, spheres, particles, steps, dt_s, "
               "wall_s, sphere_steps_per_s, bed_mass_kg, engine_version, result_pb, stored_at) VALUES "
               "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, job_id).bind(2, static_cast<std::int64_t>(lease_token)).bind(3, worker_id);
  st.bind(4, ok ? 1 : 0);
  if (ok) {
    st.bind_null(5);
  } else {
    st.bind(5, std::string_view("fit failed (no usable contact points)"));
  }
  st.bind(6, fit(f.k_si())).bind(7, fit(f.k_ci95_lo_si())).bind(8, fit(f.k_ci95_hi_si()));
  st.bind(9, fit(f.k_se_si())).bind(10, fit(f.n())).bind(11, fit(f.n_ci95_lo())).bind(12, fit(f.n_ci95_hi()));
  st.bind(13, fit(f.n_se())).bind(14, fit(f.r2())).bind(15, fit(f.rmse_pa())).bind(16, f.points());
  st.bind(17, fit(f.z_min_m())).bind(18, fit(f.z_max_m()));
  st.bind(19, r.porosity()).bind(20, r.porosity_stderr()).bind(21, r.porosity_mass_based());
  st.bind(22, static_cast<std::int64_t>(r.spheres())).bind(23, static_cast<std::int64_t>(r.particles()));
  st.bind(24, static_cast<std::int64_t>(r.steps())).bind(25, r.dt_s()).bind(26, r.timings().wall_s());
  st.bind(27, r.timings().sphere_steps_per_s()).bind(28, r.bed_mass_kg()).bind(29, r.engine_version());
  st.bind_blob(30, pb).bind(31, now);
  st.run();

  Statement pt(db,
               "INSERT INTO curves (job_id, idx, t_s, plate_z_m, force_n, pressure_pa, sinkage_m) "
               "VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (int i = 0; i < r.trace_size(); ++i) {
    const auto& p = r.trace(i);
    pt.reset();
    pt.bind(1, job_id).bind(2, i).bind(3, p.t_s()).bind(4, p.plate_z_m()).bind(5, p.force_n());
    pt.bind(6, p.pressure_pa()).bind(7, p.sinkage_m()).run();
  }
}

std::optional<std::uint64_t> stored_result_token(Database& db, std::int64_t job_id) {
  Statement st(db, "SELECT lease_token FROM results WHERE job_id = ?");
  st.bind(1, job_id);
  if (!st.step()) return std::nullopt;
  return static_cast<std::uint64_t>(st.i64(0));
}

std::optional<v1::JobResult> stored_result(Database& db, std::int64_t job_id, bool with_trace) {
  Statement st(db, "SELECT result_pb FROM results WHERE job_id = ?");
  st.bind(1, job_id);
  if (!st.step()) return std::nullopt;
  v1::JobResult r;
  if (!r.ParseFromString(st.blob(0))) throw Error("stored result of job " + std::to_string(job_id) + " is corrupt");
  // The trace from the curve rows (results stored before schema 1.2 of the blob carried it twice).
  r.clear_trace();
  if (!with_trace) return r;
  for (auto& p : curve(db, job_id)) *r.add_trace() = std::move(p);
  return r;
}

std::vector<ResultView> query_results(Database& db, const ResultFilter& f) {
  std::string sql =
      "SELECT j.id, j.job_key, j.static_friction, j.pull_off_force_n, j.precompression_m, j.diameter_m, "
      "j.seed, r.fit_ok, r.fit_message, r.k_si, r.k_ci95_lo_si, r.k_ci95_hi_si, r.n, r.n_ci95_lo, r.n_ci95_hi, "
      "r.r2, r.rmse_pa, r.porosity, r.spheres, r.steps, r.wall_s, r.engine_version, r.worker_id, r.stored_at "
      "FROM results r JOIN jobs j ON j.id = r.job_id WHERE 1";
  std::vector<double> args;
  auto bound = [&](const std::optional<double>& v, const char* cond) {
    if (v) {
      sql += std::string(" AND ") + cond;
      args.push_back(*v);
    }
  };
  bound(f.n_min, "r.n >= ?");
  bound(f.n_max, "r.n <= ?");
  bound(f.k_min_si, "r.k_si >= ?");
  bound(f.k_max_si, "r.k_si <= ?");
  bound(f.porosity_min, "r.porosity >= ?");
  bound(f.porosity_max, "r.porosity <= ?");
  auto exact = [&](const std::optional<double>& v, const char* col) {
    if (v) {
      // Swept values come from decimal text; compare with a relative tolerance, not bit equality.
      sql += std::string(" AND abs(") + col + " - ?) <= 1e-9 * max(1.0, abs(" + col + "))";
      args.push_back(*v);
    }
  };
  exact(f.friction, "j.static_friction");
  exact(f.pull_off_force_n, "j.pull_off_force_n");
  exact(f.precompression_m, "j.precompression_m");
  exact(f.diameter_m, "j.diameter_m");
  if (!f.sweep.empty()) {
    sql += " AND j.id IN (SELECT sj.job_id FROM sweep_jobs sj JOIN sweeps s ON s.id = sj.sweep_id WHERE s.name = ?)";
  }
  sql += " ORDER BY j.static_friction, j.pull_off_force_n, j.precompression_m, j.diameter_m, j.seed, j.id";
  Statement st(db, sql);
  int i = 1;
  for (double a : args) st.bind(i++, a);
  if (!f.sweep.empty()) st.bind(i++, f.sweep);
  std::vector<ResultView> out;
  while (st.step()) {
    ResultView v;
    v.job_id = st.i64(0);
    v.job_key = st.text(1);
    v.static_friction = st.f64(2);
    v.pull_off_force_n = st.f64(3);
    v.precompression_m = st.f64(4);
    v.diameter_m = st.f64(5);
    v.seed = static_cast<std::uint64_t>(st.i64(6));
    v.fit_ok = st.i64(7) != 0;
    v.fit_message = st.text(8);
    v.k_si = st.f64(9);
    v.k_lo_si = st.f64(10);
    v.k_hi_si = st.f64(11);
    v.n = st.f64(12);
    v.n_lo = st.f64(13);
    v.n_hi = st.f64(14);
    v.r2 = st.f64(15);
    v.rmse_pa = st.f64(16);
    v.porosity = st.f64(17);
    v.spheres = st.i64(18);
    v.steps = st.i64(19);
    v.wall_s = st.f64(20);
    v.engine_version = st.text(21);
    v.worker_id = st.text(22);
    v.stored_at = st.f64(23);
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<v1::TracePoint> curve(Database& db, std::int64_t job_id) {
  Statement st(db,
               "SELECT t_s, plate_z_m, force_n, pressure_pa, sinkage_m FROM curves WHERE job_id = ? ORDER BY idx");
  st.bind(1, job_id);
  std::vector<v1::TracePoint> out;
  while (st.step()) {
    v1::TracePoint& p = out.emplace_back();
    p.set_t_s(st.f64(0));
    p.set_plate_z_m(st.f64(1));
    p.set_force_n(st.f64(2));
    p.set_pressure_pa(st.f64(3));
    p.set_sinkage_m(st.f64(4));
  }
  return out;
}

}  // namespace soilsweep::db
