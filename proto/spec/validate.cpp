// Validation of a resolved SimSpec: every error is one line naming the file, the field path, its value
// and the allowed range. Runs before any job is queued or any step is taken.
#include <cmath>
#include <sstream>

#include "soilsweep/spec/spec.hpp"

namespace soilsweep::spec {

namespace {

std::string num(double x) {
  std::ostringstream ss;
  ss.precision(6);
  ss << x;
  return ss.str();
}

struct Checker {
  const std::string& where;
  void fail(const std::string& field, double value, const std::string& expected) const {
    throw SpecError(where + ": field '" + field + "' = " + num(value) + ": expected " + expected);
  }
  void positive(const std::string& f, double v, const std::string& what) const {
    if (!(v > 0) || !std::isfinite(v)) fail(f, v, "> 0 (" + what + ")");
  }
  void non_negative(const std::string& f, double v, const std::string& what) const {
    if (!(v >= 0) || !std::isfinite(v)) fail(f, v, ">= 0 (" + what + ")");
  }
  void in_closed(const std::string& f, double v, double lo, double hi, const std::string& what) const {
    if (!(v >= lo && v <= hi)) fail(f, v, "in [" + num(lo) + ", " + num(hi) + "] (" + what + ")");
  }
  void in_half_open(const std::string& f, double v, double lo, double hi, const std::string& what) const {
    if (!(v >= lo && v < hi)) fail(f, v, "in [" + num(lo) + ", " + num(hi) + ") (" + what + ")");
  }
  void in_open_closed(const std::string& f, double v, double lo, double hi, const std::string& what) const {
    if (!(v > lo && v <= hi)) fail(f, v, "in (" + num(lo) + ", " + num(hi) + "] (" + what + ")");
  }
};

void check_material(const Checker& c, const v1::Material& m, const std::string& p) {
  c.positive(p + "density_kg_m3", m.density_kg_m3(), "particle solid density, kg/m^3");
  c.positive(p + "shear_modulus_pa", m.shear_modulus_pa(), "shear modulus, Pa");
  if (!(m.poisson_ratio() > -1 && m.poisson_ratio() < 0.5))
    c.fail(p + "poisson_ratio", m.poisson_ratio(), "in (-1, 0.5) (Poisson ratio)");
  c.in_open_closed(p + "restitution", m.restitution(), 0, 1, "coefficient of restitution");
  c.non_negative(p + "static_friction", m.static_friction(), "static friction coefficient");
  c.non_negative(p + "rolling_friction", m.rolling_friction(), "rolling friction coefficient");
  if (m.contact_law() == v1::CONTACT_LAW_UNSPECIFIED)
    c.fail(p + "contact_law", 0, "HERTZ_MINDLIN or EEPA");
  if (m.contact_law() == v1::EEPA) {
    const auto& e = m.eepa();
    const std::string q = p + "eepa.";
    if (!(e.pull_off_force_n() <= 0))
      c.fail(q + "pull_off_force_n", e.pull_off_force_n(), "<= 0 (constant pull-off force, N; negative = attractive)");
    c.non_negative(q + "surface_energy_j_m2", e.surface_energy_j_m2(), "surface energy, J/m^2");
    c.in_half_open(q + "plasticity_ratio", e.plasticity_ratio(), 0, 1, "contact plasticity ratio");
    c.in_closed(q + "slope_exponent", e.slope_exponent(), 1, 2, "loading/unloading exponent n");
    c.positive(q + "tensile_exponent", e.tensile_exponent(), "adhesive-branch exponent chi");
    c.positive(q + "tangential_stiffness_multiplier", e.tangential_stiffness_multiplier(),
               "tangential stiffness multiplier zeta");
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
  double tr = M_PI * rmin * std::sqrt(m.density_kg_m3() / m.shear_modulus_pa()) / (0.1631 * m.poisson_ratio() + 0.8766);
  for (const auto& layer : s.bed().layers()) {
    if (layer.has_material()) {
      const auto& lm = layer.material();
      tr = std::min(tr, M_PI * rmin * std::sqrt(lm.density_kg_m3() / lm.shear_modulus_pa()) /
                            (0.1631 * lm.poisson_ratio() + 0.8766));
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
  c.non_negative("gravity_m_s2", s.gravity_m_s2(), "gravity magnitude, m/s^2, acting along -z");

  const auto& w = s.wall();
  c.positive("wall.shear_modulus_pa", w.shear_modulus_pa(), "geometry shear modulus, Pa");
  if (!(w.poisson_ratio() > -1 && w.poisson_ratio() < 0.5))
    c.fail("wall.poisson_ratio", w.poisson_ratio(), "in (-1, 0.5) (geometry Poisson ratio)");
  if (!(w.pull_off_force_n() <= 0))
    c.fail("wall.pull_off_force_n", w.pull_off_force_n(), "<= 0 (the geometry's own pull-off force, N)");
  if (s.coarse_graining_scale() != 0 && !(s.coarse_graining_scale() >= 1))
    c.fail("coarse_graining_scale", s.coarse_graining_scale(), ">= 1 (particles s times the nominal size; 0 = 1)");
  if (!w.same_as_particles()) {
    c.non_negative("wall.static_friction", w.static_friction(), "particle-wall friction coefficient");
    c.non_negative("wall.rolling_friction", w.rolling_friction(), "particle-wall rolling friction");
    c.in_open_closed("wall.restitution", w.restitution(), 0, 1, "particle-wall restitution");
  }

  auto check_particle = [&](const v1::Particle& pt, const std::string& p) {
    if (pt.shape() == v1::PARTICLE_SHAPE_UNSPECIFIED) c.fail(p + "shape", 0, "SINGLE_SPHERE or TRIPLE_SPHERE");
    c.positive(p + "sphere_radius_m", pt.sphere_radius_m(), "component sphere radius, m");
    c.non_negative(p + "sphere_spacing_m", pt.sphere_spacing_m(), "centre spacing of the clump spheres, m");
    const auto& sz = pt.size();
    c.positive(p + "size.mean", sz.mean(), "mean size scale");
    c.non_negative(p + "size.sd", sz.sd(), "size scale standard deviation");
    if (sz.sd() > 0) {
      c.positive(p + "size.min", sz.min(), "lower size cap");
      if (!(sz.min() <= sz.mean())) c.fail(p + "size.min", sz.min(), "<= size.mean (" + num(sz.mean()) + ")");
      if (!(sz.max() >= sz.mean())) c.fail(p + "size.max", sz.max(), ">= size.mean (" + num(sz.mean()) + ")");
    }
  };
  check_particle(s.particle(), "particle.");

  const auto& b = s.bed();
  c.positive("bed.box_length_x_m", b.box_length_x_m(), "box edge length in x, m");
  c.positive("bed.box_length_y_m", b.box_length_y_m(), "box edge length in y, m");
  c.positive("bed.box_height_m", b.box_height_m(), "box height, m");
  c.in_open_closed("bed.top_layer_height_m", b.top_layer_height_m(), 0, b.box_height_m(), "trim height, m, up to box_height_m");
  c.in_half_open("bed.precompression_m", b.precompression_m(), 0, b.top_layer_height_m(),
                 "pre-compression travel, m, below top_layer_height_m");
  if (b.precompression_m() > 0) c.positive("bed.compression_speed_m_s", b.compression_speed_m_s(), "compression plate speed, m/s");
  c.in_open_closed("bed.fill_height_m", b.fill_height_m(), 0, b.box_height_m(), "insertion region height, m, up to box_height_m");
  c.non_negative("bed.settle_max_time_s", b.settle_max_time_s(), "settle time limit, s");
  c.non_negative("bed.settle_ke_per_particle_j", b.settle_ke_per_particle_j(), "settle kinetic-energy threshold, J");
  c.in_half_open("bed.rest_balance_tolerance", b.rest_balance_tolerance(), 0, 1,
                 "rest criterion: |floor + side walls - weight| / weight (0 = 0.01)");
  c.in_open_closed("bed.porosity_region_fraction", b.porosity_region_fraction(), 0, 1, "fraction of the box width");
  for (int i = 0; i < b.layers_size(); ++i) {
    const std::string p = "bed.layers[" + std::to_string(i) + "].";
    const auto& l = b.layers(i);
    c.positive(p + "thickness_m", l.thickness_m(), "layer thickness, m");
    c.non_negative(p + "precompression_m", l.precompression_m(), "layer pre-compression, m");
    if (l.has_material()) check_material(c, l.material(), p + "material.");
    if (l.has_particle()) check_particle(l.particle(), p + "particle.");
  }

  const auto& v = s.bevameter();
  const double box_min = std::min(b.box_length_x_m(), b.box_length_y_m());
  c.in_open_closed("bevameter.diameter_m", v.diameter_m(), 0, box_min, "plate diameter, m, at most the box width");
  c.positive("bevameter.speed_m_s", v.speed_m_s(), "penetration speed, m/s");
  c.positive("bevameter.duration_s", v.duration_s(), "penetration time, s");
  c.non_negative("bevameter.setup_time_s", v.setup_time_s(), "setup stage time, s");
  c.in_open_closed("bevameter.save_interval_s", v.save_interval_s(), 0, v.duration_s(), "trace sampling interval, s, up to duration_s");
  c.positive("bevameter.plate_thickness_m", v.plate_thickness_m(), "plate thickness, m");
  c.non_negative("bevameter.start_gap_m", v.start_gap_m(), "initial gap above the bed, m");
  for (int i = 0; i < v.unload_at_sinkage_m_size(); ++i)
    c.positive("bevameter.unload_at_sinkage_m[" + std::to_string(i) + "]", v.unload_at_sinkage_m(i), "unload sinkage, m");
  c.in_half_open("bevameter.unload_fraction", v.unload_fraction(), 0, 1, "fraction of the force to unload to");

  const auto& n = s.numerics();
  c.non_negative("numerics.time_step_s", n.time_step_s(), "explicit time step, s (0 = use rayleigh_fraction)");
  c.non_negative("numerics.rayleigh_fraction", n.rayleigh_fraction(), "fraction of the Rayleigh time step");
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
  if (n.penetration_rayleigh_fraction() < 0 || n.penetration_rayleigh_fraction() > kMaxRayleighFraction)
    c.fail("numerics.penetration_rayleigh_fraction", n.penetration_rayleigh_fraction(),
           "in [0, " + num(kMaxRayleighFraction) + "] (0 = the bed's step; stability limit)");
  if (n.threads() < 0) c.fail("numerics.threads", n.threads(), ">= 0 (0 = all cores)");
  c.positive("numerics.skin_m", n.skin_m(), "neighbour-list skin, m");
  c.in_closed("numerics.max_overlap_fraction", n.max_overlap_fraction(), 0, 2,
              "instability bound, overlap / radius (0 = 1.5; PHYSICS.md 3.8)");
}

}  // namespace soilsweep::spec
