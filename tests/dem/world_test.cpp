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
