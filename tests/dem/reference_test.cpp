// Stored reference values of the engine (issue 20 item 2): the `tiny` run (its whole trace and
// result) and the World state hash after 200 steps of the peer bed, against values checked in under
// tests/reference/<engine version>/. (The bed checkpoints of a run are not hashed: their bytes hold
// uninitialised struct padding, GeometryMotion in dem/src/checkpoint.cpp, and differ run to run.) Every other determinism
// test compares two runs of the same binary; this one catches a change that is deterministic but
// different. A deliberate change of results bumps dem::engine_version() and regenerates the values in
// the same commit:
//   tests/reference/regenerate.sh            (or SOILSWEEP_UPDATE_REFERENCE=1 test_dem --gtest_filter='Reference.*')
// The values hold for the default build (x86-64, no SOILSWEEP_NATIVE, no -ffast-math); another
// compiler or CPU flag may round differently and then fails here with the first differing number.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/lammps_data.hpp"
#include "soilsweep/dem/world.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"
#include "reference.hpp"
#include "support.hpp"

namespace soilsweep::dem {
namespace {

constexpr int kPeerSteps = 200;

TEST(Reference, TinyRunTraceAndResult) {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
  const v1::SimSpec s = spec::load_sim_spec("tiny");
  const Config cfg = worker::to_dem_config(s);
  ASSERT_EQ(cfg.numerics.threads, 1);
  const Result r = run_bevameter(cfg);
  ASSERT_GT(r.trace.size(), 20u);

  std::string trace = "t_s,plate_z_m,force_N,pressure_Pa,sinkage_m\n";
  for (const auto& t : r.trace)
    trace += exact(t.t_s) + "," + exact(t.plate_z_m) + "," + exact(t.force_n) + "," + exact(t.pressure_pa) + "," +
             exact(t.sinkage_m) + "\n";
  std::string values = "# engine '" + std::string(engine_version()) + "': the `tiny` preset, 1 thread (tests/dem/reference_test.cpp)\n";
  values += "tiny_trace_fnv1a " + hex(fnv1a(trace)) + "\n";
  values += "tiny_trace_points " + std::to_string(r.trace.size()) + "\n";
  values += "tiny_steps " + std::to_string(r.steps) + "\n";
  values += "tiny_spheres " + std::to_string(r.spheres) + "\n";
  values += "tiny_porosity " + exact(r.porosity) + "\n";
  values += "tiny_bed_mass_kg " + exact(r.bed_mass_kg) + "\n";
  check_file("tiny.values", values);
  check_file("tiny.trace.csv", trace);
}

// The peer problem of bench/dem_bench.cpp (a): the shared 20,000-sphere settled bed, Hertz-Mindlin,
// periodic in x and y, frictional floor; state hash after kPeerSteps steps on 1 and on 2 threads
// (each stored: on engine 1.1 the two thread counts do not agree bit for bit on this bed).
World peer_world(const DataBed& bed, int threads) {
  WorldSettings ws;
  ws.dt = 3.5e-5;
  ws.skin = 0.002;
  ws.threads = threads;
  ws.law = ContactLaw::HertzMindlin;
  ws.periodic_x = ws.periodic_y = true;
  ws.period_x = 0.6;
  ws.period_y = 0.6;
  ws.max_overlap_fraction = 0.9;
  World w(ws);
  WallMaterial wm;
  wm.shear_modulus_pa = 5e6;
  wm.poisson_ratio = 0.25;
  w.set_wall_material(wm);
  Geometry g;
  g.normal = {0, 0, 1};
  w.add_geometry(g);
  Material m;
  m.density_kg_m3 = 2500;
  m.shear_modulus_pa = 5e6;
  m.poisson_ratio = 0.25;
  m.restitution = 0.5;
  m.static_friction = 0.5;
  m.contact_law = ContactLaw::HertzMindlin;
  const int mat = w.add_material(m);
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
  for (const DataSphere& s : bed.spheres) w.add_body(t, s.diameter_m / 0.02, mat, s.x);
  w.sort_spatially();
  return w;
}

TEST(Reference, PeerBedStateAfter200Steps) {
  const std::string p = std::string(SOILSWEEP_SHARED_DIR) + "/bench-peers/bed_20k.bench.data.gz";
  ASSERT_TRUE(fs::exists(p)) << p << " is tracked in the repository";
  const DataBed bed = read_lammps_data(p);
  ASSERT_EQ(bed.spheres.size(), 20000u);
  std::string hashes[2];
  for (int threads : {1, 2}) {
    World w = peer_world(bed, threads);
    w.step(kPeerSteps);
    hashes[threads - 1] = hex(test::state_hash(w));
  }
  std::string values = "# engine '" + std::string(engine_version()) + "': bench/dem_bench.cpp (a), the shared peer bed, " +
                       std::to_string(kPeerSteps) + " steps (tests/dem/reference_test.cpp)\n";
  values += "peer_bed_steps " + std::to_string(kPeerSteps) + "\n";
  values += "peer_bed_state_hash_1_thread " + hashes[0] + "\n";
  values += "peer_bed_state_hash_2_threads " + hashes[1] + "\n";
  check_file("peer_bed.values", values);
}

}  // namespace
}  // namespace soilsweep::dem
