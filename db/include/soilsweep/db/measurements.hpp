#pragma once
// Typed reads and writes of imported measured curves with their provenance.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "soilsweep/db/database.hpp"

namespace soilsweep::db {

struct MeasuredPoint {
  double sinkage_m = 0;
  double pressure_pa = 0;
  std::optional<double> force_n;
};

struct Measurement {
  std::int64_t id = 0;
  std::string name;
  std::string source_path;
  std::string provenance;  // the '#' comment lines of the source file
  std::string trial;
  std::optional<double> plate_diameter_m;
  double imported_at = 0;
  std::vector<MeasuredPoint> points;  // recording order
};

// Inserts the measurement and its points in one transaction; returns its id.
std::int64_t insert_measurement(Database& db, const Measurement& m);
std::vector<Measurement> list_measurements(Database& db, bool with_points = false);
std::optional<Measurement> find_measurement(Database& db, std::int64_t id);

}  // namespace soilsweep::db
