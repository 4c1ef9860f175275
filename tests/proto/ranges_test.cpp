// The table of allowed ranges (proto/spec/ranges.cpp): one row per field, the wording validate() uses,
// and the engine's own checks (dem::validate) implied by it: a spec the validator accepts at the edge
// of a range is never refused by the engine.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/spec/ranges.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"

namespace soilsweep {
namespace {

using spec::FieldRange;
using spec::Scope;

std::string error_of(const v1::SimSpec& s) {
  try {
    spec::validate(s, "x");
  } catch (const spec::SpecError& e) {
    return e.what();
  }
  return "";
}

std::string text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The full path of a row's field in a spec that has one layer with its own material and particle.
std::string path_of(const FieldRange& r) {
  std::string f(r.field);
  if (r.scope == Scope::Material) return "material." + f;
  if (r.scope == Scope::Particle) return "particle." + f;
  const auto i = f.find("[i]");
  if (i != std::string::npos) f.replace(i, 3, "[0]");
  return f;
}

TEST(Ranges, OneRowPerField) {
  std::set<std::pair<int, std::string>> seen;
  for (const auto& r : spec::field_ranges()) {
    EXPECT_TRUE(seen.insert({static_cast<int>(r.scope), std::string(r.field)}).second) << r.field;
    EXPECT_TRUE(r.lo <= r.hi) << r.field;
    EXPECT_FALSE(r.what.empty()) << r.field;
    EXPECT_EQ(&spec::field_range(r.scope, r.field), &r);
  }
  EXPECT_THROW(spec::field_range(Scope::SimSpec, "no.such_field"), std::logic_error);
}

TEST(Ranges, WordingOfTheMessages) {
  auto expected = [](Scope s, const char* f, double hi = 0) { return spec::expected_text(spec::field_range(s, f), hi); };
  EXPECT_EQ(expected(Scope::Material, "eepa.slope_exponent"), "in [1, 2] (loading/unloading exponent n)");
  EXPECT_EQ(expected(Scope::Material, "density_kg_m3"), "> 0 (particle solid density, kg/m^3)");
  EXPECT_EQ(expected(Scope::Material, "static_friction"), ">= 0 (static friction coefficient)");
  EXPECT_EQ(expected(Scope::Material, "poisson_ratio"), "in (-1, 0.5) (Poisson ratio)");
  EXPECT_EQ(expected(Scope::Material, "eepa.pull_off_force_n"), "<= 0 (constant pull-off force, N; negative = attractive)");
  EXPECT_EQ(expected(Scope::SimSpec, "bed.top_layer_height_m", 0.3), "in (0, 0.3] (trim height, m, up to box_height_m)");
  EXPECT_EQ(expected(Scope::SimSpec, "numerics.penetration_rayleigh_fraction"),
            "in [0, 0.5] (0 = the bed's step; stability limit)");

  v1::SimSpec s = spec::load_sim_spec("tiny");
  spec::apply_set(s, "material.eepa.slope_exponent=2.5", "--set");
  EXPECT_EQ(error_of(s), "x: field 'material.eepa.slope_exponent' = 2.5: expected in [1, 2] (loading/unloading exponent n)");
}

// Rules added with the table: each closes a case the validator accepted and the engine refused (or
// ran with an infinite value).
TEST(Ranges, CasesTheEngineRefusedAreRefusedHere) {
  auto field_of = [](const std::vector<std::string>& sets) {
    v1::SimSpec s = spec::load_sim_spec("tiny");
    for (const auto& a : sets) spec::apply_set(s, a, "--set");
    const std::string e = error_of(s);
    const auto q1 = e.find('\''), q2 = e.find('\'', q1 + 1);
    return q1 == std::string::npos ? std::string("accepted") : e.substr(q1 + 1, q2 - q1 - 1);
  };
  EXPECT_EQ(field_of({"particle.size.min=1", "particle.size.max=1"}), "particle.size.max");
  EXPECT_EQ(field_of({"bed.particle_count=-5"}), "bed.particle_count");
  EXPECT_EQ(field_of({"coarse_graining_scale=inf"}), "coarse_graining_scale");
  EXPECT_EQ(field_of({"bed.layers[0].thickness_m=0.05", "bed.layers[0].material.density_kg_m3=2500",
                      "bed.layers[0].material.shear_modulus_pa=5e6", "bed.layers[0].material.restitution=0.5",
                      "bed.layers[0].material.contact_law=HERTZ_MINDLIN"}),
            "bed.layers[0].material.contact_law");
  EXPECT_EQ(field_of({"coarse_graining_scale=0"}), "accepted");
}

// For every row: at each end of the range the validator accepts (closed ends, and a value just inside
// open ends), the engine's dem::validate accepts the mapped Config too.
TEST(Ranges, EngineChecksAreImpliedByTheTable) {
  v1::SimSpec base = spec::load_sim_spec("tiny");
  // One layer with its own material and particle (copies of the base ones), for the layer rows.
  auto* layer = base.mutable_bed()->add_layers();
  layer->set_thickness_m(0.05);
  *layer->mutable_material() = base.material();
  *layer->mutable_particle() = base.particle();
  ASSERT_EQ(error_of(base), "");
  ASSERT_NO_THROW(dem::validate(worker::to_dem_config(base)));

  // Just inside an open end (a relative 1e-9; the text parser refuses subnormal numbers).
  auto inside = [](double bound, double dir) { return bound + dir * 1e-9 * std::max(1.0, std::abs(bound)); };
  std::vector<std::pair<std::string, double>> cases;
  for (const auto& r : spec::field_ranges()) {
    const std::string p = path_of(r);
    if (std::isfinite(r.lo)) cases.emplace_back(p, r.lo_open ? inside(r.lo, 1) : r.lo);
    if (std::isfinite(r.hi) && r.hi_field.empty()) cases.emplace_back(p, r.hi_open ? inside(r.hi, -1) : r.hi);
    if (r.zero_allowed) cases.emplace_back(p, 0.0);
  }
  // Bounds that are another field's value (tiny: box 0.2 x 0.2 x 0.3 m, duration 0.4 s).
  cases.emplace_back("bevameter.diameter_m", 0.2);
  cases.emplace_back("bed.top_layer_height_m", 0.3);
  cases.emplace_back("bed.fill_height_m", 0.3);
  cases.emplace_back("bevameter.save_interval_s", 0.4);
  cases.emplace_back("bed.precompression_m", inside(0.12, -1));

  int checked = 0;
  for (const auto& [path, v] : cases) {
    v1::SimSpec s = base;
    if (path.rfind("material.", 0) == 0) {  // the layer's material too, so that it is checked as well
      spec::set_field(s, "bed.layers[0]." + path, text(v), "test");
    }
    if (path.rfind("particle.", 0) == 0) spec::set_field(s, "bed.layers[0]." + path, text(v), "test");
    spec::set_field(s, path, text(v), "test");
    if (!error_of(s).empty()) continue;  // refused by another rule (e.g. the stability limit): nothing to compare
    ++checked;
    try {
      dem::validate(worker::to_dem_config(s));
    } catch (const dem::Error& e) {
      ADD_FAILURE() << path << " = " << text(v) << " passes spec::validate but dem::validate refuses it: " << e.what();
    }
  }
  EXPECT_GT(checked, 40) << "cases compared";
}

}  // namespace
}  // namespace soilsweep
