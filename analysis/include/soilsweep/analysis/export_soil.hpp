#pragma once
// `soilsweep export-soil` (docs/export.md): one stored DEM soil of a soil-response database handed to
// the simulators users run next, as
//   liggghts    a LIGGGHTS input fragment (pair style gran model edinburgh, the per-type properties,
//               the triple-sphere templates and their size distribution), every value from the stored
//               spec, in SI;
//   chrono-scm  a Chrono SCM soil parameter set (JSON): Bekker kc, kphi, n from the joint fit over the
//               soil's stored curves at every plate diameter (as `soilsweep fit --law bekker`), or the
//               Bernstein law with kc = 0 when that fit is ill-posed or has one plate;
//   csv         every parameter of the stored spec (group,parameter,value,unit) and the fitted k, n,
//               porosity.
// cli/ parses the options and prints; everything here returns text or an Error naming the input.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "soilsweep/analysis/json.hpp"
#include "soilsweep/analysis/result.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/fitting/measured_csv.hpp"

namespace soilsweep::analysis {

enum class SoilFormat { liggghts, chrono_scm, csv };
inline constexpr const char* kSoilFormats = "liggghts, chrono-scm or csv";
std::optional<SoilFormat> soil_format(std::string_view name);

// The soil of one stored job: the job itself and every stored run of the same soil at every plate
// diameter (soil_key with the diameter cleared; replicates by seed included), ordered by plate
// diameter, then job id, each with its curve.
struct StoredSoil {
  StoredRun job;
  std::vector<StoredRun> runs;
  std::string source;  // the database, as named in the outputs
};

// Finds JOB in an open database: a job id (as `plot --job` and `match --json`'s job_id take it), a job
// key, or a unique prefix of one (as `query` prints it, >= 6 characters). Errors name JOB (or the
// database, when it cannot be read) and what was expected.
Result<StoredSoil> load_stored_soil(db::Database& d, const std::string& job, const std::string& source);

// A document and the warnings that go with it (one line each; cli/ prints them on stderr).
struct SoilExport {
  std::string text;
  std::vector<std::string> warnings;
};

// The LIGGGHTS fragment of the job's spec (the soil as the engine ran it: a coarse-grained spec gives
// the scaled grains and pull-off forces).
SoilExport liggghts_fragment(const StoredSoil& soil);
// The Chrono SCM parameter set (JSON, keys with units in the name; the SetSoilParameters arguments
// first, in its order).
SoilExport chrono_scm(const StoredSoil& soil);
// The csv table: every scalar field of the stored spec (protobuf reflection; repeated fields one row
// per element), then the fit, the porosity and the job.
SoilExport spec_csv(const StoredSoil& soil);

// The formats above by name.
SoilExport export_soil(const StoredSoil& soil, SoilFormat format);

// The soil's stored curves as a measured-curve data set (shared/data/README.md format): one trial per
// run ("job ID"), plate_diameter_m, sinkage and pressure in SI as stored. The Bekker fit of
// chrono_scm is the one `soilsweep fit` gives on this data set written out by measured_curves_csv.
fitting::MeasuredData soil_curves(const StoredSoil& soil);
// The data set as measured-curve CSV text (columns trial,plate_diameter_m,sinkage_m,pressure_Pa;
// each number the shortest text that reads back as the same double).
std::string measured_curves_csv(const fitting::MeasuredData& data);

// Unit of a spec field from its name's suffix (_m, _s, _pa, _n, _kg_m3, ...), "" when unitless.
std::string field_unit(std::string_view field_name);

}  // namespace soilsweep::analysis
