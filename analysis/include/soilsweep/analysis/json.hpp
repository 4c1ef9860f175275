#pragma once
// The one JSON writer of soilsweep's --json outputs (diagnose, fit, match, query, status, submit,
// export --format json): nlohmann-json, with keys in insertion order, and one number policy.
// Multi-line documents print dump(2), one-object-per-line outputs dump().
#include <nlohmann/json.hpp>

#include <vector>

namespace soilsweep::analysis {

using Json = nlohmann::ordered_json;

// Significant digits of the numbers of each output (the values users get; the text of a number is
// the shortest that reads back as that value).
inline constexpr int kDiagnoseDigits = 6;  // diagnose --json
inline constexpr int kFitDigits = 10;      // fit --json, match --json
inline constexpr int kFullDigits = 0;      // query, status, export: the stored double itself

// `v` as a JSON value: null when not finite, else `v` rounded to `digits` significant digits
// (kFullDigits: unrounded).
Json json_number(double v, int digits = kFullDigits);
// An array of json_number(x, digits), e.g. a [lo, hi] interval.
Json json_numbers(const std::vector<double>& v, int digits = kFullDigits);

}  // namespace soilsweep::analysis
