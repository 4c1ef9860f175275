#pragma once
// The allowed range of every numeric SimSpec field that has one: one table (proto/spec/ranges.cpp),
// which validate() uses for its checks and for the "expected ..." part of its messages. What a user is
// told about a field comes from here and nowhere else.
//
// dem::validate (dem/src/config.cpp) keeps asserting the engine's own invariants on dem::Config, for
// callers that fill a Config directly; each of them must be implied by this table (the same range, or
// a weaker one), so that a spec accepted here is never refused by the engine.
//
// Not in the table, because they are not a range of one field: the enum checks (contact_law, shape),
// the relations between fields of one message (size.min <= size.mean <= size.max, min < max, every
// layer with the base material's contact law), and the time-step rules (time_step_s or
// rayleigh_fraction > 0; dt within kMaxRayleighFraction x the Rayleigh time). validate.cpp has them.
#include <span>
#include <string>
#include <string_view>

namespace soilsweep::spec {

// What a row's `field` is relative to: the SimSpec itself, or a Material / Particle message, which
// occur at several places (material., bed.layers[i].material., particle., bed.layers[i].particle.).
enum class Scope { SimSpec, Material, Particle };

struct FieldRange {
  Scope scope;
  std::string_view field;  // path inside `scope`, as messages name it after the prefix ("eepa.slope_exponent")
  double lo, hi;           // -inf / +inf: unbounded on that side (and then the value must be finite)
  bool lo_open, hi_open;   // (lo / hi) instead of [lo / hi]
  std::string_view what;   // the explanation at the end of the message
  // When set, the upper bound is this other field's value (validate passes it), not `hi`.
  std::string_view hi_field = {};
  bool zero_allowed = false;  // 0 is accepted whatever the range (0 = the default)
};

// Every row, in the order validate() checks them.
std::span<const FieldRange> field_ranges();

// The row of `field` in `scope`; throws std::logic_error when there is none (a programming error).
const FieldRange& field_range(Scope scope, std::string_view field);

// Whether v is allowed; `hi` replaces r.hi when r.hi_field is set.
bool in_range(const FieldRange& r, double v, double hi);
// The part of the message after "expected ": "in [1, 2] (loading/unloading exponent n)", "> 0 (...)".
std::string expected_text(const FieldRange& r, double hi);

// How messages print a number (6 significant digits).
std::string format_number(double x);

}  // namespace soilsweep::spec
