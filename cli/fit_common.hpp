#pragma once
// Shared by the fitting commands (fit, match, plot): reading a measured curve file with one-line
// errors, the --zero rule and the unit conversion of the printed output.
#include <string>

#include "common.hpp"
#include "soilsweep/fitting/measured_csv.hpp"
#include "soilsweep/fitting/preprocess.hpp"

namespace soilsweep::cli::fitcmd {

inline constexpr double kKilo = 1e-3;  // N -> kN, Pa -> kPa

// Reads CURVE.csv; a malformed file ends the command with one line naming file:line and what
// was expected.
inline fitting::MeasuredData read_curve_file(const std::string& path) {
  try {
    return fitting::read_measured_csv(path);
  } catch (const fitting::MeasuredCsvError& e) {
    throw ExitCode{fail(e.what())};
  }
}

// --zero estimate|paper|file.
inline fitting::ZeroRule zero_rule_of(const std::string& s) {
  return s == "paper" ? fitting::ZeroRule::paper : s == "file" ? fitting::ZeroRule::file : fitting::ZeroRule::estimate;
}

}  // namespace soilsweep::cli::fitcmd
