#pragma once
// Reader of measured-curve CSV files (format: shared/data/README.md): '#' provenance comments,
// a header naming every column with its unit, points in recording order. Converts to SI.
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace soilsweep::fitting {

// One recorded trial: a plate pushed once into the soil.
struct Trial {
  std::string name;           // value of the `trial` column ("" when absent)
  double plate_diameter_m = 0;  // 0 when the file has no plate_diameter_m column
  std::vector<double> sinkage_m;
  std::vector<double> pressure_pa;
  std::vector<long> line;     // 1-based line of each point in the file
};

struct MeasuredData {
  std::string source;                 // file name as given
  std::vector<std::string> comments;  // provenance lines, without the leading '#'
  std::vector<Trial> trials;          // in order of first appearance
  // Distinct plate diameters, ascending.
  std::vector<double> plate_diameters() const;
  // Trials of one plate (diameters equal within 1e-9 m).
  std::vector<const Trial*> trials_of(double diameter_m) const;
};

// A malformed file: `line` (1-based, 0 = whole file) and what was expected.
struct MeasuredCsvError : std::runtime_error {
  long line;
  MeasuredCsvError(const std::string& source, long line_no, const std::string& what);
};

// Columns accepted (units by suffix): sinkage_mm | sinkage_m; pressure_kPa | pressure_Pa;
// force_N (needs plate_diameter_m; pressure = force / (pi d^2 / 4)); plate_diameter_m; trial;
// point. Pressure wins over force when both are present. Any other column is an error naming it.
MeasuredData read_measured_csv(const std::string& path);
MeasuredData parse_measured_csv(std::istream& in, const std::string& source);

}  // namespace soilsweep::fitting
