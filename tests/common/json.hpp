#pragma once
// The --json outputs of the CLI, parsed (nlohmann-json) for tests that check what they say rather
// than how they are laid out.
#include <nlohmann/json.hpp>

#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace soilsweep::test {

using Json = nlohmann::ordered_json;

// A JSON document; a discarded value (is_discarded()) when `text` is not one.
inline Json parse_json(const std::string& text) { return Json::parse(text, nullptr, false); }

// One JSON value per non-empty line (query --json, status --json); a discarded value for a line
// that is not JSON.
inline std::vector<Json> parse_json_lines(const std::string& text) {
  std::vector<Json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(parse_json(line));
  return out;
}

// Every value of `key` anywhere in `j`, in document order.
inline void collect_values(const Json& j, const std::string& key, std::vector<const Json*>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == key) out.push_back(&it.value());
      collect_values(it.value(), key, out);
    }
  } else if (j.is_array()) {
    for (const auto& v : j) collect_values(v, key, out);
  }
}
inline std::vector<const Json*> values_of(const Json& j, const std::string& key) {
  std::vector<const Json*> out;
  collect_values(j, key, out);
  return out;
}
inline bool has_key(const Json& j, const std::string& key) { return !values_of(j, key).empty(); }
// Whether some value of `key` equals `v`.
inline bool has_value(const Json& j, const std::string& key, const Json& v) {
  for (const Json* x : values_of(j, key))
    if (*x == v) return true;
  return false;
}

// The numbers among the values of `key`, in document order.
inline std::vector<double> numbers_of(const Json& j, const std::string& key) {
  std::vector<double> out;
  for (const Json* v : values_of(j, key))
    if (v->is_number()) out.push_back(v->get<double>());
  return out;
}

// The [lo, hi] number pairs among the values of `key`, in document order.
inline std::vector<std::pair<double, double>> pairs_of(const Json& j, const std::string& key) {
  std::vector<std::pair<double, double>> out;
  for (const Json* v : values_of(j, key))
    if (v->is_array() && v->size() == 2 && (*v)[0].is_number() && (*v)[1].is_number())
      out.push_back({(*v)[0].get<double>(), (*v)[1].get<double>()});
  return out;
}

// The first string value of `key`, or "<no KEY>".
inline std::string string_of(const Json& j, const std::string& key) {
  for (const Json* v : values_of(j, key))
    if (v->is_string()) return v->get<std::string>();
  return "<no " + key + ">";
}

// The entry of effect `id` in a diagnose --json document, or nullptr.
inline const Json* effect_of(const Json& diagnosis, const std::string& id) {
  if (!diagnosis.is_object() || !diagnosis.contains("effects")) return nullptr;
  for (const auto& e : diagnosis["effects"])
    if (e.value("id", "") == id) return &e;
  return nullptr;
}
// How many entries of effect `id` the document has.
inline int effect_count(const Json& diagnosis, const std::string& id) {
  int n = 0;
  if (diagnosis.is_object() && diagnosis.contains("effects"))
    for (const auto& e : diagnosis["effects"]) n += e.value("id", "") == id;
  return n;
}

}  // namespace soilsweep::test
