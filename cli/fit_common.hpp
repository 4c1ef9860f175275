#pragma once
// Shared by the fitting commands (fit, match, plot): a small JSON writer, reading a measured
// curve file with one-line errors, and the unit conversions of the printed output.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common.hpp"
#include "soilsweep/fitting/measured_csv.hpp"
#include "soilsweep/fitting/model_fit.hpp"
#include "soilsweep/fitting/preprocess.hpp"

namespace soilsweep::cli::fitcmd {

inline constexpr double kKilo = 1e-3;  // N -> kN, Pa -> kPa

// Minimal JSON text builder: values are appended in order; the caller keeps the structure.
class Json {
 public:
  Json& begin_object() { sep(); s_ += '{'; first_ = true; return *this; }
  Json& end_object() { s_ += '}'; first_ = false; return *this; }
  Json& begin_object_key(const char* k) { key(k); s_ += '{'; first_ = true; return *this; }
  Json& begin_array(const char* k) { key(k); s_ += '['; first_ = true; return *this; }
  Json& begin_array() { sep(); s_ += '['; first_ = true; return *this; }
  Json& end_array() { s_ += ']'; first_ = false; return *this; }
  Json& key(const char* k) { sep(); s_ += quote(k) + ": "; first_ = true; return *this; }
  Json& num(const char* k, double v) { key(k); return raw(number(v)); }
  Json& num(double v) { sep(); return raw(number(v)); }
  Json& integer(const char* k, long long v) { key(k); return raw(std::to_string(v)); }
  Json& boolean(const char* k, bool v) { key(k); return raw(v ? "true" : "false"); }
  Json& str(const char* k, const std::string& v) { key(k); return raw(quote(v)); }
  Json& pair(const char* k, double a, double b) {
    key(k);
    return raw("[" + number(a) + ", " + number(b) + "]");
  }
  const std::string& text() const { return s_; }

  static std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
  }
  static std::string quote(const std::string& v) { return json_quote(v); }

 private:
  void sep() {
    if (!first_) s_ += ", ";
    first_ = false;
  }
  Json& raw(const std::string& v) {
    s_ += v;
    first_ = false;
    return *this;
  }
  std::string s_;
  bool first_ = true;
};

// Reads CURVE.csv; a malformed file ends the command with one line naming file:line and what
// was expected.
inline fitting::MeasuredData read_curve_file(const std::string& path) {
  try {
    return fitting::read_measured_csv(path);
  } catch (const fitting::MeasuredCsvError& e) {
    throw ExitCode{fail(e.what())};
  }
}

// Cluster ids for a plate's pooled points when it has enough trials (see preprocess.hpp).
inline std::vector<int> clusters_of(const fitting::PlateData& p) {
  if (static_cast<int>(p.pooled.trials) >= fitting::kMinTrialsForClusterIntervals) return p.pooled.trial;
  return {};
}

}  // namespace soilsweep::cli::fitcmd
