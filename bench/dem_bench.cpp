// DEM engine throughput benchmark (issue 3, "Speed"). Plain executable:
//   dem_bench [--data FILE] [--steps N] [--reps R] [--big] [--clumps] [--coarse] [--paper-window S]
// (a) the peer problem of shared/bench-peers/README.md: 20,000 monodisperse spheres (r = 0.01 m,
//     2500 kg/m3), Hertz-Mindlin G = 5e6 Pa, nu = 0.25, e = 0.5, mu = 0.5, dt = 3.5e-5 s, skin
//     0.002 m, box 0.6 x 0.6 m periodic in x and y, frictional floor, gravity; loaded from the same
//     settled bed file LIGGGHTS and LAMMPS were timed on (200 warm-up + N timed steps, best of R).
//     --big: the 100,000-sphere bed (the tile repeated 5 times along x).
// (b) --clumps: a dense bed of triple-sphere clumps (20,000 spheres) with EEPA, paper parameters,
//     pull-off -60 N (bed prepared by settling with Hertz-Mindlin, then switched to EEPA).
// --coarse: wall time of one full `coarse` preset run (--run-threads T, default 2).
// --paper-window S: starts the `paper` preset, measures S seconds of wall time, extrapolates.
// --skip-a: do not time (a) (with --clumps the (b)/(a) ratio is then not printed).
#include <omp.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"

using namespace soilsweep::dem;
using Clock = std::chrono::steady_clock;

namespace {

struct Sphere {
  double d, x, y, z;
};

std::vector<Sphere> load_bed(const std::string& path) {
  const std::string cmd = (path.size() > 3 && path.substr(path.size() - 3) == ".gz" ? "zcat " : "cat ") + path;
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) throw std::runtime_error("cannot read " + path);
  std::vector<Sphere> out;
  char line[512];
  bool atoms = false;
  while (std::fgets(line, sizeof line, f)) {
    if (!atoms) {
      if (std::strncmp(line, "Atoms", 5) == 0) atoms = true;
      continue;
    }
    long id, type;
    double d, rho, x, y, z;
    if (std::sscanf(line, "%ld %ld %lf %lf %lf %lf %lf", &id, &type, &d, &rho, &x, &y, &z) == 7) out.push_back({d, x, y, z});
  }
  pclose(f);
  if (out.empty()) throw std::runtime_error("no atoms in " + path);
  return out;
}

Material hm_bench() {
  Material m;
  m.density_kg_m3 = 2500;
  m.shear_modulus_pa = 5e6;
  m.poisson_ratio = 0.25;
  m.restitution = 0.5;
  m.static_friction = 0.5;
  m.contact_law = ContactLaw::HertzMindlin;
  return m;
}

Material eepa_paper() {
  Material m = hm_bench();
  m.static_friction = 0.6;
  m.rolling_friction = 0.01;
  m.contact_law = ContactLaw::Eepa;
  m.eepa.pull_off_force_n = -60;
  return m;
}

WorldSettings bench_settings(int threads, double period_x, ContactLaw law) {
  WorldSettings ws;
  ws.dt = 3.5e-5;
  ws.skin = 0.002;
  ws.threads = threads;
  ws.law = law;
  ws.periodic_x = ws.periodic_y = true;
  ws.period_x = period_x;
  ws.period_y = 0.6;
  ws.max_overlap_fraction = 0.9;
  return ws;
}

void add_floor(World& w) {
  WallMaterial wm;  // LAMMPS wall/gran: same elastic constants and friction as the particles
  wm.shear_modulus_pa = 5e6;
  wm.poisson_ratio = 0.25;
  w.set_wall_material(wm);
  Geometry g;
  g.normal = {0, 0, 1};
  w.add_geometry(g);
}

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double rate = 0;  // sphere-steps/s of wall time, best of reps
  double cpu_rate = 0;  // sphere-steps per CPU-second of the process (all threads), best of reps
  double contacts_per_sphere = 0, pairs_per_sphere = 0;
  std::int64_t rebuilds = 0;
  std::size_t bytes_sphere = 0, bytes_pair = 0;
};

template <class Build>
Timing time_world(Build build, int threads, int steps, int reps) {
  Timing t;
  for (int r = 0; r < reps; ++r) {
    World w = build(threads);
    w.step(200);  // warm-up
    const std::int64_t rb0 = w.stats().rebuilds;
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    w.step(steps);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    const double rate = static_cast<double>(w.num_spheres()) * steps / s;
    t.cpu_rate = std::max(t.cpu_rate, static_cast<double>(w.num_spheres()) * steps / (cpu_seconds() - c0));
    if (rate > t.rate) {
      t.rate = rate;
      t.contacts_per_sphere = static_cast<double>(w.stats().contacts) * 2.0 / static_cast<double>(w.num_spheres());
      t.pairs_per_sphere = static_cast<double>(w.stats().pairs) / static_cast<double>(w.num_spheres());
      t.rebuilds = w.stats().rebuilds - rb0;
      t.bytes_sphere = w.bytes_per_sphere();
      t.bytes_pair = w.bytes_per_pair();
    }
  }
  return t;
}

void report(const char* name, std::size_t spheres, const Timing& t1, const Timing& t2, int steps) {
  std::printf("%-40s spheres %7zu | wall: 1 thread %.3g, 2 threads %.3g sphere-steps/s | per CPU-second: 1 thread "
              "%.3g, 2 threads %.3g | contacts/sphere %.2f | list pairs/sphere %.2f (half list) | rebuilds %lld in %d "
              "steps | bytes/sphere %zu (2 thr) | bytes/pair %zu\n",
              name, spheres, t1.rate, t2.rate, t1.cpu_rate, t2.cpu_rate, t1.contacts_per_sphere, t1.pairs_per_sphere,
              static_cast<long long>(t1.rebuilds), steps, t2.bytes_sphere, t2.bytes_pair);
  std::fflush(stdout);
}

// Settles ~20,000 spheres worth of triple clumps in the periodic 0.6 x 0.6 m box with the contact
// law that is then timed (as the bevameter presets do: EEPA from the first contact, so that the
// pull-off bonds form while the clumps land), at the paper's time step 3.5e-5 s, until the mean
// kinetic energy per clump is below 1e-5 J after the free-fall time (at most 1.5 s), and returns
// centres and orientations (the overlap guard is relaxed during the fall only). Switching a Hertz-settled bed to EEPA instead makes every existing
// contact snap in at once (f0 = -60 N on a 0.03 kg clump is ~2000 m/s^2) and trips the guard.
struct ClumpState {
  V3 X;
  Quat q;
  double s;
};
std::vector<ClumpState> prepare_clump_bed(int threads, ContactLaw law) {
  WorldSettings ws = bench_settings(threads, 0.6, law);
  // preparation only: clumps falling 0.6 m hit at ~3.4 m/s and a few first impacts overshoot r;
  // the timed runs that start from this bed use the paper guard (0.9 r) again
  ws.max_overlap_fraction = 5;
  World w(ws);
  add_floor(w);
  const int mat = w.add_material(law == ContactLaw::Eepa ? eepa_paper() : hm_bench());
  const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  std::mt19937_64 rng(1);
  insert_random(w, t, mat, SizeDistribution{1.0, 0.1, 0.75, 1.25}, 6667, {0, 0, 0}, {0.6, 0.6, 0.6}, rng, 2000);
  w.sort_spatially();
  const auto t0 = Clock::now();
  double ke = 0;
  while (w.time() < 1.5) {
    w.step(1000);
    w.sort_spatially();
    ke = w.kinetic_energy() / static_cast<double>(w.num_bodies());
    if (w.time() > 0.5 && ke < 1e-5) break;
  }
  std::printf("clump bed prepared (%s): %zu clumps, %.3f s simulated in %.0f s wall, mean KE %.3g J per clump, "
              "%.2f contacts/sphere\n",
              law == ContactLaw::Eepa ? "EEPA f0 = -60 N" : "Hertz-Mindlin", w.num_bodies(), w.time(),
              std::chrono::duration<double>(Clock::now() - t0).count(), ke,
              2.0 * static_cast<double>(w.stats().contacts) / static_cast<double>(w.num_spheres()));
  std::fflush(stdout);
  std::vector<ClumpState> out;
  for (std::size_t b = 0; b < w.num_bodies(); ++b) out.push_back({w.position(b), w.orientation(b), w.body_scale(b)});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  std::string data = SOILSWEEP_SHARED_DIR "/bench-peers/bed_20k.bench.data.gz";
  int steps = 2000, reps = 3;
  bool big = false, clumps = false, coarse = false, skip_a = false;
  double paper_window = 0;
  int run_threads = 2;  // threads of the --coarse and --paper-window runs
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) data = argv[++i];
    else if (a == "--steps" && i + 1 < argc) steps = std::atoi(argv[++i]);
    else if (a == "--reps" && i + 1 < argc) reps = std::atoi(argv[++i]);
    else if (a == "--big") big = true;
    else if (a == "--clumps") clumps = true;
    else if (a == "--coarse") coarse = true;
    else if (a == "--run-threads" && i + 1 < argc) run_threads = std::atoi(argv[++i]);
    else if (a == "--skip-a") skip_a = true;
    else if (a == "--paper-window" && i + 1 < argc) paper_window = std::atof(argv[++i]);
    else { std::fprintf(stderr, "unknown argument %s\n", a.c_str()); return 2; }
  }
  std::printf("machine: %u hardware threads (std::thread), omp_get_num_procs %d; neighbour list: Verlet half list, "
              "cells of 2 r_max + skin, skin 0.002 m, rebuild on skin/2 displacement\n",
              std::thread::hardware_concurrency(), omp_get_num_procs());
  const std::vector<Sphere> bed = load_bed(data);
  auto build_spheres = [&](int tiles) {
    return [&bed, tiles](int threads) {
      World w(bench_settings(threads, 0.6 * tiles, ContactLaw::HertzMindlin));
      add_floor(w);
      const int mat = w.add_material(hm_bench());
      const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
      for (int k = 0; k < tiles; ++k)
        for (const Sphere& s : bed) w.add_body(t, s.d / 0.02, mat, {s.x + 0.6 * k, s.y, s.z});
      w.sort_spatially();
      return w;
    };
  };
  Timing a1;
  if (!skip_a) {
    a1 = time_world(build_spheres(1), 1, steps, reps);
    const Timing t2 = time_world(build_spheres(1), 2, steps, reps);
    report("(a) Hertz-Mindlin spheres, peer bed", bed.size(), a1, t2, steps);
  }
  if (big) {
    const Timing t1 = time_world(build_spheres(5), 1, steps / 2, reps), t2 = time_world(build_spheres(5), 2, steps / 2, reps);
    report("(a) Hertz-Mindlin spheres, 5 tiles", bed.size() * 5, t1, t2, steps / 2);
  }
  if (clumps) {
    auto build = [](const std::vector<ClumpState>& prep, ContactLaw law) {
      return [&prep, law](int threads) {
        World w(bench_settings(threads, 0.6, law));
        add_floor(w);
        const int mat = w.add_material(law == ContactLaw::Eepa ? eepa_paper() : hm_bench());
        const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
        for (const auto& c : prep) w.add_body(t, c.s, mat, c.X, c.q);
        w.sort_spatially();
        return w;
      };
    };
    // The restart from positions only (velocities and contact history zero) costs the EEPA bed a
    // short re-bonding transient; the 200 warm-up steps of time_world absorb it.
    const auto hprep = prepare_clump_bed(2, ContactLaw::HertzMindlin);
    const Timing h1 = time_world(build(hprep, ContactLaw::HertzMindlin), 1, steps, reps),
                 h2 = time_world(build(hprep, ContactLaw::HertzMindlin), 2, steps, reps);
    report("(b0) Hertz-Mindlin triple clumps", hprep.size() * 3, h1, h2, steps);
    const auto eprep = prepare_clump_bed(2, ContactLaw::Eepa);
    const Timing e1 = time_world(build(eprep, ContactLaw::Eepa), 1, steps, reps),
                 e2 = time_world(build(eprep, ContactLaw::Eepa), 2, steps, reps);
    report("(b) EEPA triple clumps, f0 = -60 N", eprep.size() * 3, e1, e2, steps);
    if (!skip_a) std::printf("per-sphere cost of (b) relative to (a), 1 thread: wall %.2fx, per CPU-second %.2fx (target <= 1.5x)\n",
                a1.rate / e1.rate, a1.cpu_rate / e1.cpu_rate);
  }
  auto load_preset = [](const char* name) {
    setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
    return soilsweep::worker::to_dem_config(soilsweep::spec::load_sim_spec(name));
  };
  if (coarse) {
    Config c = load_preset("coarse");
    c.numerics.threads = run_threads;
    const Result r = run_bevameter(c);
    std::printf("coarse run (%d thread(s)): %lld particles, %lld spheres, %lld steps, wall %.1f s (fill %.1f, settle %.1f, "
                "precompress %.1f, penetrate %.1f), %.3g sphere-steps/s\n",
                run_threads, static_cast<long long>(r.particles), static_cast<long long>(r.spheres), static_cast<long long>(r.steps),
                r.wall_s, r.fill_s, r.settle_s, r.precompress_s, r.penetrate_s, r.sphere_steps_per_s);
  }
  if (paper_window > 0) {
    Config c = load_preset("paper");
    c.numerics.threads = run_threads;
    std::atomic<bool> cancel{false};
    Progress prog;
    Control ctl{&cancel, &prog};
    std::thread stopper([&] {
      // wait for the settle stage, then measure a window
      while (prog.stage.load() < static_cast<int>(Stage::Settle)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const auto t0 = Clock::now();
      const std::int64_t s0 = prog.steps.load();
      std::this_thread::sleep_for(std::chrono::duration<double>(paper_window));
      const double el = std::chrono::duration<double>(Clock::now() - t0).count();
      const std::int64_t ds = prog.steps.load() - s0;
      const double dt = time_step(c);
      const double total_steps = (c.bed.settle_max_time_s + 2 * c.bed.precompression_m / c.bed.compression_speed_m_s +
                                  c.bevameter.duration_s + 0.02) / dt;
      std::printf("paper run (%d thread(s)): %lld steps in a %.1f s window of the settle stage = %.3g s/step, rate %.3g "
                  "sphere-steps/s; full run <= %.3g steps -> projected %.1f h\n",
                  run_threads, static_cast<long long>(ds), el, el / static_cast<double>(ds), prog.sphere_steps_per_s.load(),
                  total_steps, total_steps * el / static_cast<double>(ds) / 3600);
      cancel = true;
    });
    try {
      run_bevameter(c, ctl);
    } catch (const Cancelled&) {
    }
    stopper.join();
  }
  return 0;
}
