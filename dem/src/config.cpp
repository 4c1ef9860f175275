// Config checks, Rayleigh time and the stability limit.
//
// validate() asserts the engine's own invariants for callers that fill a Config directly (tests,
// benchmarks). The ranges a user sees are the spec's (proto/spec/ranges.cpp, checked before a
// SimSpec becomes a Config); every check here must be implied by them (the same range, or a weaker one
// such as eepa.slope_exponent > 0 against the spec's [1, 2]), never stricter, so that a spec the
// validator accepts is never refused here.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {
namespace {

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw Error(field + ": " + what);
}

double smallest_radius(const ParticleTemplate& p) {
  const double lo = p.size.sd > 0 ? std::max(p.size.min, 0.0) : p.size.mean;
  return p.sphere_radius_m * lo;
}

void check_material(const Material& m, const std::string& f) {
  require(m.density_kg_m3 > 0, f + ".density_kg_m3", "must be > 0");
  require(m.shear_modulus_pa > 0, f + ".shear_modulus_pa", "must be > 0");
  require(m.poisson_ratio > -1 && m.poisson_ratio < 0.5, f + ".poisson_ratio", "must be in (-1, 0.5)");
  require(m.restitution > 0 && m.restitution <= 1, f + ".restitution", "must be in (0, 1]");
  require(m.static_friction >= 0, f + ".static_friction", "must be >= 0");
  require(m.rolling_friction >= 0, f + ".rolling_friction", "must be >= 0");
  if (m.contact_law == ContactLaw::Eepa) {
    const auto& e = m.eepa;
    require(e.pull_off_force_n <= 0, f + ".eepa.pull_off_force_n", "must be <= 0 (attractive)");
    require(e.surface_energy_j_m2 >= 0, f + ".eepa.surface_energy_j_m2", "must be >= 0");
    require(e.plasticity_ratio >= 0 && e.plasticity_ratio < 1, f + ".eepa.plasticity_ratio", "must be in [0, 1)");
    require(e.slope_exponent > 0, f + ".eepa.slope_exponent", "must be > 0");
    require(e.tensile_exponent > 0, f + ".eepa.tensile_exponent", "must be > 0");
    require(e.tangential_stiffness_multiplier > 0, f + ".eepa.tangential_stiffness_multiplier", "must be > 0");
    require(e.k1_rule != K1Rule::User || e.k1_user > 0, f + ".eepa.k1_user", "must be > 0 with k1_rule User");
  }
}

void check_particle(const ParticleTemplate& p, const std::string& f) {
  require(p.sphere_radius_m > 0, f + ".sphere_radius_m", "must be > 0");
  require(p.sphere_spacing_m >= 0, f + ".sphere_spacing_m", "must be >= 0");
  require(p.size.mean > 0, f + ".size.mean", "must be > 0");
  require(p.size.sd >= 0, f + ".size.sd", "must be >= 0");
  if (p.size.sd > 0) {
    require(p.size.min > 0 && p.size.min < p.size.max, f + ".size", "needs 0 < min < max");
    require(p.size.mean + 3 * p.size.sd > p.size.min && p.size.mean - 3 * p.size.sd < p.size.max, f + ".size",
            "caps exclude almost all of the distribution");
  }
}

}  // namespace

double rayleigh_time(double r, const Material& m) {
  return rayleigh_time_s(r, m.density_kg_m3, m.shear_modulus_pa, m.poisson_ratio);
}

namespace {
double cg_scale(const Config& cfg) { return cfg.coarse_graining_scale > 0 ? cfg.coarse_graining_scale : 1.0; }

void scale_particle(ParticleTemplate& p, double s) {
  p.sphere_radius_m *= s;
  p.sphere_spacing_m *= s;  // 0 (= radius) stays 0
}
void scale_material(Material& m, double s) {
  m.eepa.pull_off_force_n *= s * s;   // adhesive force with the square of size (Thakur et al. 2015)
  m.eepa.surface_energy_j_m2 *= s;    // Delta-gamma a ~ Delta-gamma s: the adhesive force then goes as s^2
}
}  // namespace

Config coarse_grained(const Config& in) {
  const double s = cg_scale(in);
  Config c = in;
  c.coarse_graining_scale = 1.0;
  c.coarse_graining_keep_bond_number = false;
  if (s == 1.0) return c;
  if (in.coarse_graining_keep_bond_number) c.deposition_adhesion_factor *= s;  // Bond |f0| / (m g) of the fine bed
  scale_particle(c.particle, s);
  scale_material(c.material, s);
  for (auto& l : c.bed.layers) {
    if (l.particle) scale_particle(*l.particle, s);
    if (l.material) scale_material(*l.material, s);
  }
  c.wall.pull_off_force_n *= s * s;
  c.numerics.skin_m *= s;
  c.bed.settle_ke_per_particle_j *= s * s * s;  // particle mass goes as s^3
  if (c.bed.particle_count > 0)
    c.bed.particle_count = std::max<std::int64_t>(1, std::llround(static_cast<double>(c.bed.particle_count) / (s * s * s)));
  return c;
}

double smallest_sphere_radius(const Config& cfg) {
  double r = smallest_radius(cfg.particle);
  for (const auto& l : cfg.bed.layers)
    if (l.particle) r = std::min(r, smallest_radius(*l.particle));
  return r * cg_scale(cfg);
}

double max_stable_time_step(const Config& cfg) {
  const double s = cg_scale(cfg);
  double t = rayleigh_time(s * smallest_radius(cfg.particle), cfg.material);
  for (const auto& l : cfg.bed.layers) {
    const Material& m = l.material ? *l.material : cfg.material;
    const ParticleTemplate& p = l.particle ? *l.particle : cfg.particle;
    t = std::min(t, rayleigh_time(s * smallest_radius(p), m));
  }
  return kMaxRayleighFraction * t;
}

namespace {
// A stage's own step: `fraction` x Rayleigh time, or the bed's step for 0.
double stage_time_step(const Config& cfg, double fraction) {
  return fraction > 0 ? fraction * 2.0 * max_stable_time_step(cfg) : time_step(cfg);
}
}  // namespace

double penetration_time_step(const Config& cfg) {
  return stage_time_step(cfg, cfg.numerics.penetration_rayleigh_fraction);
}

double precompression_time_step(const Config& cfg) {
  return stage_time_step(cfg, cfg.numerics.precompression_rayleigh_fraction);
}

double time_step(const Config& cfg) {
  if (cfg.numerics.time_step_s > 0) return cfg.numerics.time_step_s;
  return cfg.numerics.rayleigh_fraction * 2.0 * max_stable_time_step(cfg);
}

void validate(const Config& cfg) {
  check_material(cfg.material, "material");
  check_particle(cfg.particle, "particle");
  require(cfg.wall.shear_modulus_pa > 0, "wall.shear_modulus_pa", "must be > 0");
  require(cfg.wall.poisson_ratio > -1 && cfg.wall.poisson_ratio < 0.5, "wall.poisson_ratio", "must be in (-1, 0.5)");
  require(cfg.wall.pull_off_force_n <= 0, "wall.pull_off_force_n", "must be <= 0 (attractive)");
  require(cfg.coarse_graining_scale == 0 || cfg.coarse_graining_scale >= 1, "coarse_graining_scale",
          "must be >= 1 (particles s times the nominal size; 0 = 1)");
  const auto& b = cfg.bed;
  require(b.box_length_x_m > 0 && b.box_length_y_m > 0 && b.box_height_m > 0, "bed.box_length", "must be > 0");
  require(b.top_layer_height_m > 0 && b.top_layer_height_m <= b.box_height_m, "bed.top_layer_height_m",
          "must be in (0, box_height_m]");
  require(b.precompression_m >= 0 && b.precompression_m < b.top_layer_height_m, "bed.precompression_m",
          "must be in [0, top_layer_height_m)");
  require(b.precompression_m == 0 || b.compression_speed_m_s > 0, "bed.compression_speed_m_s", "must be > 0");
  // >= 0 as the spec's table (proto/spec/ranges.cpp): a rest stage ends at its time limit, at rest or not.
  require(b.settle_max_time_s >= 0, "bed.settle_max_time_s", "must be >= 0");
  require(b.settle_ke_per_particle_j >= 0, "bed.settle_ke_per_particle_j", "must be >= 0");
  require(b.rest_balance_tolerance > 0 && b.rest_balance_tolerance < 1, "bed.rest_balance_tolerance",
          "must be in (0, 1)");
  require(b.porosity_region_fraction > 0 && b.porosity_region_fraction <= 1, "bed.porosity_region_fraction",
          "must be in (0, 1]");
  require(b.porosity_samples > 0, "bed.porosity_samples", "must be > 0");
  require(b.particle_count >= 0, "bed.particle_count", "must be >= 0");
  for (std::size_t i = 0; i < b.layers.size(); ++i) {
    const std::string f = "bed.layers[" + std::to_string(i) + "]";
    require(b.layers[i].thickness_m > 0, f + ".thickness_m", "must be > 0");
    require(b.layers[i].precompression_m >= 0, f + ".precompression_m", "must be >= 0");
    if (b.layers[i].material) {
      check_material(*b.layers[i].material, f + ".material");
      require(b.layers[i].material->contact_law == cfg.material.contact_law, f + ".material.contact_law",
              "all layers must use the same contact law");
    }
    if (b.layers[i].particle) check_particle(*b.layers[i].particle, f + ".particle");
  }
  const auto& v = cfg.bevameter;
  require(v.diameter_m > 0 && v.diameter_m <= std::min(b.box_length_x_m, b.box_length_y_m), "bevameter.diameter_m",
          "must be in (0, box width]");
  require(v.speed_m_s > 0, "bevameter.speed_m_s", "must be > 0");
  require(v.duration_s > 0, "bevameter.duration_s", "must be > 0");
  require(v.save_interval_s > 0, "bevameter.save_interval_s", "must be > 0");
  require(v.plate_thickness_m > 0, "bevameter.plate_thickness_m", "must be > 0");
  require(v.start_gap_m >= 0, "bevameter.start_gap_m", "must be >= 0");
  require(v.unload_fraction >= 0 && v.unload_fraction < 1, "bevameter.unload_fraction", "must be in [0, 1)");
  const auto& n = cfg.numerics;
  require(n.time_step_s >= 0, "numerics.time_step_s", "must be >= 0");
  require(n.time_step_s > 0 || n.rayleigh_fraction > 0, "numerics.rayleigh_fraction",
          "must be > 0 when time_step_s is 0");
  require(n.threads >= 0, "numerics.threads", "must be >= 0");
  require(n.skin_m >= 0, "numerics.skin_m", "must be >= 0");
  require(n.max_overlap_fraction > 0 && n.max_overlap_fraction <= 2, "numerics.max_overlap_fraction",
          "must be in (0, 2] (instability bound, overlap / radius)");
  const double dt = time_step(cfg), lim = max_stable_time_step(cfg);
  if (dt > lim)
    throw Error("numerics.time_step_s: " + std::to_string(dt) + " s is above the stability limit " +
                std::to_string(lim) + " s (0.5 x Rayleigh time of the smallest capped sphere)");
  // the stages' own steps (stage_time_step)
  for (const auto& [field, f] : {std::pair{"numerics.penetration_rayleigh_fraction", n.penetration_rayleigh_fraction},
                                 std::pair{"numerics.precompression_rayleigh_fraction", n.precompression_rayleigh_fraction}})
    require(f >= 0 && f <= kMaxRayleighFraction, field, "must be in [0, 0.5] (0 = the bed's step; 0.5 = stability limit)");
  require(cfg.gravity_m_s2 >= 0, "gravity_m_s2", "must be >= 0");
}

}  // namespace soilsweep::dem
