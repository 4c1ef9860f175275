// SimSpec (protobuf) -> dem::Config (plain struct).
#include "soilsweep/worker/sim_config.hpp"

namespace soilsweep::worker {
namespace {

namespace v1 = soilsweep::v1;

double or_default(double v, double d) { return v != 0 ? v : d; }

dem::Material material(const v1::Material& m) {
  dem::Material o;
  o.density_kg_m3 = m.density_kg_m3();
  o.shear_modulus_pa = m.shear_modulus_pa();
  o.poisson_ratio = m.poisson_ratio();
  o.restitution = m.restitution();
  o.static_friction = m.static_friction();
  o.rolling_friction = m.rolling_friction();
  o.contact_law = m.contact_law() == v1::EEPA ? dem::ContactLaw::Eepa : dem::ContactLaw::HertzMindlin;
  const auto& e = m.eepa();
  o.eepa.pull_off_force_n = e.pull_off_force_n();
  o.eepa.surface_energy_j_m2 = e.surface_energy_j_m2();
  o.eepa.plasticity_ratio = e.plasticity_ratio();
  o.eepa.slope_exponent = or_default(e.slope_exponent(), 1.5);
  o.eepa.tensile_exponent = or_default(e.tensile_exponent(), 1.5);
  o.eepa.tangential_stiffness_multiplier = or_default(e.tangential_stiffness_multiplier(), 2.0 / 3.0);
  o.eepa.k1_rule = e.k1_user_n_m_pow_n() > 0 ? dem::K1Rule::User : dem::K1Rule::Elastic;
  o.eepa.k1_user = e.k1_user_n_m_pow_n();
  o.eepa.delta_min_cap = e.delta_min_cap() == v1::HALF_DELTA_P ? dem::DeltaMinCap::HalfDeltaP
                                                                 : dem::DeltaMinCap::SelfConsistent;
  o.normal_damping = m.normal_damping() == v1::CONSTANT_K1 ? dem::NormalDamping::ConstantK1
                                                            : dem::NormalDamping::HmStiffness;
  switch (m.tangential_stiffness()) {
    case v1::ZETA_SECANT: o.tangential_stiffness = dem::TangentialStiffness::ZetaSecant; break;
    case v1::MINDLIN: o.tangential_stiffness = dem::TangentialStiffness::Mindlin; break;
    default: o.tangential_stiffness = dem::TangentialStiffness::ZetaTangent; break;
  }
  o.coulomb_limit = m.coulomb_limit() == v1::EXCLUDING_PULL_OFF ? dem::CoulombLimit::ExcludingPullOff
                                                                 : dem::CoulombLimit::TotalNormal;
  return o;
}

dem::ParticleTemplate particle(const v1::Particle& p) {
  dem::ParticleTemplate o;
  o.shape = p.shape() == v1::SINGLE_SPHERE ? dem::Shape::SingleSphere : dem::Shape::TripleSphere;
  o.sphere_radius_m = p.sphere_radius_m();
  o.sphere_spacing_m = p.sphere_spacing_m();
  o.size.mean = or_default(p.size().mean(), 1.0);
  o.size.sd = p.size().sd();
  o.size.min = p.size().min();
  o.size.max = p.size().max();
  return o;
}

}  // namespace

dem::Config to_dem_config(const v1::SimSpec& s) {
  dem::Config c;
  c.gravity_m_s2 = s.gravity_m_s2();
  c.material = material(s.material());
  const auto& w = s.wall();
  c.wall.shear_modulus_pa = w.shear_modulus_pa();
  c.wall.poisson_ratio = w.poisson_ratio();
  c.wall.same_as_particles = w.same_as_particles();
  c.wall.static_friction = w.static_friction();
  c.wall.rolling_friction = w.rolling_friction();
  c.wall.restitution = w.restitution();
  c.wall.adhesion_same_as_particles = w.adhesion_same_as_particles();
  c.wall.pull_off_force_n = w.pull_off_force_n();
  c.wall.law = w.contact_law() == v1::WALL_HERTZ_MINDLIN ? dem::WallLaw::HertzMindlin : dem::WallLaw::AsParticles;
  c.coarse_graining_scale = or_default(s.coarse_graining_scale(), 1.0);
  c.coarse_graining_keep_bond_number = s.coarse_graining_keep_bond_number();
  c.particle = particle(s.particle());
  const auto& b = s.bed();
  c.bed.box_length_x_m = b.box_length_x_m();
  c.bed.box_length_y_m = b.box_length_y_m();
  c.bed.box_height_m = b.box_height_m();
  c.bed.top_layer_height_m = b.top_layer_height_m();
  c.bed.precompression_m = b.precompression_m();
  c.bed.compression_speed_m_s = b.compression_speed_m_s();
  c.bed.fill_height_m = b.fill_height_m();
  c.bed.settle_max_time_s = b.settle_max_time_s();
  c.bed.settle_ke_per_particle_j = b.settle_ke_per_particle_j();
  c.bed.rest_balance_tolerance = or_default(b.rest_balance_tolerance(), 0.01);
  c.bed.particle_count = b.particle_count();
  c.bed.porosity_region_fraction = or_default(b.porosity_region_fraction(), 0.5);
  c.bed.porosity_samples = b.porosity_samples() > 0 ? b.porosity_samples() : 200000;
  for (const auto& l : b.layers()) {
    dem::Layer o;
    o.thickness_m = l.thickness_m();
    if (l.has_material()) o.material = material(l.material());
    if (l.has_particle()) o.particle = particle(l.particle());
    o.precompression_m = l.precompression_m();
    c.bed.layers.push_back(o);
  }
  const auto& v = s.bevameter();
  c.bevameter.diameter_m = v.diameter_m();
  c.bevameter.speed_m_s = v.speed_m_s();
  c.bevameter.duration_s = v.duration_s();
  c.bevameter.setup_time_s = v.setup_time_s();
  c.bevameter.save_interval_s = v.save_interval_s();
  c.bevameter.plate_thickness_m = or_default(v.plate_thickness_m(), 0.02);
  c.bevameter.start_gap_m = v.start_gap_m();
  c.bevameter.unload_at_sinkage_m.assign(v.unload_at_sinkage_m().begin(), v.unload_at_sinkage_m().end());
  c.bevameter.unload_fraction = v.unload_fraction();
  const auto& n = s.numerics();
  c.numerics.time_step_s = n.time_step_s();
  c.numerics.rayleigh_fraction = n.rayleigh_fraction();
  c.numerics.penetration_rayleigh_fraction = n.penetration_rayleigh_fraction();
  c.numerics.precompression_rayleigh_fraction = n.precompression_rayleigh_fraction();
  c.numerics.threads = n.threads();
  c.numerics.seed = n.seed();
  c.numerics.skin_m = n.skin_m();
  c.numerics.max_overlap_fraction = or_default(n.max_overlap_fraction(), 1.5);
  c.numerics.precision = n.precision() == v1::MIXED ? dem::Precision::Mixed : dem::Precision::Double;
  c.numerics.penetration_precision = n.penetration_precision() == v1::MIXED ? dem::Precision::Mixed : dem::Precision::Double;
  return c;
}

}  // namespace soilsweep::worker
