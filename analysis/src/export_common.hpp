#pragma once
// Shared by the export-soil formats (export_soil.cpp, export_liggghts.cpp, export_chrono.cpp).
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "appendf.hpp"

namespace soilsweep::analysis::exportfmt {

// The shortest %g text (at least 6 significant digits) that reads back as `v` ("nan"/"inf" as C prints them).
inline std::string num(double v) {
  char s[40];
  if (!std::isfinite(v)) {
    std::snprintf(s, sizeof s, "%g", v);
    return s;
  }
  for (int p = 6; p < 17; ++p) {
    std::snprintf(s, sizeof s, "%.*g", p, v);
    if (std::strtod(s, nullptr) == v) return s;
  }
  std::snprintf(s, sizeof s, "%.17g", v);
  return s;
}

// A derived value (a product or quotient of spec values) to 12 significant digits: 0.02, not
// 0.020000000000000004.
inline std::string num12(double v) {
  char s[40];
  std::snprintf(s, sizeof s, "%.12g", v);
  return s;
}

using analysis::appendf;  // appendf.hpp

// The value of a spec field that the engine reads with a default for 0 (worker/sim_config.cpp).
inline double or_default(double v, double d) { return v != 0 ? v : d; }

// The coarse-graining scale the engine runs with (0 = 1).
inline double cg_scale(double s) { return s > 0 ? s : 1.0; }

}  // namespace soilsweep::analysis::exportfmt
