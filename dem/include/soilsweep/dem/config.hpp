#pragma once
// The one plain configuration struct of the DEM engine. SI units everywhere; every field has its
// unit and default in the comment. Built from a SimSpec only in worker/src/sim_config.cpp
// (soilsweep::worker::to_dem_config); tests and benchmarks may fill it directly.
// The open modelling choices of PHYSICS.md section 14 are fields here, each defaulting to the
// recommended choice.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "soilsweep/dem/rayleigh.hpp"  // rayleigh_time_s, kMaxRayleighFraction

namespace soilsweep::dem {

enum class ContactLaw { HertzMindlin, Eepa };
// PHYSICS.md 3.6: (B) HmStiffness c_n = 2 sqrt(5/6)|beta| sqrt(S_n m*), (A) ConstantK1 2|beta| sqrt(m* k1).
enum class NormalDamping { HmStiffness, ConstantK1 };
// PHYSICS.md 4 / 14#4: k_t = zeta n k1 d^(n-1) | zeta k1 d^(n-1) | 8 G* sqrt(R* d) (zeta ignored).
enum class TangentialStiffness { ZetaTangent, ZetaSecant, Mindlin };
// PHYSICS.md 14#5: |F_t| <= mu |F_n|  or  |F_t| <= mu max(0, F_n - f0).
enum class CoulombLimit { TotalNormal, ExcludingPullOff };
// PHYSICS.md 14#1/#2: k1 = (4/3)E* sqrt(R*) (Hertz, n = 1.5), 2 E* R* (linear, n = 1), or k1_user.
enum class K1Rule { Elastic, User };
// PHYSICS.md 14#8: delta_min under the adhesion cap: (1/2)^(1/n) delta_p (self-consistent) or delta_p/2.
enum class DeltaMinCap { SelfConsistent, HalfDeltaP };
enum class Shape { SingleSphere, TripleSphere };

// EEPA parameters (paper Table 3 defaults).
struct EepaParams {
  double pull_off_force_n = 0.0;          // f0 <= 0 N (attractive); paper 0 .. -60
  double surface_energy_j_m2 = 0.0;       // delta-gamma >= 0 J/m^2; paper 0
  double plasticity_ratio = 0.5;          // lambda_p in [0, 1); k2 = k1 / (1 - lambda_p)
  double slope_exponent = 1.5;            // n (loading/unloading), > 0
  double tensile_exponent = 1.5;          // chi (adhesive branch), > 0
  double tangential_stiffness_multiplier = 2.0 / 3.0;  // zeta, > 0
  K1Rule k1_rule = K1Rule::Elastic;       // Elastic: Hertz for n = 1.5, 2E*R* for n = 1, Hertz-like otherwise
  double k1_user = 0.0;                   // N/m^n, used with K1Rule::User
  DeltaMinCap delta_min_cap = DeltaMinCap::SelfConsistent;
};

// Particle material and the particle-particle interaction.
struct Material {
  double density_kg_m3 = 2500.0;
  double shear_modulus_pa = 5e6;
  double poisson_ratio = 0.25;
  double restitution = 0.5;               // (0, 1]; 1 = no damping
  double static_friction = 0.5;           // Coulomb coefficient, >= 0
  double rolling_friction = 0.0;          // EDEM standard (constant directional torque), >= 0
  ContactLaw contact_law = ContactLaw::HertzMindlin;
  EepaParams eepa;                        // used when contact_law == Eepa
  NormalDamping normal_damping = NormalDamping::HmStiffness;
  TangentialStiffness tangential_stiffness = TangentialStiffness::ZetaTangent;  // EEPA only; HM uses Mindlin
  CoulombLimit coulomb_limit = CoulombLimit::TotalNormal;
};

// Geometry (box walls, compression plate, bevameter) material and the particle-geometry interaction.
// PHYSICS.md 14#14: normal law of particle-geometry contacts.
enum class WallLaw { AsParticles, HertzMindlin };
struct WallMaterial {
  double shear_modulus_pa = 7e10;         // steel-like
  double poisson_ratio = 0.3;
  bool same_as_particles = true;          // true: restitution and frictions from the particle Material
  double static_friction = 0.5;           // used when !same_as_particles
  double rolling_friction = 0.0;
  double restitution = 0.5;
  // Adhesion of the geometry (engine 1.2): by default plates and walls are not adhesive; the
  // particles' f0 and surface energy stay particle-particle properties, as the paper gives them.
  bool adhesion_same_as_particles = false; // true: f0 and surface energy from the particle Material (engine 1.1)
  double pull_off_force_n = 0.0;          // the geometry's own f0 <= 0 N, used when !adhesion_same_as_particles
  WallLaw law = WallLaw::AsParticles;     // HertzMindlin: elastic, no adhesion, Mindlin tangential stiffness
};

// Size distribution of the scale factor s on all lengths (PHYSICS.md 8.3): normal(mean, sd),
// redrawn while outside [min, max] (truncated, not clamped). sd = 0: every particle has s = mean.
struct SizeDistribution {
  double mean = 1.0;
  double sd = 0.0;
  double min = 0.75;
  double max = 1.25;
};

struct ParticleTemplate {
  Shape shape = Shape::TripleSphere;
  double sphere_radius_m = 0.01;          // component sphere radius at scale 1
  double sphere_spacing_m = 0.0;          // neighbour centre distance; 0 = sphere_radius_m (PHYSICS.md 8.1)
  SizeDistribution size;
};

// One layer of a layered bed, bottom up. Unset optionals take the Config's material / particle.
struct Layer {
  double thickness_m = 0.0;               // settled thickness targeted by the fill of this layer
  std::optional<Material> material;
  std::optional<ParticleTemplate> particle;
  double precompression_m = 0.0;          // compression plate travel after this layer settled (0 = none)
};

struct Bed {
  double box_length_x_m = 1.2;
  double box_length_y_m = 1.2;
  double box_height_m = 1.2;              // side walls are planes; particles above it are still confined
  double top_layer_height_m = 0.8;        // trim: particles whose centre of mass is above are deleted
  double precompression_m = 0.0;          // compression plate travel below the trimmed surface, m
  double compression_speed_m_s = 0.5;     // compression plate speed, down and up
  double fill_height_m = 1.2;             // insertion region height; raised (with a log line) when too small
  double settle_max_time_s = 1.0;         // settle stage time limit
  double settle_ke_per_particle_j = 1e-6; // rest: mean KE per particle below this, J
  double rest_balance_tolerance = 0.01;   // rest: |floor + side walls - weight| / weight below this
  std::int64_t particle_count = 0;        // 0 = enough to exceed top_layer_height after settling
  double porosity_region_fraction = 0.5;  // porosity region: central cylinder, diameter = fraction * min(Lx, Ly)
  std::int64_t porosity_samples = 200000; // Monte-Carlo points for the union-volume porosity
  std::vector<Layer> layers;              // empty = one homogeneous layer up to top_layer_height
};

struct Bevameter {
  double diameter_m = 0.4;
  double speed_m_s = 0.025;
  double duration_s = 10.0;               // penetration time
  double setup_time_s = 1.5;              // informational: the paper's setup budget (the stages end on their own)
  double save_interval_s = 0.01;          // trace sampling
  double plate_thickness_m = 0.02;        // disc thickness; face, side and rim are contact surfaces
  double start_gap_m = 0.005;             // plate bottom starts this far above the highest sphere under it
  std::vector<double> unload_at_sinkage_m;  // optional unload-reload cycles at these sinkages
  double unload_fraction = 0.0;           // unload until the force falls to this fraction of the peak
};

// Storage precision of the engine's state (numerics.precision, issue 22 item 1). Double: every
// state array in double (the engine's results bit for bit as before the option). Mixed: the
// per-contact history (tangential spring, EEPA's plastic overlap and its slot) and the sphere records
// of the force loop (SphereKin: centre velocity, spin, mass, 1/I; SphereAcc: force and torque sums)
// are stored in float and widened to double for all arithmetic; positions, the body arrays (clumps'
// state, lean bodies' angular momentum) and the geometry sums stay double. A lean sphere's velocity
// is integrated on its float record within a step() call (rounded once per step).
enum class Precision { Double, Mixed };
// The command-line spelling of a precision ("double", "mixed"; the spec's is DOUBLE, MIXED).
inline const char* precision_name(Precision p) { return p == Precision::Mixed ? "mixed" : "double"; }
// false (p unchanged) for any other word
inline bool parse_precision(std::string_view s, Precision& p) {
  if (s != "double" && s != "mixed") return false;
  p = s == "mixed" ? Precision::Mixed : Precision::Double;
  return true;
}

struct Numerics {
  double time_step_s = 0.0;               // 0 = rayleigh_fraction * Rayleigh time
  double rayleigh_fraction = 0.2;         // of the Rayleigh time of the smallest capped sphere
  int threads = 1;                        // OpenMP threads; 0 = all cores
  std::uint64_t seed = 1;                 // fill positions, orientations, sizes, porosity samples
  double skin_m = 0.0;                    // neighbour-list skin; 0 = 0.1 * smallest sphere radius
  double max_overlap_fraction = 1.5;      // instability bound: stop when a contact's overlap / radius exceeds
                                          // this (PHYSICS.md 3.8: overlaps up to ~r are physics at E* ~ p)
  double max_speed_m_s = 50.0;            // blow-up guard: stop when a particle is faster than this
  // Time step of the penetration stage as a fraction of the Rayleigh time; 0 = the bed's step. The
  // bed (and its reuse key) keeps the preparation step; the plate stage may take a larger one.
  double penetration_rayleigh_fraction = 0.0;
  // The same for the bed's pre-compression and the rest after it (a lower layer's pre-compression is part
  // of the settled bed and keeps the bed's step; the stored pre-compressed bed goes back to the bed's
  // step); 0 = the bed's step.
  double precompression_rayleigh_fraction = 0.0;
  Precision precision = Precision::Double;
  // The plate stage's precision: Mixed switches a Double world to mixed precision when the plate stage
  // begins (World::set_precision: as a double bed restored into a mixed world), so a bed library of
  // double beds serves it; Double = `precision`. Not part of the bed keys.
  Precision penetration_precision = Precision::Double;
};

struct Output {
  std::string vtk_dir;                    // empty = no VTK frames
  int vtk_every = 0;                      // a frame every this many save intervals (0 = none)
};

struct Config {
  double gravity_m_s2 = 9.81;             // magnitude, acting along -z
  // Coarse-graining scale s >= 1 (PHYSICS.md 13.1): the fields below are the nominal (fine) values;
  // run_bevameter runs coarse_grained(cfg): radii, spacings, skin x s, f0 x s^2, surface energy x s,
  // settle KE threshold x s^3, fixed particle counts / s^3.
  double coarse_graining_scale = 1.0;
  // With s > 1: fill and settle each layer at the fine bed's Bond number (coarse_grained sets
  // deposition_adhesion_factor = s: f0 and surface energy x s more while a layer is built).
  bool coarse_graining_keep_bond_number = false;
  // Factor on every material's f0 and surface energy while a layer fills and settles; 1 = none. Set
  // by coarse_grained (keep the Bond number), or directly by a test.
  double deposition_adhesion_factor = 1.0;
  Material material;
  WallMaterial wall;
  ParticleTemplate particle;
  Bed bed;
  Bevameter bevameter;
  Numerics numerics;
  Output output;
};

// The config the engine runs for cfg's coarse-graining scale (PHYSICS.md 13.1); its scale is 1.
Config coarse_grained(const Config& cfg);

// Rayleigh time (PHYSICS.md 7) of a sphere of radius r: pi r sqrt(rho/G) / (0.1631 nu + 0.8766)
// (the formula: rayleigh_time_s in rayleigh.hpp, shared with the spec validator).
double rayleigh_time(double radius_m, const Material& m);
// The smallest component-sphere radius any particle of cfg can have (capped distribution, coarse-
// graining scale applied).
double smallest_sphere_radius(const Config& cfg);
// Stability limit used by the engine: dt must not exceed kMaxRayleighFraction (0.5, rayleigh.hpp) x
// Rayleigh time of the smallest capped sphere (over all layer materials).
double max_stable_time_step(const Config& cfg);
// The time step a run of cfg uses (given, or fraction of the Rayleigh time).
double time_step(const Config& cfg);
// The step of the penetration stage: penetration_rayleigh_fraction x Rayleigh time, or time_step().
double penetration_time_step(const Config& cfg);
// The step of the pre-compression and its rest: precompression_rayleigh_fraction x Rayleigh time, or time_step().
double precompression_time_step(const Config& cfg);
// Throws dem::Error naming the field when cfg cannot be run (including dt above the limit).
void validate(const Config& cfg);

}  // namespace soilsweep::dem
