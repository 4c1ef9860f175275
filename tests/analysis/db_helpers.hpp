#pragma once
// Helpers of the diagnosis tests that read diagnose's JSON (parsed) and the database it wrote.
#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <regex>
#include <string>

#include "../common/json.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::diagnose_test {

using test::Json;

// A finished job of a synthetic database: its result is the curve p(z) on z = 0.5..40 mm (80 points)
// with the Bernstein law through the curve's values at 5 and 40 mm (the detectors use the curve
// itself), stored as the scheduler stores a worker's result.
inline void store_synthetic_result(db::Database& d, const std::string& job_key, const std::function<double(double)>& p) {
  auto job = db::find_job(d, job_key);
  if (!job) throw std::runtime_error("store_synthetic_result: no job " + job_key);
  v1::JobResult r;
  r.set_job_key(job_key);
  for (int k = 1; k <= 80; ++k) {
    auto* t = r.add_trace();
    t->set_sinkage_m(0.0005 * k);
    t->set_pressure_pa(p(0.0005 * k));
  }
  const double n = std::log(p(0.04) / p(0.005)) / std::log(8.0);
  r.mutable_fit()->set_n(n);
  r.mutable_fit()->set_k_si(p(0.04) / std::pow(0.04, n));
  r.mutable_fit()->set_points(80);
  db::Transaction tx(d);
  job->state = db::JobState::Done;
  job->attempts = 1;
  job->lease_token = 1;
  db::write_job(d, *job);
  db::insert_result(d, job->id, 1, "synthetic", r, 2.0);
  tx.commit();
}

// The gain row of one effect in diagnose's JSON document (null when there is none).
inline Json gain_row(const Json& diagnosis, const std::string& effect) {
  if (!diagnosis.is_object() || !diagnosis.contains("gain")) return nullptr;
  for (const auto& r : diagnosis["gain"].value("rows", Json::array()))
    if (r.value("effect", "") == effect) return r;
  return nullptr;
}

// Whether some note of the gain section of diagnose's JSON contains `text`.
inline bool has_note(const Json& diagnosis, const std::string& text) {
  if (!diagnosis.is_object() || !diagnosis.contains("gain")) return false;
  for (const auto& n : diagnosis["gain"].value("notes", Json::array()))
    if (n.is_string() && n.get<std::string>().find(text) != std::string::npos) return true;
  return false;
}

// The notes of the gain section, for messages.
inline std::string notes_of(const Json& diagnosis) {
  return diagnosis.is_object() && diagnosis.contains("gain") ? diagnosis["gain"].value("notes", Json::array()).dump() : "";
}

// Whether a value of a gain row is a number >= 0 (a computed metric, not null).
inline bool non_negative_number(const Json& row, const std::string& key) {
  return row.is_object() && row.contains(key) && row[key].is_number() && row[key].get<double>() >= 0;
}

// The stored spec of the job a gain row names ("job": "N"), or nothing.
inline std::optional<v1::SimSpec> stored_spec(const std::string& db_path, const Json& row,
                                              std::string* spec_text = nullptr) {
  const std::string job_id = row.is_object() ? row.value("job", "") : "";
  if (!std::regex_match(job_id, std::regex("[0-9]+"))) return std::nullopt;
  auto d = db::Database::open(db_path);
  const auto job = db::find_job(d, static_cast<std::int64_t>(std::stoll(job_id)));
  if (!job || job->state != db::JobState::Done) return std::nullopt;
  v1::SimSpec s;
  if (!google::protobuf::TextFormat::ParseFromString(job->spec_text, &s)) return std::nullopt;
  if (spec_text) *spec_text = job->spec_text;
  return s;
}

}  // namespace soilsweep::diagnose_test
