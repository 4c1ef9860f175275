// Validation of a resolved SimSpec: every error is one line naming the file, the field path, its value
// and the allowed range. Runs before any job is queued or any step is taken. The ranges and their
// wording are the table of ranges.cpp; the rules here are what is not a range of one field.
#include <algorithm>
#include <cmath>
#include <string_view>

#include "soilsweep/dem/rayleigh.hpp"
#include "soilsweep/spec/ranges.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::spec {

namespace {

std::string num(double x) { return format_number(x); }

struct Checker {
  const std::string& where;
  void fail(const std::string& field, double value, const std::string& expected) const {
    throw SpecError(where + ": field '" + field + "' = " + num(value) + ": expected " + expected);
  }
  // The table's row for `field` in `scope` (ranges.cpp); the message names `shown` (the full path).
  // `hi` is the upper bound of a row whose bound is another field's value.
  void range(Scope scope, std::string_view field, const std::string& shown, double v, double hi = 0) const {
    const FieldRange& r = field_range(scope, field);
    if (!in_range(r, v, hi)) fail(shown, v, expected_text(r, hi));
  }
  void spec(std::string_view field, double v, double hi = 0) const { range(Scope::SimSpec, field, std::string(field), v, hi); }
};

void check_material(const Checker& c, const v1::Material& m, const std::string& p) {
  auto r = [&](std::string_view f, double v) { c.range(Scope::Material, f, p + std::string(f), v); };
  r("density_kg_m3", m.density_kg_m3());
  r("shear_modulus_pa", m.shear_modulus_pa());
  r("poisson_ratio", m.poisson_ratio());
  r("restitution", m.restitution());
  r("static_friction", m.static_friction());
  r("rolling_friction", m.rolling_friction());
  if (m.contact_law() == v1::CONTACT_LAW_UNSPECIFIED)
    c.fail(p + "contact_law", 0, "HERTZ_MINDLIN or EEPA");
  if (m.contact_law() == v1::EEPA) {
    const auto& e = m.eepa();
    r("eepa.pull_off_force_n", e.pull_off_force_n());
    r("eepa.surface_energy_j_m2", e.surface_energy_j_m2());
    r("eepa.plasticity_ratio", e.plasticity_ratio());
    r("eepa.slope_exponent", e.slope_exponent());
    r("eepa.tensile_exponent", e.tensile_exponent());
    r("eepa.tangential_stiffness_multiplier", e.tangential_stiffness_multiplier());
  }
}

}  // namespace

double rayleigh_time_s(const v1::SimSpec& s) {
  const auto& m = s.material();
  const auto& pt = s.particle();
  double rmin = pt.sphere_radius_m() * (pt.size().sd() > 0 ? pt.size().min() : pt.size().mean());
  for (const auto& layer : s.bed().layers()) {
    if (layer.has_particle()) {
      const auto& lp = layer.particle();
      rmin = std::min(rmin, lp.sphere_radius_m() * (lp.size().sd() > 0 ? lp.size().min() : lp.size().mean()));
    }
  }
  rmin *= s.coarse_graining_scale() > 0 ? s.coarse_graining_scale() : 1.0;  // PHYSICS.md 13.1
  // The smallest radius with every material: at least as strict as the engine's pairing of each layer's
  // particle with its material (dem::max_stable_time_step), so a spec accepted here passes dem::validate.
  double tr = dem::rayleigh_time_s(rmin, m.density_kg_m3(), m.shear_modulus_pa(), m.poisson_ratio());
  for (const auto& layer : s.bed().layers()) {
    if (layer.has_material()) {
      const auto& lm = layer.material();
      tr = std::min(tr, dem::rayleigh_time_s(rmin, lm.density_kg_m3(), lm.shear_modulus_pa(), lm.poisson_ratio()));
    }
  }
  return tr;
}

double effective_time_step_s(const v1::SimSpec& s) {
  if (s.numerics().time_step_s() > 0) return s.numerics().time_step_s();
  return s.numerics().rayleigh_fraction() * rayleigh_time_s(s);
}

void validate(const v1::SimSpec& s, const std::string& where) {
  const Checker c{where};
  check_material(c, s.material(), "material.");
  c.spec("gravity_m_s2", s.gravity_m_s2());

  const auto& w = s.wall();
  c.spec("wall.shear_modulus_pa", w.shear_modulus_pa());
  c.spec("wall.poisson_ratio", w.poisson_ratio());
  c.spec("wall.pull_off_force_n", w.pull_off_force_n());
  c.spec("coarse_graining_scale", s.coarse_graining_scale());
  if (!w.same_as_particles()) {
    c.spec("wall.static_friction", w.static_friction());
    c.spec("wall.rolling_friction", w.rolling_friction());
    c.spec("wall.restitution", w.restitution());
  }

  auto check_particle = [&](const v1::Particle& pt, const std::string& p) {
    auto r = [&](std::string_view f, double v) { c.range(Scope::Particle, f, p + std::string(f), v); };
    if (pt.shape() == v1::PARTICLE_SHAPE_UNSPECIFIED) c.fail(p + "shape", 0, "SINGLE_SPHERE or TRIPLE_SPHERE");
    r("sphere_radius_m", pt.sphere_radius_m());
    r("sphere_spacing_m", pt.sphere_spacing_m());
    const auto& sz = pt.size();
    r("size.mean", sz.mean());
    r("size.sd", sz.sd());
    if (sz.sd() > 0) {
      r("size.min", sz.min());
      if (!(sz.min() <= sz.mean())) c.fail(p + "size.min", sz.min(), "<= size.mean (" + num(sz.mean()) + ")");
      if (!(sz.max() >= sz.mean())) c.fail(p + "size.max", sz.max(), ">= size.mean (" + num(sz.mean()) + ")");
      // The sizes are drawn from the normal distribution cut to [min, max]: it needs min < max.
      if (!(sz.max() > sz.min()))
        c.fail(p + "size.max", sz.max(), "> size.min (" + num(sz.min()) + ") when size.sd > 0");
    }
  };
  check_particle(s.particle(), "particle.");

  const auto& b = s.bed();
  c.spec("bed.box_length_x_m", b.box_length_x_m());
  c.spec("bed.box_length_y_m", b.box_length_y_m());
  c.spec("bed.box_height_m", b.box_height_m());
  c.spec("bed.top_layer_height_m", b.top_layer_height_m(), b.box_height_m());
  c.spec("bed.precompression_m", b.precompression_m(), b.top_layer_height_m());
  if (b.precompression_m() > 0) c.spec("bed.compression_speed_m_s", b.compression_speed_m_s());
  c.spec("bed.fill_height_m", b.fill_height_m(), b.box_height_m());
  c.spec("bed.settle_max_time_s", b.settle_max_time_s());
  c.spec("bed.settle_ke_per_particle_j", b.settle_ke_per_particle_j());
  c.spec("bed.rest_balance_tolerance", b.rest_balance_tolerance());
  c.spec("bed.porosity_region_fraction", b.porosity_region_fraction());
  c.spec("bed.particle_count", static_cast<double>(b.particle_count()));
  for (int i = 0; i < b.layers_size(); ++i) {
    const std::string p = "bed.layers[" + std::to_string(i) + "].";
    const auto& l = b.layers(i);
    c.range(Scope::SimSpec, "bed.layers[i].thickness_m", p + "thickness_m", l.thickness_m());
    c.range(Scope::SimSpec, "bed.layers[i].precompression_m", p + "precompression_m", l.precompression_m());
    if (l.has_material()) {
      check_material(c, l.material(), p + "material.");
      // The engine runs one contact law for the whole bed.
      if (l.material().contact_law() != s.material().contact_law())
        c.fail(p + "material.contact_law", l.material().contact_law(),
               "the contact law of material.contact_law (" + v1::ContactLaw_Name(s.material().contact_law()) +
                   "; all layers use one contact law)");
    }
    if (l.has_particle()) check_particle(l.particle(), p + "particle.");
  }

  const auto& v = s.bevameter();
  const double box_min = std::min(b.box_length_x_m(), b.box_length_y_m());
  c.spec("bevameter.diameter_m", v.diameter_m(), box_min);
  c.spec("bevameter.speed_m_s", v.speed_m_s());
  c.spec("bevameter.duration_s", v.duration_s());
  c.spec("bevameter.setup_time_s", v.setup_time_s());
  c.spec("bevameter.save_interval_s", v.save_interval_s(), v.duration_s());
  c.spec("bevameter.plate_thickness_m", v.plate_thickness_m());
  c.spec("bevameter.start_gap_m", v.start_gap_m());
  for (int i = 0; i < v.unload_at_sinkage_m_size(); ++i)
    c.range(Scope::SimSpec, "bevameter.unload_at_sinkage_m[i]", "bevameter.unload_at_sinkage_m[" + std::to_string(i) + "]",
            v.unload_at_sinkage_m(i));
  c.spec("bevameter.unload_fraction", v.unload_fraction());

  const auto& n = s.numerics();
  c.spec("numerics.time_step_s", n.time_step_s());
  c.spec("numerics.rayleigh_fraction", n.rayleigh_fraction());
  if (n.time_step_s() == 0 && n.rayleigh_fraction() == 0)
    c.fail("numerics.time_step_s", 0, "> 0, or numerics.rayleigh_fraction > 0");
  const double tr = rayleigh_time_s(s);
  const double limit = kMaxRayleighFraction * tr;
  if (n.time_step_s() > 0) {
    if (n.time_step_s() > limit)
      c.fail("numerics.time_step_s", n.time_step_s(),
             "<= " + num(limit) + " s (stability limit: " + num(kMaxRayleighFraction) + " x Rayleigh time " + num(tr) + " s)");
  } else if (n.rayleigh_fraction() > kMaxRayleighFraction) {
    c.fail("numerics.rayleigh_fraction", n.rayleigh_fraction(),
           "in (0, " + num(kMaxRayleighFraction) + "] (stability limit)");
  }
  c.spec("numerics.penetration_rayleigh_fraction", n.penetration_rayleigh_fraction());
  c.spec("numerics.precompression_rayleigh_fraction", n.precompression_rayleigh_fraction());
  c.spec("numerics.threads", n.threads());
  c.spec("numerics.skin_m", n.skin_m());
  c.spec("numerics.max_overlap_fraction", n.max_overlap_fraction());
}

}  // namespace soilsweep::spec
