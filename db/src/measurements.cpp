#include "soilsweep/db/measurements.hpp"

namespace soilsweep::db {
namespace {

Measurement read_header(const Statement& st) {
  Measurement m;
  m.id = st.i64(0);
  m.name = st.text(1);
  m.source_path = st.text(2);
  m.provenance = st.text(3);
  m.trial = st.text(4);
  m.plate_diameter_m = st.opt_f64(5);
  m.imported_at = st.f64(6);
  return m;
}

void load_points(Database& db, Measurement& m) {
  Statement st(db,
               "SELECT sinkage_m, pressure_pa, force_n FROM measurement_points WHERE measurement_id = ? "
               "ORDER BY idx");
  st.bind(1, m.id);
  while (st.step()) m.points.push_back({st.f64(0), st.f64(1), st.opt_f64(2)});
}

constexpr const char* kHeader =
    "SELECT id, name, source_path, provenance, trial, plate_diameter_m, imported_at FROM measurements";

}  // namespace

std::int64_t insert_measurement(Database& db, const Measurement& m) {
  Transaction tx(db);
  Statement st(db,
               "INSERT INTO measurements (name, source_path, provenance, trial, plate_diameter_m, imported_at) "
               "VALUES (?, ?, ?, ?, ?, ?)");
  st.bind(1, m.name).bind(2, m.source_path).bind(3, m.provenance).bind(4, m.trial);
  st.bind(5, m.plate_diameter_m).bind(6, m.imported_at != 0 ? m.imported_at : now_unix_s()).run();
  const std::int64_t id = db.last_insert_rowid();
  Statement pt(db,
               "INSERT INTO measurement_points (measurement_id, idx, sinkage_m, pressure_pa, force_n) "
               "VALUES (?, ?, ?, ?, ?)");
  for (size_t i = 0; i < m.points.size(); ++i) {
    pt.reset();
    pt.bind(1, id).bind(2, static_cast<std::int64_t>(i)).bind(3, m.points[i].sinkage_m);
    pt.bind(4, m.points[i].pressure_pa).bind(5, m.points[i].force_n).run();
  }
  tx.commit();
  return id;
}

std::vector<Measurement> list_measurements(Database& db, bool with_points) {
  ReadTransaction rt(db);
  Statement st(db, std::string(kHeader) + " ORDER BY id");
  std::vector<Measurement> out;
  while (st.step()) out.push_back(read_header(st));
  if (with_points) {
    for (auto& m : out) load_points(db, m);
  }
  return out;
}

std::optional<Measurement> find_measurement(Database& db, std::int64_t id) {
  ReadTransaction rt(db);
  Statement st(db, std::string(kHeader) + " WHERE id = ?");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  Measurement m = read_header(st);
  load_points(db, m);
  return m;
}

}  // namespace soilsweep::db
