#pragma once
// Helpers of the diagnosis tests that read diagnose's JSON and the database it wrote.
#include <google/protobuf/text_format.h>

#include <cstdint>
#include <optional>
#include <regex>
#include <string>

#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::diagnose_test {

// The gain row of one effect in diagnose's JSON ("" when there is none).
inline std::string gain_row(const std::string& json, const std::string& effect) {
  const auto at = json.find("{\"effect\": \"" + effect + "\"");
  if (at == std::string::npos) return "";
  return json.substr(at, json.find('}', at) - at + 1);
}

// The stored spec of the job a gain row names ("job": "N"), or nothing.
inline std::optional<v1::SimSpec> stored_spec(const std::string& db_path, const std::string& row,
                                              std::string* spec_text = nullptr) {
  std::smatch m;
  if (!std::regex_search(row, m, std::regex("\"job\": \"([0-9]+)\""))) return std::nullopt;
  auto d = db::Database::open(db_path);
  const auto job = db::find_job(d, static_cast<std::int64_t>(std::stoll(m[1])));
  if (!job || job->state != db::JobState::Done) return std::nullopt;
  v1::SimSpec s;
  if (!google::protobuf::TextFormat::ParseFromString(job->spec_text, &s)) return std::nullopt;
  if (spec_text) *spec_text = job->spec_text;
  return s;
}

}  // namespace soilsweep::diagnose_test
