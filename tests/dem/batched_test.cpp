// The batched force loop (forces.cpp, pair_forces_batched: distance tests, the contact laws as one
// vectorised loop over arrays, accumulation in entry order) against the unbatched loop it must equal
// bit for bit: every row of its kernel registry (Hertz-Mindlin; EEPA n = 1.5 x damping x tangential
// stiffness x Coulomb limit), with rolling friction and adhesion on clumps settling in a box, on 1 and
// 2 threads, in a periodic box and in mixed precision; and the laws without a batched kernel take the
// unbatched loop. Where the CPU has AVX-512, the batched loop runs its kernels' AVX-512 tier (and the
// clumps' rotation in it) by default: that tier, the AVX2 tier and the unbatched loop, all three equal.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/world.hpp"
#include "support.hpp"

namespace soilsweep::dem {
namespace {

struct Case {
  std::string name;
  ContactLaw law;
  NormalDamping damping;
  TangentialStiffness tangential;
  CoulombLimit coulomb;
  double slope_exponent = 1.5, surface_energy = 0;
  bool periodic = false;
  bool batched_kernel = true;  // the registry has a kernel for it
  Precision precision = Precision::Double;
};

World make_world(const Case& c, int threads, bool batching, bool wide = true) {
  WorldSettings ws;
  ws.precision = c.precision;
  ws.dt = 5e-5;
  ws.skin = 0.002;
  ws.threads = threads;
  ws.law = c.law;
  const double L = 0.12;
  if (c.periodic) {
    ws.periodic_x = ws.periodic_y = true;
    ws.period_x = ws.period_y = L;
  }
  World w(ws);
  w.set_batching(batching);
  w.set_wide_kernels(wide);
  Material m = test::eepa_test_material();  // f0 = -10 N, mu 0.6, rolling 0.01
  m.contact_law = c.law;
  m.normal_damping = c.damping;
  m.tangential_stiffness = c.tangential;
  m.coulomb_limit = c.coulomb;
  m.eepa.slope_exponent = c.slope_exponent;
  m.eepa.surface_energy_j_m2 = c.surface_energy;
  w.add_material(m);
  w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  Geometry g;
  g.normal = {0, 0, 1};
  w.add_geometry(g);
  if (!c.periodic) {
    const V3 ns[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    for (const V3& n : ns) {
      g.normal = n;
      g.point = {n.x < 0 ? L : 0, n.y < 0 ? L : 0, 0};
      w.add_geometry(g);
    }
  }
  std::mt19937_64 rng(11);
  insert_random(w, 0, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 150, {0, 0, 0}, {L, L, 0.3}, rng);
  return w;
}

std::vector<Case> cases() {
  using D = NormalDamping;
  using T = TangentialStiffness;
  using C = CoulombLimit;
  std::vector<Case> v;
  v.push_back({"hertz_mindlin", ContactLaw::HertzMindlin, D::HmStiffness, T::Mindlin, C::TotalNormal});
  v.push_back({"hertz_mindlin_periodic", ContactLaw::HertzMindlin, D::HmStiffness, T::Mindlin, C::TotalNormal, 1.5, 0, true});
  for (D d : {D::HmStiffness, D::ConstantK1})
    for (T t : {T::ZetaTangent, T::ZetaSecant, T::Mindlin})
      for (C c : {C::TotalNormal, C::ExcludingPullOff})
        v.push_back({"eepa_" + std::to_string(static_cast<int>(d)) + std::to_string(static_cast<int>(t)) +
                         std::to_string(static_cast<int>(c)),
                     ContactLaw::Eepa, d, t, c});
  v.push_back({"eepa_periodic", ContactLaw::Eepa, D::HmStiffness, T::ZetaTangent, C::TotalNormal, 1.5, 0, true});
  // mixed precision (float contact history): both loops round and widen the history alike
  v.push_back({"hertz_mindlin_mixed", ContactLaw::HertzMindlin, D::HmStiffness, T::Mindlin, C::TotalNormal, 1.5, 0, false,
               true, Precision::Mixed});
  v.push_back({"eepa_mixed", ContactLaw::Eepa, D::HmStiffness, T::ZetaTangent, C::TotalNormal, 1.5, 0, false, true,
               Precision::Mixed});
  // no batched kernel: the unbatched loop, whatever set_batching says
  v.push_back({"eepa_n13", ContactLaw::Eepa, D::HmStiffness, T::ZetaTangent, C::TotalNormal, 1.3, 0, false, false});
  v.push_back({"eepa_surface_energy", ContactLaw::Eepa, D::HmStiffness, T::ZetaTangent, C::TotalNormal, 1.5, 0.5, false, false});
  return v;
}

TEST(BatchedForces, EqualTheUnbatchedLoopBitForBit) {
  if (!World::batching_supported()) GTEST_SKIP() << "this CPU has no AVX2: the batched loop never runs here";
  for (const Case& c : cases()) {
    for (int threads : {1, 2}) {
      if (threads == 2 && c.name.find("eepa_1") == 0) continue;  // 2 threads: a subset suffices
      // a: batched, the widest tier here; n: batched, the AVX2 tier; b: unbatched
      World a = make_world(c, threads, true), n = make_world(c, threads, true, false), b = make_world(c, threads, false);
      for (int chunk = 0; chunk < 14; ++chunk) {  // falling, landing, settling: loading, unloading, reloading
        a.step(400);
        n.step(400);
        b.step(400);
        ASSERT_EQ(a.stats().batched, c.batched_kernel) << c.name;
        ASSERT_EQ(a.stats().wide, c.batched_kernel && World::wide_kernels_supported()) << c.name;
        ASSERT_EQ(n.stats().batched, c.batched_kernel) << c.name;
        ASSERT_FALSE(n.stats().wide) << c.name;
        ASSERT_FALSE(b.stats().batched) << c.name;
        const auto hb = test::state_hash(b);
        ASSERT_EQ(test::state_hash(a), hb) << c.name << ", " << threads << " thread(s), widest tier, after "
                                           << 400 * (chunk + 1) << " steps";
        ASSERT_EQ(test::state_hash(n), hb) << c.name << ", " << threads << " thread(s), AVX2 tier, after "
                                           << 400 * (chunk + 1) << " steps";
      }
      EXPECT_GT(a.stats().contacts, 100) << c.name;  // the bed is in contact: the kernels did work
    }
  }
}

}  // namespace
}  // namespace soilsweep::dem
