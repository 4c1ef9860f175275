// Mixed precision (numerics.precision, issue 22 item 1): the contact history and the sphere records
// (velocities, spins, force and torque sums) stored in float. The
// verification cases hold their analytic values in it; a bed in mixed precision is its own
// deterministic trajectory, near the double one; checkpoints restore bit for bit within a precision and
// convert across; the spec option reaches the engine and keeps the beds of the two precisions apart
// while leaving the double beds' keys as they were.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "soilsweep/dem/verify.hpp"
#include "soilsweep/dem/world.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"
#include "support.hpp"

namespace soilsweep::dem {
namespace {

using test::state_hash;

TEST(Precision, VerificationCasesHoldTheirAnalyticValuesInMixedPrecision) {
  int n = 0;
  for (const Check& c : verify_all(1, Precision::Mixed)) {
    EXPECT_TRUE(c.pass) << c.case_name << ": " << c.quantity << " measured " << c.measured << " analytic " << c.analytic
                        << " rel. error " << c.rel_error << " > " << c.tolerance;
    ++n;
  }
  EXPECT_GT(n, 15);
}

// The mean height of the bodies and the floor's load of a settled bed.
struct BedSummary {
  double mean_z = 0, floor_n = 0;
};
BedSummary summary(const World& w) {
  BedSummary s;
  for (std::size_t b = 0; b < w.num_bodies(); ++b) s.mean_z += w.position(b).z;
  s.mean_z /= static_cast<double>(w.num_bodies());
  s.floor_n = w.geometry(0).force.z;
  return s;
}

TEST(Precision, MixedIsItsOwnDeterministicTrajectoryNearTheDoubleOne) {
  World d = test::make_bed(1, 0.002, false, 3000);
  World m1 = test::make_bed(1, 0.002, false, 3000, Precision::Mixed);
  World m2 = test::make_bed(1, 0.002, false, 3000, Precision::Mixed);
  EXPECT_EQ(state_hash(m1), state_hash(m2));  // same settings, same result, bit for bit
  EXPECT_NE(state_hash(m1), state_hash(d));   // the history really is rounded to float
  EXPECT_LT(m1.bytes_per_pair(), d.bytes_per_pair());  // EEPA: 5 history values of 4 instead of 8 bytes
  EXPECT_EQ(d.bytes_per_pair() - m1.bytes_per_pair(), 5u * 4u);
  // the sphere records are float too: SphereKin 64 -> 32 B, SphereAcc 48 -> 24 B per sphere
  EXPECT_EQ(d.bytes_per_sphere() - m1.bytes_per_sphere(), 32u + 24u);
  // and what the force loop reads of a sphere is float-valued: every moving sphere's velocity and spin
  // is a float (a double record would hold digits below float resolution in almost every one)
  std::size_t moving = 0, not_float = 0;
  for (std::size_t s = 0; s < m1.num_spheres(); ++s) {
    const SphereState st = m1.sphere(s);
    if (st.vx == 0 && st.wx == 0) continue;
    ++moving;
    for (double v : {st.vx, st.vy, st.vz, st.wx, st.wy, st.wz, st.m})
      if (static_cast<double>(static_cast<float>(v)) != v) ++not_float;
  }
  EXPECT_GT(moving, m1.num_spheres() / 4);
  EXPECT_EQ(not_float, 0u);
  // the settled bed: the same height and the same load on the floor (the bed's weight, within its
  // resting fluctuation)
  const BedSummary a = summary(d), b = summary(m1);
  double weight = 0;
  for (std::size_t k = 0; k < d.num_bodies(); ++k) weight += d.mass(k) * 9.81;
  EXPECT_NEAR(b.mean_z, a.mean_z, 0.002 * a.mean_z);
  EXPECT_NEAR(b.floor_n, a.floor_n, 0.05 * weight);
  EXPECT_GT(d.stats().contacts, 100);
}

TEST(Precision, MixedCheckpointRestoresBitForBitAndFilesConvertAcrossPrecisions) {
  for (int threads : {1, 2}) {
    World a = test::make_bed(threads, 0.002, false, 1200, Precision::Mixed);
    std::string bytes;
    a.save_state(bytes);
    World b = test::make_box(threads, 0.002, Precision::Mixed);
    b.load_state(bytes, "mixed.ckpt");
    a.step(800);
    b.step(800);
    EXPECT_EQ(state_hash(a), state_hash(b)) << threads << " thread(s)";
  }
  // a double bed restored into a mixed world: the histories of its live contacts are carried over
  // (rounded): the bed stays at rest instead of re-building its springs (a lost history would let it
  // slump); and a mixed file into a double world the other way
  World d = test::make_bed(1, 0.002, false, 3000);
  std::string dbytes;
  d.save_state(dbytes);
  World m = test::make_box(1, 0.002, Precision::Mixed);
  m.load_state(dbytes, "double.ckpt");
  EXPECT_EQ(state_hash(m), state_hash(d));  // positions, velocities, orientations exactly as saved
  d.step(400);
  m.step(400);
  EXPECT_NEAR(summary(m).mean_z, summary(d).mean_z, 1e-5);
  const double contacts = static_cast<double>(d.stats().contacts);
  EXPECT_NEAR(static_cast<double>(m.stats().contacts), contacts, 0.05 * contacts);
  std::string mbytes;
  m.save_state(mbytes);
  World back = test::make_box(1, 0.002);
  back.load_state(mbytes, "mixed.ckpt");
  EXPECT_EQ(state_hash(back), state_hash(m));
  EXPECT_LT(mbytes.size(), dbytes.size());  // the file holds the float histories as they are
}

// World::set_precision on a running world converts as a checkpoint of the other precision is read:
// the switched world and a world of the new precision that restored the old one's checkpoint go on
// bit for bit, both ways; the switch changes the trajectory (the values really are rounded).
TEST(Precision, SwitchingARunningWorldEqualsRestoringItIntoTheOtherPrecision) {
  for (int threads : {1, 2}) {
    for (const Precision from : {Precision::Double, Precision::Mixed}) {
      const Precision to = from == Precision::Double ? Precision::Mixed : Precision::Double;
      World a = test::make_bed(threads, 0.002, false, 1200, from);
      World same = test::make_bed(threads, 0.002, false, 1200, from);
      std::string bytes;
      a.save_state(bytes);
      World b = test::make_box(threads, 0.002, to);
      b.load_state(bytes, "bed.ckpt");
      a.set_precision(to);
      EXPECT_EQ(a.precision(), to);
      EXPECT_EQ(a.bytes_per_pair(), b.bytes_per_pair());
      EXPECT_EQ(a.bytes_per_sphere(), b.bytes_per_sphere());
      a.step(800);
      b.step(800);
      same.step(800);
      EXPECT_EQ(state_hash(a), state_hash(b)) << threads << " thread(s), " << precision_name(from) << " -> " << precision_name(to);
      if (to == Precision::Mixed) {
        EXPECT_NE(state_hash(a), state_hash(same)) << threads << " thread(s)";
      }
      EXPECT_GT(a.stats().contacts, 10);
    }
  }
}

TEST(Precision, SpecOptionReachesTheEngineAndSeparatesTheBeds) {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
  const v1::SimSpec base = spec::load_sim_spec("tiny");
  v1::SimSpec mixed = base, dbl = base;
  spec::apply_set(mixed, "numerics.precision=MIXED", "--set");
  spec::apply_set(dbl, "numerics.precision=DOUBLE", "--set");
  EXPECT_EQ(worker::to_dem_config(base).numerics.precision, Precision::Double);
  EXPECT_EQ(worker::to_dem_config(mixed).numerics.precision, Precision::Mixed);
  const auto k = [](const v1::SimSpec& s) { return spec::bed_keys(s, 1, "e"); };
  EXPECT_NE(k(mixed).settled, k(base).settled);  // a mixed bed never serves a double job, or the reverse
  EXPECT_NE(k(mixed).precompressed, k(base).precompressed);
  EXPECT_EQ(k(dbl).settled, k(base).settled);  // DOUBLE is the default: the existing library keeps its keys
  EXPECT_EQ(spec::job_key(dbl, "e"), spec::job_key(base, "e"));
  EXPECT_NE(spec::job_key(mixed, "e"), spec::job_key(base, "e"));
}

}  // namespace
}  // namespace soilsweep::dem
