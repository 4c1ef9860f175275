#pragma once
// Shared fixtures of the dem tests: a state hash for bit-for-bit comparisons and a small EEPA bed of
// triple clumps settling in a 0.12 m box.
#include <cstdint>
#include <cstring>
#include <random>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem::test {

// FNV-1a over the raw bytes of every body's position, velocity, angular momentum and orientation.
inline std::uint64_t state_hash(const World& w) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](double v) {
    unsigned char b[8];
    std::memcpy(b, &v, 8);
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ULL;
  };
  for (std::size_t b = 0; b < w.num_bodies(); ++b) {
    const V3 x = w.position(b), v = w.velocity(b), L = w.angular_momentum(b);
    const Quat q = w.orientation(b);
    for (double d : {x.x, x.y, x.z, v.x, v.y, v.z, L.x, L.y, L.z, q.w, q.x, q.y, q.z}) mix(d);
  }
  return h;
}

inline Material eepa_test_material() {
  Material m;
  m.contact_law = ContactLaw::Eepa;
  m.static_friction = 0.6;
  m.rolling_friction = 0.01;
  m.eepa.pull_off_force_n = -10;
  return m;
}

// make_box's settings (for a World constructed elsewhere too)
inline WorldSettings box_settings(int threads, double skin, Precision precision = Precision::Double) {
  WorldSettings ws;
  ws.precision = precision;
  ws.dt = 5e-5;
  ws.skin = skin;
  ws.threads = threads;
  ws.law = ContactLaw::Eepa;
  return ws;
}

// make_box's material, template and walls
inline void fill_box(World& w) {
  w.add_material(eepa_test_material());
  w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  const double L = 0.12;
  Geometry g;
  g.normal = {0, 0, 1};
  w.add_geometry(g);
  const V3 ns[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  for (const V3& n : ns) {
    g.normal = n;
    g.point = {n.x < 0 ? L : 0, n.y < 0 ? L : 0, 0};
    w.add_geometry(g);
  }
}

// An empty EEPA world: material 0, triple-sphere template 0, a floor and four side walls of a 0.12 m box.
inline World make_box(int threads, double skin, Precision precision = Precision::Double) {
  World w(box_settings(threads, skin, precision));
  fill_box(w);
  return w;
}

// make_box with 150 clumps inserted (seed 11) and `steps` steps of settling. `extra` adds an isolated
// body far above first.
inline World make_bed(int threads, double skin, bool extra = false, int steps = 1500,
                      Precision precision = Precision::Double) {
  World w = make_box(threads, skin, precision);
  if (extra) w.add_body(0, 1.0, 0, {0.06, 0.06, 5.0});  // never touches anything
  std::mt19937_64 rng(11);
  insert_random(w, 0, 0, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 150, {0, 0, 0}, {0.12, 0.12, 0.3}, rng);
  w.step(steps);
  return w;
}

}  // namespace soilsweep::dem::test
