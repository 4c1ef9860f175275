// The number policy of the JSON outputs (json.hpp).
#include "soilsweep/analysis/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace soilsweep::analysis {

Json json_number(double v, int digits) {
  if (!std::isfinite(v)) return nullptr;
  if (digits <= 0) return v;
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return std::strtod(b, nullptr);
}

Json json_numbers(const std::vector<double>& v, int digits) {
  Json a = Json::array();
  for (double x : v) a.push_back(json_number(x, digits));
  return a;
}

}  // namespace soilsweep::analysis
