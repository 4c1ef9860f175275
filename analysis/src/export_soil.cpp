// export-soil (export_soil.hpp): finding the job and its soil, the soil's curves as a measured-curve
// data set, and the csv table of the stored spec. The liggghts and chrono-scm documents are in
// export_liggghts.cpp and export_chrono.cpp.
#include "soilsweep/analysis/export_soil.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

#include "export_common.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis {
namespace {

using exportfmt::num;
namespace pb = google::protobuf;

bool all_of(const std::string& s, int (*pred)(int)) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [&](char c) { return pred(static_cast<unsigned char>(c)) != 0; });
}

// One row of the csv export.
struct Row {
  std::string group, parameter, value, unit;
};

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string scalar_text(const pb::Message& m, const pb::FieldDescriptor* f, int index) {
  const pb::Reflection* r = m.GetReflection();
  const bool rep = index >= 0;
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      return num(rep ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f));
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      return num(rep ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f));
    case pb::FieldDescriptor::CPPTYPE_INT32:
      return std::to_string(rep ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f));
    case pb::FieldDescriptor::CPPTYPE_INT64:
      return std::to_string(rep ? r->GetRepeatedInt64(m, f, index) : r->GetInt64(m, f));
    case pb::FieldDescriptor::CPPTYPE_UINT32:
      return std::to_string(rep ? r->GetRepeatedUInt32(m, f, index) : r->GetUInt32(m, f));
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      return std::to_string(rep ? r->GetRepeatedUInt64(m, f, index) : r->GetUInt64(m, f));
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      return (rep ? r->GetRepeatedBool(m, f, index) : r->GetBool(m, f)) ? "true" : "false";
    case pb::FieldDescriptor::CPPTYPE_ENUM:
      return std::string((rep ? r->GetRepeatedEnum(m, f, index) : r->GetEnum(m, f))->name());
    case pb::FieldDescriptor::CPPTYPE_STRING:
      return rep ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
  return "";
}

// Every scalar field of `m` (set or at its default: proto3 scalars have no presence, and 0 is a value
// here, e.g. a pull-off force of 0 N), repeated ones one row per element; sub-messages that are
// present, under their path ("material.eepa", "bed.layers[0].material").
void walk(const pb::Message& m, const std::string& group, std::vector<Row>& rows) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string name(f->name());
    const std::string path = group == "spec" ? name : group + "." + name;
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated()) {
        for (int k = 0; k < r->FieldSize(m, f); ++k)
          walk(r->GetRepeatedMessage(m, f, k), path + "[" + std::to_string(k) + "]", rows);
      } else if (r->HasField(m, f)) {
        walk(r->GetMessage(m, f), path, rows);
      }
      continue;
    }
    if (f->is_repeated()) {
      for (int k = 0; k < r->FieldSize(m, f); ++k)
        rows.push_back({group, name + "[" + std::to_string(k) + "]", scalar_text(m, f, k), field_unit(name)});
    } else {
      rows.push_back({group, name, scalar_text(m, f, -1), field_unit(name)});
    }
  }
}

}  // namespace

std::optional<SoilFormat> soil_format(std::string_view name) {
  if (name == "liggghts") return SoilFormat::liggghts;
  if (name == "chrono-scm") return SoilFormat::chrono_scm;
  if (name == "csv") return SoilFormat::csv;
  return std::nullopt;
}

std::string field_unit(std::string_view field) {
  // Longest suffix first: "_m_s" before "_s", "_n_m_pow_n" before "_n".
  static constexpr std::pair<std::string_view, std::string_view> suffixes[] = {
      {"_kg_m3", "kg/m^3"}, {"_n_m_pow_n", "N/m^n"},
      {"_j_m2", "J/m^2"},   {"_m_s2", "m/s^2"},
      {"_m_s", "m/s"},      {"_pa", "Pa"},
      {"_j", "J"},          {"_n", "N"},
      {"_m", "m"},          {"_s", "s"}};
  for (const auto& [suffix, unit] : suffixes)
    if (field.size() > suffix.size() && field.substr(field.size() - suffix.size()) == suffix) return std::string(unit);
  return "";
}

Result<StoredSoil> load_stored_soil(db::Database& d, const std::string& job, const std::string& source) {
  try {
    db::ReadTransaction snapshot(d);  // one consistent view while a sweep may be writing
    LoadOptions lo;
    lo.fitted_only = false;
    lo.with_curve = false;
    std::vector<StoredRun> runs = load_runs(d, {}, lo);
    const StoredRun* hit = nullptr;
    if (all_of(job, std::isdigit) && job.size() < 19)
      for (const auto& r : runs)
        if (r.row.job_id == std::stoll(job)) hit = &r;
    if (!hit && job.size() >= 6 && all_of(job, std::isxdigit)) {
      std::vector<const StoredRun*> matches;
      for (const auto& r : runs)
        if (r.row.job_key.compare(0, job.size(), job) == 0) matches.push_back(&r);
      if (matches.size() > 1)
        return Error{"JOB " + job + ": " + std::to_string(matches.size()) + " stored jobs of " + source +
                     " have keys starting so; give more of the key"};
      if (matches.size() == 1) hit = matches[0];
    }
    if (!hit)
      return Error{"JOB " + job + ": no stored result with this job id or job key in " + source +
                   " (expected a job id as `match --json` prints it, or a job key or its first 6+ characters as "
                   "`query` prints it)"};
    if (!hit->has_spec)
      return Error{"JOB " + job + ": the stored spec of job " + std::to_string(hit->row.job_id) +
                   " does not parse as a SimSpec"};
    StoredSoil s;
    s.source = source;
    s.job = *hit;
    const std::string key = soil_key(hit->spec, true);
    for (const auto& r : runs)
      if (r.has_spec && soil_key(r.spec, true) == key) s.runs.push_back(r);
    std::sort(s.runs.begin(), s.runs.end(), [](const StoredRun& a, const StoredRun& b) {
      return a.row.diameter_m != b.row.diameter_m ? a.row.diameter_m < b.row.diameter_m : a.row.job_id < b.row.job_id;
    });
    for (auto& r : s.runs) r.trace = db::curve(d, r.row.job_id);
    s.job.trace = db::curve(d, s.job.row.job_id);
    return s;
  } catch (const db::Error& e) {
    return Error{"--db " + source + ": " + e.what()};
  }
}

fitting::MeasuredData soil_curves(const StoredSoil& soil) {
  fitting::MeasuredData data;
  data.source = "the stored curves of job " + std::to_string(soil.job.row.job_id) + "'s soil in " + soil.source;
  for (const auto& r : soil.runs) {
    fitting::Trial t;
    t.name = "job " + std::to_string(r.row.job_id);
    t.plate_diameter_m = r.row.diameter_m;
    for (const auto& p : r.trace) {
      if (!std::isfinite(p.sinkage_m()) || !std::isfinite(p.pressure_pa())) continue;
      t.sinkage_m.push_back(p.sinkage_m());
      t.pressure_pa.push_back(p.pressure_pa());
      t.line.push_back(static_cast<long>(t.line.size()) + 1);
    }
    if (!t.sinkage_m.empty()) data.trials.push_back(std::move(t));
  }
  return data;
}

std::string measured_curves_csv(const fitting::MeasuredData& data) {
  std::string t =
      "# " + data.source + " (soilsweep export-soil; sinkage from the first non-zero pressure, as stored)\n";
  for (const auto& c : data.comments) t += "# " + c + "\n";
  t += "trial,plate_diameter_m,sinkage_m,pressure_Pa\n";
  for (const auto& tr : data.trials)
    for (size_t i = 0; i < tr.sinkage_m.size(); ++i)
      t += csv_field(tr.name) + "," + num(tr.plate_diameter_m) + "," + num(tr.sinkage_m[i]) + "," +
           num(tr.pressure_pa[i]) + "\n";
  return t;
}

SoilExport spec_csv(const StoredSoil& soil) {
  std::vector<Row> rows;
  const v1::SimSpec& s = soil.job.spec;
  walk(s, "spec", rows);
  const db::ResultView& r = soil.job.row;
  // Derived values other simulators take in place of the shear modulus.
  rows.push_back({"derived", "material.youngs_modulus_pa",
                  num(2 * s.material().shear_modulus_pa() * (1 + s.material().poisson_ratio())), "Pa"});
  rows.push_back({"derived", "wall.youngs_modulus_pa",
                  num(2 * s.wall().shear_modulus_pa() * (1 + s.wall().poisson_ratio())), "Pa"});
  rows.push_back({"derived", "time_step_s", num(spec::effective_time_step_s(s)), "s"});
  // The stored fit (NaN when it failed: an empty value).
  auto fnum = [](double v) { return std::isfinite(v) ? num(v) : std::string(); };
  rows.push_back({"fit", "fit_ok", r.fit_ok ? "true" : "false", ""});
  rows.push_back({"fit", "k", fnum(r.k_si * 1e-3), "kN/m^(n+2)"});
  rows.push_back({"fit", "k_ci95_lo", fnum(r.k_lo_si * 1e-3), "kN/m^(n+2)"});
  rows.push_back({"fit", "k_ci95_hi", fnum(r.k_hi_si * 1e-3), "kN/m^(n+2)"});
  rows.push_back({"fit", "n", fnum(r.n), ""});
  rows.push_back({"fit", "n_ci95_lo", fnum(r.n_lo), ""});
  rows.push_back({"fit", "n_ci95_hi", fnum(r.n_hi), ""});
  rows.push_back({"fit", "r2", fnum(r.r2), ""});
  rows.push_back({"fit", "rmse_pa", fnum(r.rmse_pa), "Pa"});
  rows.push_back({"result", "porosity", fnum(r.porosity), ""});
  rows.push_back({"result", "spheres", std::to_string(r.spheres), ""});
  rows.push_back({"job", "id", std::to_string(r.job_id), ""});
  rows.push_back({"job", "key", r.job_key, ""});
  rows.push_back({"job", "engine_version", r.engine_version, ""});
  rows.push_back({"job", "soilsweep_version", SOILSWEEP_VERSION, ""});
  rows.push_back({"job", "database", soil.source, ""});
  SoilExport out;
  out.text = "group,parameter,value,unit\n";
  for (const auto& row : rows)
    out.text += csv_field(row.group) + "," + csv_field(row.parameter) + "," + csv_field(row.value) + "," +
                csv_field(row.unit) + "\n";
  return out;
}

SoilExport export_soil(const StoredSoil& soil, SoilFormat format) {
  switch (format) {
    case SoilFormat::liggghts:
      return liggghts_fragment(soil);
    case SoilFormat::chrono_scm:
      return chrono_scm(soil);
    case SoilFormat::csv:
      break;
  }
  return spec_csv(soil);
}

}  // namespace soilsweep::analysis
