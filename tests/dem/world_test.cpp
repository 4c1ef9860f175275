// Engine invariants: determinism, history across rebuilds and removals, the stability limit, the
// blow-up guard, rigid-body rotation, the porosity probe.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "support.hpp"

namespace soilsweep::dem {
namespace {

using test::make_bed;
using test::state_hash;

TEST(World, DeterministicForFixedSeedAndThreads) {
  for (int threads : {1, 2}) {
    World a = make_bed(threads, 0.002), b = make_bed(threads, 0.002);
    EXPECT_EQ(state_hash(a), state_hash(b)) << threads << " thread(s)";
    EXPECT_GT(a.stats().contacts + a.stats().wall_contacts, 10);
  }
}

TEST(World, ContactHistorySurvivesRebuilds) {
  // A tiny skin rebuilds the list almost every step, a large one rarely: with history carried by
  // key the contact forces, and so the trajectories, are bit-identical.
  World a = make_bed(1, 0.0002), b = make_bed(1, 0.006);
  EXPECT_GT(a.stats().rebuilds, 5 * b.stats().rebuilds);
  EXPECT_EQ(state_hash(a), state_hash(b));
}

TEST(World, ContactHistorySurvivesRemoval) {
  World a = make_bed(1, 0.002, false, 600);
  World b = make_bed(1, 0.002, true, 600);
  std::vector<char> rm(b.num_bodies(), 0);
  rm[0] = 1;
  b.remove_bodies(rm);
  a.step(600);
  b.step(600);
  ASSERT_EQ(a.num_bodies(), b.num_bodies());
  EXPECT_EQ(state_hash(a), state_hash(b));
}

// A box with lean bodies (one sphere, isotropic) and clumps together, EEPA with rolling friction:
// both integrator paths of the fused body pass and the rolling-torque limit.
World make_mixed_bed(int threads) {
  World w = test::make_box(threads, 0.002);
  const int sphere = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
  std::mt19937_64 rng(5);
  insert_random(w, 0, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 40, {0, 0, 0}, {0.12, 0.12, 0.3}, rng);
  insert_random(w, sphere, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 100, {0, 0, 0}, {0.12, 0.12, 0.3}, rng);
  return w;
}

TEST(World, OneStepCallsEqualOneLongCall) {
  // step() fuses the second half kick of a step with the next step's first; the pass at the end
  // of a call leaves the body arrays as the unfused integrator did: n calls of step(1) must give
  // the state of one step(n) bit for bit (lean spheres and clumps, EEPA, rolling friction).
  World a = make_mixed_bed(1), b = make_mixed_bed(1);
  a.step(3000);
  for (int k = 0; k < 3000; ++k) b.step(1);
  EXPECT_GT(a.stats().contacts, 50);
  EXPECT_EQ(state_hash(a), state_hash(b));
  for (std::size_t i = 0; i < a.num_bodies(); ++i) {
    ASSERT_EQ(a.force(i).z, b.force(i).z) << i;
    ASSERT_EQ(a.omega(i).x, b.omega(i).x) << i;
  }
  // a velocity set between calls is the one the next step integrates (for a lean body too)
  a.set_velocity(0, {0, 0, 0.5});
  b.set_velocity(0, {0, 0, 0.5});
  a.step(50);
  for (int k = 0; k < 50; ++k) b.step(1);
  EXPECT_EQ(state_hash(a), state_hash(b));
  EXPECT_GT(a.velocity(0).z, 0.4);
}

TEST(World, OverlapStatisticsOfTheActiveContacts) {
  World w = make_mixed_bed(1);
  w.step(3000);
  std::vector<double> ov;
  w.contact_overlap_fractions(ov);
  ASSERT_EQ(static_cast<std::int64_t>(ov.size()), w.stats().contacts + w.stats().wall_contacts);
  // the scan recomputes what the force loop's guard saw (positions have not moved since)
  EXPECT_EQ(*std::max_element(ov.begin(), ov.end()), w.stats().max_overlap_fraction);
  EXPECT_GT(w.stats().max_overlap_fraction, 0);
  EXPECT_GE(w.stats().peak_overlap_fraction, w.stats().max_overlap_fraction);
  w.reset_peak_overlap();
  w.step(1);
  EXPECT_EQ(w.stats().peak_overlap_fraction, w.stats().max_overlap_fraction);
}

TEST(World, SortingASortedWorldChangesNothing) {
  // sort_spatially leaves an order that is already sorted as it is (no list rebuild), so a bed
  // held sorted and sorted again when restored goes on bit for bit
  World a = make_mixed_bed(1), b = make_mixed_bed(1);
  a.step(1000);
  b.step(1000);
  a.sort_spatially();
  b.sort_spatially();
  a.step(1);  // the re-sort's list rebuild
  b.step(1);
  b.sort_spatially();  // sorted already: must not ask for another rebuild
  a.step(500);
  b.step(500);
  EXPECT_EQ(a.stats().rebuilds, b.stats().rebuilds);
  EXPECT_EQ(state_hash(a), state_hash(b));
}

TEST(World, PeriodicResortIsDeterministic) {
  // re-sorting every 3 rebuilds changes the body order (and the summation order), the same way
  // in every run
  WorldSettings ws;
  ws.dt = 5e-5;
  ws.skin = 0.0005;
  ws.law = ContactLaw::Eepa;
  ws.resort_rebuilds = 3;
  auto make = [&](int resort) {
    WorldSettings s = ws;
    s.resort_rebuilds = resort;
    World w(s);
    w.add_material(test::eepa_test_material());
    const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
    Geometry g;
    w.add_geometry(g);
    std::mt19937_64 rng(3);
    insert_random(w, t, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 200, {0, 0, 0}, {0.12, 0.12, 0.3}, rng);
    w.step(2000);
    return w;
  };
  World a = make(3), b = make(3), c = make(0);
  EXPECT_EQ(state_hash(a), state_hash(b));
  EXPECT_GT(a.stats().rebuilds, 6);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < a.num_bodies(); ++i) moved += a.body_id(i) != c.body_id(i);
  EXPECT_GT(moved, a.num_bodies() / 4);  // re-sorted: the bodies are no longer in insertion order
}

TEST(World, TwoThreadsWriteOnlyTheirOwnSpheres) {
  // 6,400 spheres (two threads' worth) colliding in a periodic box: the pairs whose second sphere
  // belongs to the other thread go through its buffer; the run is deterministic and agrees with
  // the one-thread run to rounding (the summation order differs)
  auto make = [](int threads) {
    WorldSettings ws;
    ws.dt = 2e-5;
    ws.skin = 0.001;
    ws.threads = threads;
    ws.periodic_x = ws.periodic_y = true;
    ws.period_x = ws.period_y = 0.3;
    World w(ws);
    Material m;
    m.rolling_friction = 0.01;
    w.add_material(m);
    const int t = w.add_template(make_template(Shape::SingleSphere, 0.005, 0, 2500));
    Geometry g;
    w.add_geometry(g);
    std::mt19937_64 rng(7);
    insert_random(w, t, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 6400, {0, 0, 0}, {0.3, 0.3, 0.2}, rng);
    std::normal_distribution<double> nd(0, 1.0);
    for (std::size_t b = 0; b < w.num_bodies(); ++b) w.set_velocity(b, {nd(rng), nd(rng), nd(rng)});
    w.step(300);
    return w;
  };
  World a = make(2), b = make(2), c = make(1);
  EXPECT_EQ(state_hash(a), state_hash(b));
  EXPECT_GT(a.stats().contacts, 100);
  double dmax = 0;
  for (std::size_t i = 0; i < a.num_bodies(); ++i) dmax = std::max(dmax, norm(a.position(i) - c.position(i)));
  EXPECT_LT(dmax, 1e-7);
}

TEST(World, TorqueFreeClumpConservesEnergyAndAngularMomentum) {
  WorldSettings ws;
  ws.dt = 1e-5;
  ws.gravity = {0, 0, 0};
  World w(ws);
  const int mat = w.add_material(Material{});
  const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  w.add_body(t, 1.0, mat, {0, 0, 0}, qnormalized({0.9, 0.1, 0.3, 0.2}), {}, {3.0, 40.0, -7.0});
  const double e0 = w.kinetic_energy();
  const double l0 = norm(w.angular_momentum(0));
  w.step(20000);
  EXPECT_NEAR(w.kinetic_energy() / e0, 1.0, 1e-5);
  EXPECT_NEAR(norm(w.angular_momentum(0)) / l0, 1.0, 1e-12);
  const Quat q = w.orientation(0);
  EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-12);
}

TEST(World, ScaledBodyMassAndInertia) {
  World w(WorldSettings{});
  const int mat = w.add_material(Material{});
  const ClumpTemplate tt = make_template(Shape::TripleSphere, 0.01, 0.01, 2500);
  const int t = w.add_template(tt);
  w.add_body(t, 1.2, mat, {0, 0, 0});
  EXPECT_NEAR(w.mass(0), tt.mass_kg * std::pow(1.2, 3), 1e-15);
  EXPECT_NEAR(w.principal_inertia(0).y, tt.inertia_kg_m2.y * std::pow(1.2, 5), 1e-18);
  EXPECT_NEAR(w.sphere(0).r, 0.012, 1e-15);
}

TEST(World, BlowUpNamesStepAndParticle) {
  WorldSettings ws;
  ws.dt = 2e-4;
  ws.gravity = {0, 0, 0};
  World w(ws);
  const int mat = w.add_material(Material{});
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
  // 60 m/s each at dt = 2e-4 s: the spheres pass through each other within one step (overlap > 1.5 r)
  w.add_body(t, 1.0, mat, {-0.011, 0, 0}, {}, {60, 0, 0});
  w.add_body(t, 1.0, mat, {0.011, 0, 0}, {}, {-60, 0, 0});
  try {
    w.step(100);
    FAIL() << "no blow-up detected";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("step"), std::string::npos) << m;
    EXPECT_NE(m.find("particle"), std::string::npos) << m;
  }
}

TEST(Config, RefusesTimeStepAboveStabilityLimit) {
  Config c;
  c.material.contact_law = ContactLaw::Eepa;
  c.particle.size = {1.0, 0.1, 0.75, 1.25};
  const double tr = rayleigh_time(0.0075, c.material);
  EXPECT_NEAR(max_stable_time_step(c), 0.5 * tr, 1e-15);
  EXPECT_NEAR(tr, 5.74e-4, 0.01e-4);  // PHYSICS.md 7 paper check
  c.numerics.time_step_s = 0.49 * tr;
  EXPECT_NO_THROW(validate(c));
  c.numerics.time_step_s = 0.51 * tr;
  try {
    validate(c);
    FAIL() << "dt above the limit accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
  }
}

TEST(Porosity, SingleSphereInCylinder) {
  World w(WorldSettings{});
  const int mat = w.add_material(Material{});
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.02, 0, 2500));
  w.add_body(t, 1.0, mat, {0.1, 0.1, 0.05});
  const std::int64_t n = 400000;
  const Porosity p = measure_porosity(w, 0.1, 0.1, 0.04, 0.01, 0.09, n, 5);
  const double exact = 1 - (4.0 / 3.0 * M_PI * 0.02 * 0.02 * 0.02) / (M_PI * 0.04 * 0.04 * 0.08);
  EXPECT_NEAR(p.union_sampled, exact, 4 * p.stderr_);
  EXPECT_LT(p.stderr_, 1e-3);
  EXPECT_NEAR(p.mass_based, exact, 1e-12);
}

TEST(Porosity, OverlappingSpheresCountedOnce) {
  // two coincident spheres: the union is one sphere, the mass-based estimate counts it twice
  World w(WorldSettings{});
  const int mat = w.add_material(Material{});
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.02, 0, 2500));
  w.add_body(t, 1.0, mat, {0.1, 0.1, 0.05});
  w.add_body(t, 1.0, mat, {0.1, 0.1, 0.05});
  const Porosity p = measure_porosity(w, 0.1, 0.1, 0.04, 0.01, 0.09, 400000, 5);
  const double solid = (4.0 / 3.0 * M_PI * 0.02 * 0.02 * 0.02) / (M_PI * 0.04 * 0.04 * 0.08);
  EXPECT_NEAR(p.union_sampled, 1 - solid, 4 * p.stderr_);
  EXPECT_NEAR(p.mass_based, 1 - 2 * solid, 1e-12);
}


TEST(Bed, DetachedBodiesAreTheOnesTheFloorDoesNotHold) {
  // A settled bed holds every body; bodies added on top of it (a chain of two) are held through
  // their contacts, a body in the air or touching only a side wall is not.
  World w = test::make_bed(1, 0.002, false, 12000);  // 0.6 s: settled
  auto count = [](const std::vector<char>& v) { return std::count(v.begin(), v.end(), char{1}); };
  EXPECT_EQ(count(detached_bodies(w, 0.0, 1e-4)), 0);
  std::size_t top = 0;
  for (std::size_t s = 0; s < w.num_spheres(); ++s)
    if (w.sphere(s).z + w.sphere(s).r > w.sphere(top).z + w.sphere(top).r) top = s;
  const SphereState t = w.sphere(top);
  const int single = w.add_template(make_template(Shape::SingleSphere, 0.005, 0, 2500));
  const double r = 0.005, touch = 1e-5;
  const int a = w.add_body(single, 1.0, 0, {t.x, t.y, t.z + t.r + r - touch});
  const int b = w.add_body(single, 1.0, 0, {t.x, t.y, t.z + t.r + 3 * r - 2 * touch});
  const int c = w.add_body(single, 1.0, 0, {t.x, t.y, t.z + t.r + 0.1});
  const int d = w.add_body(single, 1.0, 0, {r - touch, 0.06, t.z + 0.1});
  const std::vector<char> rm = detached_bodies(w, 0.0, 1e-4);
  EXPECT_EQ(rm[static_cast<std::size_t>(a)], 0);
  EXPECT_EQ(rm[static_cast<std::size_t>(b)], 0);
  EXPECT_EQ(rm[static_cast<std::size_t>(c)], 1);
  EXPECT_EQ(rm[static_cast<std::size_t>(d)], 1);
  EXPECT_EQ(count(rm), 2);
  // the gap: a sphere 0.5 gap clear of the chain is held, one 2 gaps clear is not
  const int e = w.add_body(single, 1.0, 0, {t.x, t.y, t.z + t.r + 5 * r - 2 * touch + 0.5e-4});
  const int f = w.add_body(single, 1.0, 0, {t.x, t.y, t.z + t.r + 7 * r - 2 * touch + 2.5e-4});
  const std::vector<char> rm2 = detached_bodies(w, 0.0, 1e-4);
  EXPECT_EQ(rm2[static_cast<std::size_t>(e)], 0);
  EXPECT_EQ(rm2[static_cast<std::size_t>(f)], 1);
}

}  // namespace
}  // namespace soilsweep::dem
