// Engine 1.2 procedure and physics choices (docs/PHYSICS.md): every stage ends at rest, the
// pre-compression is measured from the trimmed surface, the geometry has its own (by default no)
// adhesion, large overlaps are statistics and only an instability stops a run, coarse-graining rules.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"

namespace soilsweep::dem {
namespace {

namespace v1 = soilsweep::v1;

v1::SimSpec tiny_spec() {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
  return spec::load_sim_spec("tiny");
}

const StageReport* find_stage(const Result& r, const std::string& name) {
  for (const auto& s : r.stages)
    if (s.name == name) return &s;
  return nullptr;
}

// The `tiny` bed, cohesionless, pre-compressed 0.04 m, seed 2: the case whose released bed rebounded
// 24 mm above the bed under engine 1.1 (docs/reproduction-findings.md 6).
TEST(Procedure, EveryStageEndsAtRestAndPrecompressionIsFromTheTrimmedSurface) {
  v1::SimSpec s = tiny_spec();
  s.mutable_material()->mutable_eepa()->set_pull_off_force_n(0);
  s.mutable_bed()->set_precompression_m(0.04);
  s.mutable_bevameter()->set_save_interval_s(0.0025);
  s.mutable_numerics()->set_rayleigh_fraction(0.06);
  s.mutable_numerics()->set_seed(2);
  const Config cfg = worker::to_dem_config(s);
  const Result r = run_bevameter(cfg);

  std::vector<std::string> names;
  for (const auto& st : r.stages) names.push_back(st.name);
  EXPECT_EQ(names, (std::vector<std::string>{"settle", "trim", "compress", "rest after compression", "penetrate"}));
  for (const auto& st : r.stages) {
    EXPECT_GT(st.steps, 0) << st.name;
    EXPECT_GT(st.sim_time_s, 0) << st.name;
    if (!st.rest_stage) continue;
    EXPECT_TRUE(st.at_rest) << st.name;
    EXPECT_LE(std::abs(st.balance), cfg.bed.rest_balance_tolerance) << st.name;
    EXPECT_LT(st.mean_ke_j, cfg.bed.settle_ke_per_particle_j) << st.name;
    // the balance is what it says: floor + side walls against the weight of the bed
    EXPECT_NEAR((st.floor_force_n + st.side_walls_force_n) / st.bed_weight_n - 1, st.balance, 1e-12) << st.name;
  }
  const StageReport* trim = find_stage(r, "trim");
  ASSERT_NE(trim, nullptr);
  EXPECT_NEAR(trim->bed_weight_n, r.bed_mass_kg * cfg.gravity_m_s2, 1e-9);
  EXPECT_EQ(r.base_force_after_settle_n, trim->floor_force_n);

  // Start gap: the plate meets the bed within its 5 mm start gap plus one sphere radius (engine 1.1:
  // 24.4 mm of travel, the bed was still in flight).
  const double gap = cfg.bevameter.start_gap_m, radius = cfg.particle.sphere_radius_m;
  double z_contact = std::numeric_limits<double>::quiet_NaN();
  for (const auto& t : r.trace)
    if (t.force_n > 0) {
      EXPECT_LT(r.trace.front().plate_z_m - t.plate_z_m, gap + radius);
      z_contact = t.plate_z_m;
      break;
    }
  ASSERT_TRUE(std::isfinite(z_contact)) << "the plate never touched the bed";
  // From the trimmed surface: the compression plate goes down to 0.12 - 0.04 = 0.08 m (to within one
  // step of its travel). Measured from the highest grain (engine 1.1: top 0.140 m) it stopped near 0.100 m.
  const StageReport* c = find_stage(r, "compress");
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->plate_lowest_z_m, cfg.bed.top_layer_height_m - cfg.bed.precompression_m,
              cfg.bed.compression_speed_m_s * r.dt_s);
  // The released cohesionless bed springs back (elastic overlaps up to ~0.8 r recover), but stays below
  // the trimmed surface.
  EXPECT_LT(z_contact, cfg.bed.top_layer_height_m);
  // Withdrawal: at least the 0.01 s clear of the bed (the early end is tested below).
  EXPECT_GE(c->withdraw_m, 0.01 * cfg.bed.compression_speed_m_s);

  // Overlap statistics: p99 <= max <= the instability bound, and compression raises the overlaps.
  const StageReport* settle = find_stage(r, "settle");
  const StageReport* comp = find_stage(r, "compress");
  for (const auto& st : r.stages) {
    EXPECT_GT(st.p99_overlap_fraction, 0) << st.name;
    EXPECT_LE(st.p99_overlap_fraction, st.max_overlap_fraction) << st.name;
    EXPECT_LE(st.max_overlap_fraction, cfg.numerics.max_overlap_fraction) << st.name;
  }
  EXPECT_GT(comp->p99_overlap_fraction, settle->p99_overlap_fraction);
  EXPECT_GT(comp->max_overlap_fraction, settle->max_overlap_fraction);
}

// Withdrawal (engine 1.3): the compression plate rises until it has been clear of the bed for 0.01 s,
// then leaves; engine 1.2 took it back to its start height (above the trimmed surface) first. At
// 0.1 m/s the released tiny bed springs back and holds to the plate for ~15 mm (the normal damping of
// the separating contacts pulls: -14 N at most), and the plate is clear below the trimmed surface.
TEST(Procedure, CompressionPlateLeavesOnceClearOfTheBed) {
  v1::SimSpec s = tiny_spec();
  s.mutable_material()->mutable_eepa()->set_pull_off_force_n(0);
  s.mutable_bed()->set_precompression_m(0.04);
  s.mutable_bed()->set_compression_speed_m_s(0.1);
  s.mutable_bevameter()->set_duration_s(0.05);
  s.mutable_numerics()->set_rayleigh_fraction(0.06);
  s.mutable_numerics()->set_seed(2);
  const Config cfg = worker::to_dem_config(s);
  const Result r = run_bevameter(cfg);
  const StageReport* c = find_stage(r, "compress");
  ASSERT_NE(c, nullptr);
  const double surface = cfg.bed.top_layer_height_m;
  EXPECT_NEAR(c->plate_lowest_z_m, surface - cfg.bed.precompression_m, cfg.bed.compression_speed_m_s * r.dt_s);
  EXPECT_GE(c->withdraw_m, 0.01 * cfg.bed.compression_speed_m_s);  // the spring-back and 0.01 s clear
  EXPECT_LT(c->plate_lowest_z_m + c->withdraw_m, surface);           // left below the trimmed surface
  const StageReport* rest = find_stage(r, "rest after compression");
  ASSERT_NE(rest, nullptr);
  EXPECT_TRUE(rest->at_rest);
}

// Engine 1.4: the sinkage origin is the plate's height at the first step it touches the bed, whatever
// the save interval: two runs of one bed (the save interval does not change the trajectory) sampled
// every 0.01 s and every 0.0037 s put it at the same height, and the first saved sample with a force
// lies within one sample's travel below it. (Engine 1.3 took the plate's height at the first touching
// sample: the origins differed by up to speed x save_interval = 1 mm.)
TEST(Procedure, SinkageOriginIsTheFirstTouchingStepNotTheFirstSample) {
  double origin[2] = {0, 0};
  const double intervals[2] = {0.01, 0.0037};
  for (int k = 0; k < 2; ++k) {
    v1::SimSpec s = tiny_spec();
    s.mutable_bevameter()->set_duration_s(0.08);
    s.mutable_bevameter()->set_save_interval_s(intervals[k]);
    const Config cfg = worker::to_dem_config(s);
    const Result r = run_bevameter(cfg);
    const TraceSample* first = nullptr;
    for (const auto& t : r.trace)
      if (t.force_n != 0) { first = &t; break; }
    ASSERT_NE(first, nullptr) << "the plate never touched";
    origin[k] = first->plate_z_m + first->sinkage_m;
    for (const auto& t : r.trace) {  // one origin for the whole curve
      if (t.sinkage_m > 0) {
        EXPECT_DOUBLE_EQ(t.plate_z_m + t.sinkage_m, origin[k]);
      }
    }
    EXPECT_GE(first->sinkage_m, 0.0);
    EXPECT_LT(first->sinkage_m, cfg.bevameter.speed_m_s * intervals[k] + 1e-12);
  }
  EXPECT_EQ(origin[0], origin[1]);
}

// One elastic sphere (lambda_p = 0, so the equilibrium is unique) resting on the floor under gravity:
// the overlap solves f0_wall + k1 delta^1.5 = m g with k1 = (4/3) E* sqrt(r) of the sphere-wall pair.
double resting_overlap(const WallMaterial& wall, double f0_particles) {
  WorldSettings ws;
  ws.dt = 1e-6;
  ws.law = ContactLaw::Eepa;
  World w(ws);
  Material m;
  m.contact_law = ContactLaw::Eepa;
  m.eepa.plasticity_ratio = 0;
  m.eepa.pull_off_force_n = f0_particles;
  const int mat = w.add_material(m);
  w.set_wall_material(wall);
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
  Geometry floor;
  floor.normal = {0, 0, 1};
  w.add_geometry(floor);
  w.add_body(t, 1.0, mat, {0, 0, 0.01 - 1e-7});
  w.step(50000);  // 0.05 s: hundreds of contact periods, damped by restitution 0.5
  return 0.01 - w.position(0).z;
}

double analytic_overlap(const WallMaterial& wall, double f0_wall) {
  const Material m;
  const double Ep = 2 * m.shear_modulus_pa * (1 + m.poisson_ratio);
  const double Ew = 2 * wall.shear_modulus_pa * (1 + wall.poisson_ratio);
  const double estar = 1 / ((1 - m.poisson_ratio * m.poisson_ratio) / Ep + (1 - wall.poisson_ratio * wall.poisson_ratio) / Ew);
  const double k1 = 4.0 / 3.0 * estar * std::sqrt(0.01);
  const double mg = 2500 * 4.0 / 3.0 * M_PI * 1e-6 * 9.81;
  return std::pow((mg - f0_wall) / k1, 2.0 / 3.0);
}

TEST(GeometryInteraction, NoAdhesionOnTheGeometryByDefault) {
  const WallMaterial def;
  EXPECT_FALSE(def.adhesion_same_as_particles);
  // particles with f0 = -60 N: by default the floor does not attract (a gravity-only overlap of 15 um)
  EXPECT_NEAR(resting_overlap(def, -60) / analytic_overlap(def, 0), 1.0, 1e-3);
  // engine 1.1's choice, kept as an option: the floor pulls with the particles' f0 (1.05 mm)
  WallMaterial same = def;
  same.adhesion_same_as_particles = true;
  EXPECT_NEAR(resting_overlap(same, -60) / analytic_overlap(same, -60), 1.0, 1e-3);
  // the geometry's own pull-off force
  WallMaterial own = def;
  own.pull_off_force_n = -20;
  EXPECT_NEAR(resting_overlap(own, -60) / analytic_overlap(own, -20), 1.0, 1e-3);
}

// A sphere of plastic EEPA material (lambda_p = 0.5) dropped on the floor at 1 m/s without gravity:
// against a Hertz-Mindlin geometry it rebounds at e = 0.5 (the HM damping form, PHYSICS.md 6), against
// an EEPA geometry plasticity dissipates more.
double rebound_ratio(WallLaw law) {
  WorldSettings ws;
  ws.dt = 1e-7;
  ws.gravity = {0, 0, 0};
  ws.law = ContactLaw::Eepa;
  World w(ws);
  Material m;
  m.contact_law = ContactLaw::Eepa;
  const int mat = w.add_material(m);
  WallMaterial wall;
  wall.law = law;
  w.set_wall_material(wall);
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
  Geometry floor;
  floor.normal = {0, 0, 1};
  w.add_geometry(floor);
  w.add_body(t, 1.0, mat, {0, 0, 0.0101}, {}, {0, 0, -1});
  for (int k = 0; k < 20000 && !(w.position(0).z > 0.0101); ++k) w.step(10);
  return w.velocity(0).z / 1.0;
}

TEST(GeometryInteraction, HertzMindlinGeometryIsElastic) {
  EXPECT_NEAR(rebound_ratio(WallLaw::HertzMindlin), 0.5, 0.01);  // verify case 2's accuracy is 3e-4
  EXPECT_LT(rebound_ratio(WallLaw::AsParticles), 0.45);
}

// Two spheres driven into each other far beyond any physical state: the instability bound stops the
// run and says what happened; a large but physical overlap (0.95 r) does not.
TEST(OverlapGuard, OnlyAnInstabilityStopsARun) {
  auto collide = [](double speed, double bound) {
    WorldSettings ws;
    ws.dt = 1e-6;
    ws.gravity = {0, 0, 0};
    ws.max_overlap_fraction = bound;
    World w(ws);
    const int mat = w.add_material(Material{});
    const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
    w.add_body(t, 1.0, mat, {-0.0101, 0, 0}, {}, {speed, 0, 0});
    w.add_body(t, 1.0, mat, {0.0101, 0, 0}, {}, {-speed, 0, 0});
    double peak = 0;
    for (int k = 0; k < 2000; ++k) {
      w.step(1);
      peak = std::max(peak, w.stats().max_overlap_fraction);
    }
    return peak;
  };
  // Hertz with E* = 6.7 MPa: an approach at 2 x 20 m/s compresses the pair to ~r and rebounds
  const double peak = collide(20, 1.5);
  EXPECT_GT(peak, 0.9);  // engine 1.1 stopped here
  EXPECT_LT(peak, 1.5);
  try {
    collide(20, 0.5);
    FAIL() << "an overlap beyond the bound did not stop the run";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("instability at step"), std::string::npos) << m;
    EXPECT_NE(m.find("beyond the physical bound 0.5"), std::string::npos) << m;
  }
}

TEST(CoarseGraining, ScalesByThakurRules) {
  Config c;
  c.material.contact_law = ContactLaw::Eepa;
  c.material.eepa.pull_off_force_n = -60;
  c.material.eepa.surface_energy_j_m2 = 2;
  c.particle.sphere_radius_m = 0.01;
  c.particle.sphere_spacing_m = 0.01;
  c.particle.size = {1.0, 0.1, 0.75, 1.25};
  c.wall.pull_off_force_n = -4;
  c.numerics.skin_m = 0.002;
  c.bed.settle_ke_per_particle_j = 1e-6;
  c.bed.particle_count = 8000;
  Layer L;
  L.thickness_m = 0.1;
  L.material = c.material;
  L.material->eepa.pull_off_force_n = -20;
  L.particle = c.particle;
  c.bed.layers.push_back(L);
  const double dt1 = max_stable_time_step(c);
  c.coarse_graining_scale = 2.5;
  EXPECT_NEAR(max_stable_time_step(c) / dt1, 2.5, 1e-12);  // Rayleigh time linear in r
  EXPECT_NEAR(smallest_sphere_radius(c), 0.75 * 0.025, 1e-15);
  const Config g = coarse_grained(c);
  EXPECT_EQ(g.coarse_graining_scale, 1.0);
  EXPECT_NEAR(g.particle.sphere_radius_m, 0.025, 1e-15);
  EXPECT_NEAR(g.particle.sphere_spacing_m, 0.025, 1e-15);
  EXPECT_NEAR(g.material.eepa.pull_off_force_n, -60 * 6.25, 1e-9);
  EXPECT_NEAR(g.material.eepa.surface_energy_j_m2, 5, 1e-12);
  EXPECT_NEAR(g.bed.layers[0].material->eepa.pull_off_force_n, -125, 1e-9);
  EXPECT_NEAR(g.bed.layers[0].particle->sphere_radius_m, 0.025, 1e-15);
  EXPECT_NEAR(g.wall.pull_off_force_n, -25, 1e-12);
  EXPECT_NEAR(g.numerics.skin_m, 0.005, 1e-15);
  EXPECT_NEAR(g.bed.settle_ke_per_particle_j, 1e-6 * 15.625, 1e-18);
  EXPECT_EQ(g.bed.particle_count, 512);
  // unchanged: moduli, density, friction, box, plate
  EXPECT_EQ(g.material.shear_modulus_pa, c.material.shear_modulus_pa);
  EXPECT_EQ(g.material.density_kg_m3, c.material.density_kg_m3);
  EXPECT_EQ(g.bed.box_length_x_m, c.bed.box_length_x_m);
  EXPECT_EQ(g.bevameter.diameter_m, c.bevameter.diameter_m);
  EXPECT_NEAR(max_stable_time_step(g) / max_stable_time_step(c), 1.0, 1e-14);
  c.coarse_graining_scale = 0.5;
  EXPECT_THROW(validate(c), Error);
}

// Deposition at the fine bed's Bond number (docs/coarse-graining.md): off by default; on, the engine's
// config carries a deposition factor s on the adhesion (f0 x s^3 while a layer is built), and the
// f0 of the compression and penetration stays the s^2 rule's.
TEST(CoarseGraining, KeepBondNumberScalesTheDepositionAdhesionOnly) {
  Config c;
  c.material.contact_law = ContactLaw::Eepa;
  c.material.eepa.pull_off_force_n = -60;
  c.particle.sphere_radius_m = 0.01;
  c.particle.sphere_spacing_m = 0.01;
  c.coarse_graining_scale = 2;
  EXPECT_EQ(coarse_grained(c).deposition_adhesion_factor, 1.0);
  c.coarse_graining_keep_bond_number = true;
  const Config g = coarse_grained(c);
  EXPECT_EQ(g.deposition_adhesion_factor, 2.0);
  EXPECT_FALSE(g.coarse_graining_keep_bond_number);
  EXPECT_NEAR(g.material.eepa.pull_off_force_n, -240, 1e-9);  // the s^2 rule after the trim
  // deposition: f0 x s^2 x s = x s^3, so |f0| / (m g) is the fine bed's (m x s^3)
  EXPECT_NEAR(g.material.eepa.pull_off_force_n * g.deposition_adhesion_factor, -60 * 8.0, 1e-9);
  c.coarse_graining_scale = 1;
  EXPECT_EQ(coarse_grained(c).deposition_adhesion_factor, 1.0);
  // the spec field reaches the engine's config
  v1::SimSpec s = tiny_spec();
  s.set_coarse_graining_scale(2);
  EXPECT_FALSE(worker::to_dem_config(s).coarse_graining_keep_bond_number);
  s.set_coarse_graining_keep_bond_number(true);
  EXPECT_EQ(coarse_grained(worker::to_dem_config(s)).deposition_adhesion_factor, 2.0);
}

}  // namespace
}  // namespace soilsweep::dem
