// Measured-curve CSV reader: units from column names, line-numbered errors.
#include "soilsweep/fitting/measured_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>

namespace soilsweep::fitting {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Splits one CSV line; double quotes protect commas ("" inside quotes is a literal quote).
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool q = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"') {
      if (q && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else {
        q = !q;
      }
    } else if (c == ',' && !q) {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

enum class Col { trial, point, diameter, sinkage, pressure, force };
struct ColSpec {
  Col col;
  double to_si;
};
const std::map<std::string, ColSpec>& known_columns() {
  static const std::map<std::string, ColSpec> m{
      {"trial", {Col::trial, 1}},          {"point", {Col::point, 1}},
      {"plate_diameter_m", {Col::diameter, 1}}, {"sinkage_mm", {Col::sinkage, 1e-3}},
      {"sinkage_m", {Col::sinkage, 1}},    {"pressure_kPa", {Col::pressure, 1e3}},
      {"pressure_Pa", {Col::pressure, 1}}, {"force_N", {Col::force, 1}}};
  return m;
}

}  // namespace

namespace {
std::string located(const std::string& source, long line_no, const std::string& what) {
  std::string s = source;
  if (line_no > 0) {
    s.append(":");
    s.append(std::to_string(line_no));
  }
  s.append(": ");
  s.append(what);
  return s;
}
}  // namespace

MeasuredCsvError::MeasuredCsvError(const std::string& source, long line_no, const std::string& what)
    : std::runtime_error(located(source, line_no, what)), line(line_no) {}

std::vector<double> MeasuredData::plate_diameters() const {
  std::vector<double> d;
  for (const auto& t : trials)
    if (std::none_of(d.begin(), d.end(), [&](double x) { return std::abs(x - t.plate_diameter_m) < 1e-9; }))
      d.push_back(t.plate_diameter_m);
  std::sort(d.begin(), d.end());
  return d;
}

std::vector<const Trial*> MeasuredData::trials_of(double diameter_m) const {
  std::vector<const Trial*> out;
  for (const auto& t : trials)
    if (std::abs(t.plate_diameter_m - diameter_m) < 1e-9) out.push_back(&t);
  return out;
}

MeasuredData read_measured_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw MeasuredCsvError(path, 0, "cannot open file");
  return parse_measured_csv(in, path);
}

MeasuredData parse_measured_csv(std::istream& in, const std::string& source) {
  MeasuredData data;
  data.source = source;
  std::string line;
  long no = 0;
  std::vector<ColSpec> cols;
  std::vector<std::string> names;
  bool have_header = false;
  int i_sink = -1, i_press = -1, i_force = -1, i_diam = -1, i_trial = -1;
  std::map<std::pair<std::string, double>, size_t> index;  // (trial, diameter) -> trial
  while (std::getline(in, line)) {
    ++no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      data.comments.push_back(trim(t.substr(1)));
      continue;
    }
    const auto f = split(t);
    if (!have_header) {
      for (size_t c = 0; c < f.size(); ++c) {
        const auto it = known_columns().find(f[c]);
        if (it == known_columns().end())
          throw MeasuredCsvError(source, no, "unknown column '" + f[c] +
                                                 "' (expected trial, point, plate_diameter_m, sinkage_mm|sinkage_m, "
                                                 "pressure_kPa|pressure_Pa, force_N)");
        if (std::find(names.begin(), names.end(), f[c]) != names.end())
          throw MeasuredCsvError(source, no, "duplicate column '" + f[c] + "'");
        const int ci = static_cast<int>(c);
        int* slot = nullptr;
        switch (it->second.col) {
          case Col::sinkage: slot = &i_sink; break;
          case Col::pressure: slot = &i_press; break;
          case Col::force: slot = &i_force; break;
          case Col::diameter: slot = &i_diam; break;
          case Col::trial: slot = &i_trial; break;
          case Col::point: break;
        }
        if (slot && *slot >= 0)
          throw MeasuredCsvError(source, no, "column '" + f[c] + "' repeats a quantity given by '" +
                                                 names[static_cast<size_t>(*slot)] + "'");
        if (slot) *slot = ci;
        cols.push_back(it->second);
        names.push_back(f[c]);
      }
      if (i_sink < 0) throw MeasuredCsvError(source, no, "missing column sinkage_mm or sinkage_m");
      if (i_press < 0 && i_force < 0)
        throw MeasuredCsvError(source, no, "missing column pressure_kPa, pressure_Pa or force_N");
      if (i_press < 0 && i_diam < 0)
        throw MeasuredCsvError(source, no, "column force_N needs plate_diameter_m to give pressure");
      have_header = true;
      continue;
    }
    if (f.size() != cols.size())
      throw MeasuredCsvError(source, no, "expected " + std::to_string(cols.size()) + " fields, found " +
                                             std::to_string(f.size()));
    auto number = [&](int c) {
      double v = 0;
      if (!parse_double(f[static_cast<size_t>(c)], v))
        throw MeasuredCsvError(source, no, "field '" + names[static_cast<size_t>(c)] +
                                               "': expected a number, found '" + f[static_cast<size_t>(c)] + "'");
      return v * cols[static_cast<size_t>(c)].to_si;
    };
    const double d = i_diam >= 0 ? number(i_diam) : 0.0;
    if (i_diam >= 0 && !(d > 0))
      throw MeasuredCsvError(source, no, "field 'plate_diameter_m': expected a positive diameter");
    const double z = number(i_sink);
    double p = 0;
    if (i_press >= 0) {
      p = number(i_press);
    } else {
      p = number(i_force) / (std::numbers::pi * d * d / 4.0);
    }
    const std::string name = i_trial >= 0 ? f[static_cast<size_t>(i_trial)] : "";
    const auto key = std::make_pair(name, d);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, data.trials.size()).first;
      data.trials.push_back(Trial{name, d, {}, {}, {}});
    }
    Trial& tr = data.trials[it->second];
    tr.sinkage_m.push_back(z);
    tr.pressure_pa.push_back(p);
    tr.line.push_back(no);
  }
  if (!have_header) throw MeasuredCsvError(source, no, "no header line (expected column names)");
  if (data.trials.empty()) throw MeasuredCsvError(source, no, "no data rows after the header");
  return data;
}

}  // namespace soilsweep::fitting
