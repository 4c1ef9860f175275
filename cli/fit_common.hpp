#pragma once
// Shared by the fitting commands (fit, match, plot): a small JSON writer, reading a measured
// curve file with one-line errors, and the unit conversions of the printed output.
#include <algorithm>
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

// --zero estimate|paper|file.
inline fitting::ZeroRule zero_rule_of(const std::string& s) {
  return s == "paper" ? fitting::ZeroRule::paper : s == "file" ? fitting::ZeroRule::file : fitting::ZeroRule::estimate;
}

// The contact corrections of a plate's trials: how many by each rule and the z0 range (m).
struct ContactSummary {
  int trials = 0, bracket = 0, seating = 0, file_zero = 0;
  double mean_m = 0, min_m = 0, max_m = 0;
};
inline ContactSummary contact_summary(const fitting::PlateData& p) {
  ContactSummary s;
  for (const auto& t : p.trials) {
    if (!t.touched) continue;
    const double z0 = t.contact.z0_m;
    s.min_m = s.trials ? std::min(s.min_m, z0) : z0;
    s.max_m = s.trials ? std::max(s.max_m, z0) : z0;
    s.mean_m += z0;
    ++s.trials;
    s.bracket += t.contact.how == "bracket";
    s.seating += t.contact.how == "seating offset";
    s.file_zero += t.contact.how == "file zero";
  }
  if (s.trials) s.mean_m /= s.trials;
  return s;
}

// "contact_correction_mm": {"mean", "min", "max", "bracket", "seating_offset", "file_zero"}: the
// sinkage subtracted from the file's to put z = 0 at contact, over the plate's trials.
inline void contact_json(Json& j, const fitting::PlateData& p) {
  const ContactSummary s = contact_summary(p);
  j.begin_object_key("contact_correction_mm").num("mean", s.mean_m * 1e3).num("min", s.min_m * 1e3);
  j.num("max", s.max_m * 1e3).integer("bracket", s.bracket).integer("seating_offset", s.seating);
  j.integer("file_zero", s.file_zero).end_object();
}

inline void print_contact(const fitting::PlateData& p) {
  const ContactSummary s = contact_summary(p);
  std::printf("  contact correction %.3g mm (%.3g to %.3g over %d trial(s): %d estimated before the first loaded "
              "sample, %d seating offset, %d file zero)\n",
              s.mean_m * 1e3, s.min_m * 1e3, s.max_m * 1e3, s.trials, s.bracket, s.seating, s.file_zero);
}

}  // namespace soilsweep::cli::fitcmd
