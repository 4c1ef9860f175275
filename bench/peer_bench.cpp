// soilsweep's side of bench/compare-peers.sh: runs a LAMMPS-format sphere bed for the same steps,
// law and parameters as the peer decks in bench/peers/ (see bench/README.md, "Peers").
//   peer_bench run  --data FILE [--tiles K] [--threads T] [--warm W] [--steps N]
//   peer_bench make --out FILE [--spheres N] [--seed S] [--threads T]   (fill + settle a bed)
//   peer_bench tile --data FILE --tiles K --out FILE                    (the 100k bed for the peers)
//   peer_bench clumps [--clumps N] [--box L] [--dt DT] [--settle S] [--threads T] [--warm W] [--steps N] [--reps R]
//                                  (case (b): EEPA triple clumps, as bench/peers/in.clumps.liggghts; time_s is
//                                  the fastest of R blocks of N steps after the warm-up, one settle for all)
//   any command: --precision double|mixed (numerics.precision: the contact history and sphere records in float)
//                --kernels wide|avx2 (the batched loop (distance tests, gather, contact laws) and rotation in their AVX-512 tier where the CPU
//                has it, the default, or in the AVX2 one: the same bits; the output's `kernels` says which ran)
// Problem (shared/bench-peers/README.md): spheres d = 0.02 m, 2500 kg/m3, Hertz-Mindlin G = 5e6 Pa,
// nu = 0.25, e = 0.5, mu = 0.5, dt = 3.5e-5 s, skin 0.002 m, box periodic in x (0.6 m per tile) and
// y (0.6 m), frictional floor z = 0 with the particles' constants, gravity -z.
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/lammps_data.hpp"
#include "soilsweep/dem/world.hpp"

using namespace soilsweep::dem;
using Clock = std::chrono::steady_clock;

namespace {

Material bench_material() {
  Material m;
  m.density_kg_m3 = 2500;
  m.shear_modulus_pa = 5e6;
  m.poisson_ratio = 0.25;
  m.restitution = 0.5;
  m.static_friction = 0.5;
  m.contact_law = ContactLaw::HertzMindlin;
  return m;
}

Precision g_precision = Precision::Double;  // --precision
bool g_wide = true;                          // --kernels

const char* kernels_name(const World& w) { return !w.stats().batched ? "scalar" : w.stats().wide ? "wide" : "avx2"; }

World make_world(double lx, double ly, int threads, double dt, ContactLaw law = ContactLaw::HertzMindlin,
                 double max_overlap_fraction = 0.9) {
  WorldSettings ws;
  ws.dt = dt;
  ws.skin = 0.002;
  ws.threads = threads;
  ws.law = law;
  ws.periodic_x = ws.periodic_y = true;
  ws.period_x = lx;
  ws.period_y = ly;
  ws.max_overlap_fraction = max_overlap_fraction;
  ws.precision = g_precision;
  World w(ws);
  w.set_wide_kernels(g_wide);
  WallMaterial wm;  // LAMMPS/LIGGGHTS wall/gran: the particles' elastic constants, restitution, friction
  wm.shear_modulus_pa = 5e6;
  wm.poisson_ratio = 0.25;
  w.set_wall_material(wm);
  Geometry floor;
  floor.normal = {0, 0, 1};
  w.add_geometry(floor);
  return w;
}

World world_from_bed(const DataBed& bed, int threads) {
  World w = make_world(bed.hi.x - bed.lo.x, bed.hi.y - bed.lo.y, threads, 3.5e-5);
  Material m = bench_material();
  m.density_kg_m3 = bed.spheres.front().density_kg_m3;
  const int mat = w.add_material(m);
  const double d0 = bed.spheres.front().diameter_m;
  const int t = w.add_template(make_template(Shape::SingleSphere, d0 / 2, 0, m.density_kg_m3));
  for (const DataSphere& s : bed.spheres) w.add_body(t, s.diameter_m / d0, mat, {s.x.x - bed.lo.x, s.x.y - bed.lo.y, s.x.z});
  w.sort_spatially();
  return w;
}

// FNV-1a hash of every body's position, velocity, angular momentum and orientation: equal hashes =
// bit-identical states (a check that an engine change which should not alter results does not).
std::uint64_t state_hash(const World& w) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  for (std::size_t b = 0; b < w.num_bodies(); ++b) {
    const V3 x = w.position(b), v = w.velocity(b), l = w.angular_momentum(b);
    const Quat q = w.orientation(b);
    add(&x, sizeof x); add(&v, sizeof v); add(&l, sizeof l); add(&q, sizeof q);
  }
  return h;
}

struct Args {
  std::string cmd, data, out;
  int tiles = 1, threads = 1, warm = 200, steps = 2000, spheres = 20000, clumps = 2000, reps = 1;
  double box = 0.33, dt = 1e-5, settle = 0.5;
  std::uint64_t seed = 1;
};

int run(const Args& a) {
  const DataBed bed = tile_x(read_lammps_data(a.data), a.tiles);
  World w = world_from_bed(bed, a.threads);
  w.step(a.warm);
  const std::int64_t rb0 = w.stats().rebuilds;
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  const auto t0 = Clock::now();
  w.step(a.steps);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double cpu = static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
  const double n = static_cast<double>(w.num_spheres());
  std::printf("soilsweep spheres %zu threads %d steps %d time_s %.4f cpu_s %.4f rate %.6g per_core %.6g contacts_per_sphere %.3f "
              "pairs_per_sphere %.3f rebuilds %lld bytes_per_sphere %zu bytes_per_pair %zu ke_per_sphere_j %.4g precision %s kernels %s state_hash %016llx\n",
              w.num_spheres(), a.threads, a.steps, s, cpu, n * a.steps / s, n * a.steps / s / a.threads,
              static_cast<double>(w.stats().contacts) * 2.0 / n, static_cast<double>(w.stats().pairs) / n,
              static_cast<long long>(w.stats().rebuilds - rb0), w.bytes_per_sphere(), w.bytes_per_pair(),
              w.kinetic_energy() / n, precision_name(g_precision), kernels_name(w), static_cast<unsigned long long>(state_hash(w)));
  return 0;
}

// Random loose fill of the periodic 0.6 x 0.6 m box, settled under gravity (dt 1e-4 s, 13 % of
// the Rayleigh step) until the mean kinetic energy per sphere is below 1e-9 J or 4 s have passed.
int make(const Args& a) {
  const double L = 0.6, r = 0.01, rho = 2500;
  World w = make_world(L, L, a.threads, 1e-4);
  const int mat = w.add_material(bench_material());
  const int t = w.add_template(make_template(Shape::SingleSphere, r, 0, rho));
  std::mt19937_64 rng(a.seed);
  const double vol = a.spheres * 4.0 / 3.0 * 3.141592653589793 * r * r * r;
  const double h = vol / (0.22 * L * L);
  insert_random(w, t, mat, SizeDistribution{1.0, 0.0, 1.0, 1.0}, a.spheres, {0, 0, 0}, {L, L, h}, rng);
  w.sort_spatially();
  double ke = 0;
  for (int k = 0; k < 400; ++k) {
    w.step(100);
    if (k % 20 == 19) w.sort_spatially();
    ke = w.kinetic_energy() / static_cast<double>(w.num_bodies());
    if (k > 20 && ke < 1e-9) break;
  }
  double zmax = 0;
  for (std::size_t b = 0; b < w.num_bodies(); ++b) zmax = std::max(zmax, w.position(b).z + r);
  DataBed bed = bed_from_world(w, {0, 0, 0}, {L, L, zmax * 1.02});
  for (DataSphere& s : bed.spheres) {  // wrap into [0, L)
    s.x.x -= L * std::floor(s.x.x / L);
    s.x.y -= L * std::floor(s.x.y / L);
  }
  write_lammps_data(bed, a.out, "settled dense bed by soilsweep peer_bench make (seed " + std::to_string(a.seed) + ")");
  std::printf("made %zu spheres, settled at t = %.3f s, ke/sphere %.3g J, top %.4f m -> %s\n", bed.spheres.size(), w.time(),
              ke, zmax, a.out.c_str());
  return 0;
}

// Case (b) of compare-peers.sh, the problem of bench/peers/in.clumps.liggghts: `clumps` triple
// clumps (3 spheres r = 0.01 m on a line, spacing 0.01 m, 2500 kg/m3) in five size classes (scale
// 0.8/0.9/1.0/1.1/1.2, weights 0.05/0.25/0.4/0.25/0.05: a normal of sd 0.1 on the grid) inserted at
// random in the periodic box L x L between z = 0.02 and 0.6 m, EEPA with the paper's numbers
// (G 5 MPa, nu 0.25, e 0.5, mu 0.6, lambda_p 0.5 = LIGGGHTS UnloadingStiffness 2, n = chi = 1.5,
// f0 -60 N, no surface energy) and the choices LIGGGHTS `model edinburgh` makes (k_t = 8 G* sqrt(R* d),
// damping 2 beta sqrt(m* k1)), rolling friction 0.01, floor z = 0 with the particles' constants.
// Each code settles its own bed for `settle` s (multisphere bodies cannot be read from a data file),
// then times `steps` steps after `warm`.
int clumps(const Args& a) {
  const double L = a.box;
  // the fall: a few first impacts overshoot the 0.9 r guard; max_overlap_fraction printed below is the
  // largest overlap seen at the end of each 1000-step chunk of the settle, not at every step
  World w = make_world(L, L, a.threads, a.dt, ContactLaw::Eepa, 5);
  Material m = bench_material();
  m.static_friction = 0.6;
  m.rolling_friction = 0.01;
  m.contact_law = ContactLaw::Eepa;
  m.eepa.pull_off_force_n = -60;
  m.eepa.plasticity_ratio = 0.5;
  m.tangential_stiffness = TangentialStiffness::Mindlin;
  m.normal_damping = NormalDamping::ConstantK1;
  const int mat = w.add_material(m);
  const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  std::mt19937_64 rng(a.seed);
  const double scale[5] = {0.8, 0.9, 1.0, 1.1, 1.2}, weight[5] = {0.05, 0.25, 0.4, 0.25, 0.05};
  int left = a.clumps;
  for (int c = 4; c >= 0; --c) {  // largest first: they need the most room
    const int n = c == 0 ? left : static_cast<int>(std::lround(weight[c] * a.clumps));
    insert_random(w, t, mat, SizeDistribution{scale[c], 0.0, scale[c], scale[c]}, n, {0, 0, 0.02}, {L, L, 0.6}, rng, 2000);
    left -= n;
  }
  w.sort_spatially();
  const auto s0 = Clock::now();
  double ovmax = 0;
  while (w.time() < a.settle - 0.5 * a.dt) {
    w.step(std::min<std::int64_t>(1000, std::llround((a.settle - w.time()) / a.dt)));
    w.sort_spatially();
    ovmax = std::max(ovmax, w.stats().max_overlap_fraction);
  }
  const double settle_s = std::chrono::duration<double>(Clock::now() - s0).count();
  w.step(a.warm);
  const std::int64_t rb0 = w.stats().rebuilds;
  double s = 0;  // the fastest of --reps blocks of --steps, one after the other on the settled bed
  for (int r = 0; r < std::max(1, a.reps); ++r) {
    const auto t0 = Clock::now();
    w.step(a.steps);
    const double sr = std::chrono::duration<double>(Clock::now() - t0).count();
    s = r == 0 ? sr : std::min(s, sr);
  }
  const double n = static_cast<double>(w.num_spheres());
  std::printf("soilsweep clumps %zu spheres %zu threads %d steps %d time_s %.4f rate %.6g per_core %.6g contacts_per_sphere %.3f "
              "pairs_per_sphere %.3f rebuilds %lld settle_wall_s %.1f settled_to_s %.3f ke_per_clump_j %.4g max_overlap_fraction %.3f "
              "precision %s kernels %s state_hash %016llx\n",
              w.num_bodies(), w.num_spheres(), a.threads, a.steps, s, n * a.steps / s, n * a.steps / s / a.threads,
              static_cast<double>(w.stats().contacts) * 2.0 / n, static_cast<double>(w.stats().pairs) / n,
              static_cast<long long>(w.stats().rebuilds - rb0), settle_s, a.settle,
              w.kinetic_energy() / static_cast<double>(w.num_bodies()), ovmax, precision_name(g_precision), kernels_name(w),
              static_cast<unsigned long long>(state_hash(w)));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  Args a;
  if (argc < 2) {
    std::fprintf(stderr, "usage: peer_bench run|make|tile [options] (see bench/peer_bench.cpp)\n");
    return 2;
  }
  a.cmd = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) { std::fprintf(stderr, "peer_bench: option %s needs a value\n", k.c_str()); return 2; }
    const char* v = argv[++i];
    if (k == "--data") a.data = v;
    else if (k == "--out") a.out = v;
    else if (k == "--tiles") a.tiles = std::atoi(v);
    else if (k == "--threads") a.threads = std::atoi(v);
    else if (k == "--warm") a.warm = std::atoi(v);
    else if (k == "--steps") a.steps = std::atoi(v);
    else if (k == "--spheres") a.spheres = std::atoi(v);
    else if (k == "--seed") a.seed = std::strtoull(v, nullptr, 10);
    else if (k == "--clumps") a.clumps = std::atoi(v);
    else if (k == "--box") a.box = std::atof(v);
    else if (k == "--dt") a.dt = std::atof(v);
    else if (k == "--settle") a.settle = std::atof(v);
    else if (k == "--reps") a.reps = std::atoi(v);
    else if (k == "--precision") {
      if (!parse_precision(v, g_precision)) { std::fprintf(stderr, "peer_bench: --precision must be double or mixed (got %s)\n", v); return 2; }
    }
    else if (k == "--kernels") {
      const std::string kv = v;
      if (kv != "wide" && kv != "avx2") { std::fprintf(stderr, "peer_bench: --kernels must be wide or avx2 (got %s)\n", v); return 2; }
      g_wide = kv == "wide";
    }
    else { std::fprintf(stderr, "peer_bench: unknown option %s\n", k.c_str()); return 2; }
  }
  try {
    if (a.cmd == "run") return run(a);
    if (a.cmd == "make") return make(a);
    if (a.cmd == "clumps") return clumps(a);
    if (a.cmd == "tile") {
      write_lammps_data(tile_x(read_lammps_data(a.data), a.tiles), a.out,
                        "bed " + a.data + " tiled " + std::to_string(a.tiles) + "x along x");
      return 0;
    }
    std::fprintf(stderr, "peer_bench: unknown command %s (run|make|tile|clumps)\n", a.cmd.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "peer_bench: %s\n", e.what());
  }
  return 1;
}
