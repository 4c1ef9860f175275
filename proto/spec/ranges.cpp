// The table of allowed ranges (ranges.hpp): the one place where the range of a SimSpec field and the
// words that explain it are written.
#include "soilsweep/spec/ranges.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "soilsweep/spec/spec.hpp"

namespace soilsweep::spec {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr bool kOpen = true, kClosed = false;
constexpr Scope S = Scope::SimSpec, M = Scope::Material, P = Scope::Particle;

// scope, field, lo, hi, lo_open, hi_open, what [, hi_field [, zero_allowed]]
constexpr FieldRange kRanges[] = {
    // Material (at material. and bed.layers[i].material.)
    {M, "density_kg_m3", 0, kInf, kOpen, kOpen, "particle solid density, kg/m^3"},
    {M, "shear_modulus_pa", 0, kInf, kOpen, kOpen, "shear modulus, Pa"},
    {M, "poisson_ratio", -1, 0.5, kOpen, kOpen, "Poisson ratio"},
    {M, "restitution", 0, 1, kOpen, kClosed, "coefficient of restitution"},
    {M, "static_friction", 0, kInf, kClosed, kOpen, "static friction coefficient"},
    {M, "rolling_friction", 0, kInf, kClosed, kOpen, "rolling friction coefficient"},
    {M, "eepa.pull_off_force_n", -kInf, 0, kOpen, kClosed, "constant pull-off force, N; negative = attractive"},
    {M, "eepa.surface_energy_j_m2", 0, kInf, kClosed, kOpen, "surface energy, J/m^2"},
    {M, "eepa.plasticity_ratio", 0, 1, kClosed, kOpen, "contact plasticity ratio"},
    {M, "eepa.slope_exponent", 1, 2, kClosed, kClosed, "loading/unloading exponent n"},
    {M, "eepa.tensile_exponent", 0, kInf, kOpen, kOpen, "adhesive-branch exponent chi"},
    {M, "eepa.tangential_stiffness_multiplier", 0, kInf, kOpen, kOpen, "tangential stiffness multiplier zeta"},

    // SimSpec: gravity, geometry (wall), coarse graining
    {S, "gravity_m_s2", 0, kInf, kClosed, kOpen, "gravity magnitude, m/s^2, acting along -z"},
    {S, "wall.shear_modulus_pa", 0, kInf, kOpen, kOpen, "geometry shear modulus, Pa"},
    {S, "wall.poisson_ratio", -1, 0.5, kOpen, kOpen, "geometry Poisson ratio"},
    {S, "wall.pull_off_force_n", -kInf, 0, kOpen, kClosed, "the geometry's own pull-off force, N"},
    {S, "coarse_graining_scale", 1, kInf, kClosed, kOpen, "particles s times the nominal size; 0 = 1", {}, true},
    {S, "wall.static_friction", 0, kInf, kClosed, kOpen, "particle-wall friction coefficient"},
    {S, "wall.rolling_friction", 0, kInf, kClosed, kOpen, "particle-wall rolling friction"},
    {S, "wall.restitution", 0, 1, kOpen, kClosed, "particle-wall restitution"},

    // Particle (at particle. and bed.layers[i].particle.)
    {P, "sphere_radius_m", 0, kInf, kOpen, kOpen, "component sphere radius, m"},
    {P, "sphere_spacing_m", 0, kInf, kClosed, kOpen, "centre spacing of the clump spheres, m"},
    {P, "size.mean", 0, kInf, kOpen, kOpen, "mean size scale"},
    {P, "size.sd", 0, kInf, kClosed, kOpen, "size scale standard deviation"},
    {P, "size.min", 0, kInf, kOpen, kOpen, "lower size cap"},

    // SimSpec: bed
    {S, "bed.box_length_x_m", 0, kInf, kOpen, kOpen, "box edge length in x, m"},
    {S, "bed.box_length_y_m", 0, kInf, kOpen, kOpen, "box edge length in y, m"},
    {S, "bed.box_height_m", 0, kInf, kOpen, kOpen, "box height, m"},
    {S, "bed.top_layer_height_m", 0, kInf, kOpen, kClosed, "trim height, m, up to box_height_m", "bed.box_height_m"},
    {S, "bed.precompression_m", 0, kInf, kClosed, kOpen, "pre-compression travel, m, below top_layer_height_m",
     "bed.top_layer_height_m"},
    {S, "bed.compression_speed_m_s", 0, kInf, kOpen, kOpen, "compression plate speed, m/s"},
    {S, "bed.fill_height_m", 0, kInf, kOpen, kClosed, "insertion region height, m, up to box_height_m", "bed.box_height_m"},
    {S, "bed.settle_max_time_s", 0, kInf, kClosed, kOpen, "settle time limit, s"},
    {S, "bed.settle_ke_per_particle_j", 0, kInf, kClosed, kOpen, "settle kinetic-energy threshold, J"},
    {S, "bed.rest_balance_tolerance", 0, 1, kClosed, kOpen,
     "rest criterion: |floor + side walls - weight| / weight (0 = 0.01)"},
    {S, "bed.porosity_region_fraction", 0, 1, kOpen, kClosed, "fraction of the box width"},
    {S, "bed.particle_count", 0, kInf, kClosed, kOpen, "particles to insert; 0 = enough to exceed top_layer_height_m"},
    {S, "bed.layers[i].thickness_m", 0, kInf, kOpen, kOpen, "layer thickness, m"},
    {S, "bed.layers[i].precompression_m", 0, kInf, kClosed, kOpen, "layer pre-compression, m"},

    // SimSpec: bevameter
    {S, "bevameter.diameter_m", 0, kInf, kOpen, kClosed, "plate diameter, m, at most the box width",
     "min(bed.box_length_x_m, bed.box_length_y_m)"},
    {S, "bevameter.speed_m_s", 0, kInf, kOpen, kOpen, "penetration speed, m/s"},
    {S, "bevameter.duration_s", 0, kInf, kOpen, kOpen, "penetration time, s"},
    {S, "bevameter.setup_time_s", 0, kInf, kClosed, kOpen, "setup stage time, s"},
    {S, "bevameter.save_interval_s", 0, kInf, kOpen, kClosed, "trace sampling interval, s, up to duration_s",
     "bevameter.duration_s"},
    {S, "bevameter.plate_thickness_m", 0, kInf, kOpen, kOpen, "plate thickness, m"},
    {S, "bevameter.start_gap_m", 0, kInf, kClosed, kOpen, "initial gap above the bed, m"},
    {S, "bevameter.unload_at_sinkage_m[i]", 0, kInf, kOpen, kOpen, "unload sinkage, m"},
    {S, "bevameter.unload_fraction", 0, 1, kClosed, kOpen, "fraction of the force to unload to"},

    // SimSpec: numerics (the stability limit of time_step_s / rayleigh_fraction is validate.cpp's rule)
    {S, "numerics.time_step_s", 0, kInf, kClosed, kOpen, "explicit time step, s (0 = use rayleigh_fraction)"},
    {S, "numerics.rayleigh_fraction", 0, kInf, kClosed, kOpen, "fraction of the Rayleigh time step"},
    {S, "numerics.penetration_rayleigh_fraction", 0, kMaxRayleighFraction, kClosed, kClosed,
     "0 = the bed's step; stability limit"},
    {S, "numerics.precompression_rayleigh_fraction", 0, kMaxRayleighFraction, kClosed, kClosed,
     "0 = the bed's step; stability limit"},
    {S, "numerics.threads", 0, kInf, kClosed, kOpen, "0 = all cores"},
    {S, "numerics.skin_m", 0, kInf, kOpen, kOpen, "neighbour-list skin, m"},
    {S, "numerics.max_overlap_fraction", 0, 2, kClosed, kClosed,
     "instability bound, overlap / radius (0 = 1.5; PHYSICS.md 3.8)"},
};

}  // namespace

std::string format_number(double x) {
  std::ostringstream ss;
  ss.precision(6);
  ss << x;
  return ss.str();
}

std::span<const FieldRange> field_ranges() { return kRanges; }

const FieldRange& field_range(Scope scope, std::string_view field) {
  for (const auto& r : kRanges)
    if (r.scope == scope && r.field == field) return r;
  throw std::logic_error("spec: no range for field '" + std::string(field) + "' (proto/spec/ranges.cpp)");
}

bool in_range(const FieldRange& r, double v, double hi) {
  if (r.zero_allowed && v == 0) return true;
  if (r.hi_field.empty()) hi = r.hi;
  const bool lo_ok = r.lo == -kInf || (r.lo_open ? v > r.lo : v >= r.lo);
  const bool hi_ok = hi == kInf || (r.hi_open ? v < hi : v <= hi);
  // An unbounded side still excludes infinity (and every comparison above excludes NaN).
  const bool finite_ok = (r.lo != -kInf && hi != kInf) || std::isfinite(v);
  return lo_ok && hi_ok && finite_ok;
}

std::string expected_text(const FieldRange& r, double hi) {
  if (r.hi_field.empty()) hi = r.hi;
  std::string bound;
  if (r.lo == -kInf) {
    bound = (r.hi_open ? "< " : "<= ") + format_number(hi);
  } else if (hi == kInf) {
    bound = (r.lo_open ? "> " : ">= ") + format_number(r.lo);
  } else {
    bound = std::string("in ") + (r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + format_number(hi) +
            (r.hi_open ? ")" : "]");
  }
  return bound + " (" + std::string(r.what) + ")";
}

}  // namespace soilsweep::spec
