#pragma once
// Spec handling on top of the generated data model: load SimSpec / SweepSpec files (protobuf text
// format or JSON, with protobuf's own parsers), override fields by path through reflection, validate
// with one-line errors that name the file and field, and derive the canonical text and job key.
#include <google/protobuf/message.h>

#include <stdexcept>
#include <string>

#include "soilsweep/dem/rayleigh.hpp"  // header-only (soilsweep_physics): the Rayleigh-time formula
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::spec {

// Any error a user can cause with a spec. `what()` is one line: "<where>: <field>: <expected>".
class SpecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Directory holding the named presets: $SOILSWEEP_PRESETS, else <exe>/../share/soilsweep/presets,
// else the source tree's presets/.
std::string presets_dir();

// Parses a message from a file: `.json` with JsonStringToMessage, anything else as text format.
// Errors name the file, line and column.
void load_message_file(const std::string& path, google::protobuf::Message& msg);

// A preset name ("tiny", "coarse", "paper") or a path to a SimSpec file.
v1::SimSpec load_sim_spec(const std::string& preset_or_path);

v1::SweepSpec load_sweep_spec(const std::string& path);

// Applies "path=value" (e.g. "material.static_friction=0.4", "bed.layers[0].thickness_m=0.1",
// "material.contact_law=HERTZ_MINDLIN"). `where` prefixes the error message (e.g. "--set").
void apply_set(google::protobuf::Message& msg, const std::string& assignment, const std::string& where);
// Sets one field by path to a value given as text.
void set_field(google::protobuf::Message& msg, const std::string& path, const std::string& value,
               const std::string& where);
// Throws SpecError unless `path` names a settable scalar field of `desc`.
void check_field_path(const google::protobuf::Descriptor& desc, const std::string& path,
                      const std::string& where);

// Rayleigh time of the smallest sphere (PHYSICS.md section 7), s: the smallest capped radius of any
// particle, with each material of the spec (the formula is dem::rayleigh_time_s, rayleigh.hpp).
double rayleigh_time_s(const v1::SimSpec& s);
// The time step a run will use: numerics.time_step_s, or rayleigh_fraction x Rayleigh time.
double effective_time_step_s(const v1::SimSpec& s);
// Stability limit used by validation and by the engine: dt <= kMaxRayleighFraction x Rayleigh time.
inline constexpr double kMaxRayleighFraction = dem::kMaxRayleighFraction;

// Throws SpecError naming `where` (file), the field path and the allowed range. The ranges are the
// table of ranges.hpp.
void validate(const v1::SimSpec& s, const std::string& where);

// Canonical text: text format, fields in number order, defaults omitted, shortest round-trip
// doubles, one line. Equal specs give equal text whatever the file looked like.
std::string canonical_text(const google::protobuf::Message& msg);
// Job key: hex SHA-256 of canonical text of the spec, the seed and the engine version.
std::string job_key(const v1::SimSpec& s, const std::string& engine_version);

std::string sha256_hex(const std::string& data);

// Keys of the prepared beds a job's run passes through (bed reuse, docs/DESIGN.md "Bed reuse"). The
// settled bed depends on everything except the name, the bevameter, the pre-compression (depth and
// speed) and the porosity probe; the pre-compressed bed also on the pre-compression. `threads` is the
// thread count the run will use when the spec says 0 (results are bit-identical only for a fixed
// thread count). `precompressed` is empty when the spec has no pre-compression.
struct BedKeys {
  std::string settled, precompressed;
};
BedKeys bed_keys(const v1::SimSpec& s, int threads, const std::string& engine_version);

// Text-format rendering for people (multi-line).
std::string to_text(const google::protobuf::Message& msg);

}  // namespace soilsweep::spec
