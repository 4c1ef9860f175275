// The virtual bevameter (DESIGN.md "The virtual bevameter"; paper section 5): fill, settle,
// trim, pre-compress and withdraw, penetrate at constant speed, porosity at first contact.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "bed_file.hpp"
#include "stage_recorder.hpp"

namespace soilsweep::dem {

// 1.1: particles the bed does not hold are removed before penetration (changes results of 1.0)
// 1.2: every stage ends at rest (KE and force balance), pre-compression from the trimmed surface, no
//      adhesion on the geometry by default, overlap guard -> instability bound + statistics,
//      coarse-graining scale (PHYSICS.md 3.8, 13, 13.1, 14#14)
// 1.3: the compression plate withdraws until it has been clear of the bed for 0.01 s (not the whole
//      stroke); quaternion normalisation and omega from L multiply by reciprocals (LAMMPS's
//      MathExtra): clump orientations differ in the last bits
const char* engine_version() { return "soilsweep-dem 1.4"; }

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::Fill: return "fill";
    case Stage::Settle: return "settle";
    case Stage::Trim: return "trim";
    case Stage::Precompress: return "precompress";
    case Stage::Penetrate: return "penetrate";
    case Stage::Done: return "done";
  }
  return "?";
}

namespace {

// Clock and seconds_since: stage_recorder.hpp

// Assumed solid fraction of a settled bed, used only to choose how many particles to insert.
constexpr double kSettledSolidFraction = 0.58;
// Extra particles inserted so that the settled bed reaches the trim height.
constexpr double kFillMargin = 1.25;
// Solid fraction of the random insertion region (random sequential insertion stays well below jamming).
constexpr double kInsertSolidFraction = 0.3;

struct Runner {
  const Config& cfg;
  const Control& ctl;
  World& w;
  Result& res;
  std::mt19937_64 rng;
  int floor_g = -1, side_g[4] = {-1, -1, -1, -1}, comp_g = -1, plate_g = -1;
  std::int64_t save_steps = 1;
  std::int64_t vtk_counter = 0, save_counter = 0;
  Clock::time_point t0 = Clock::now();
  std::int64_t sphere_steps = 0;

  Runner(const Config& c, const Control& k, World& world, Result& r)
      : cfg(c), ctl(k), w(world), res(r), rng(c.numerics.seed) {}

  void set_stage(Stage s) {
    if (ctl.progress) ctl.progress->stage.store(static_cast<int>(s));
    spdlog::info("stage {} at t = {:.4f} s ({} particles, {} spheres)", stage_name(s), w.time(), w.num_bodies(),
                 w.num_spheres());
  }

  // Advances n steps in chunks, publishing progress, polling cancel, writing VTK frames.
  void advance(std::int64_t n) {
    while (n > 0) {
      const std::int64_t chunk = std::min<std::int64_t>(n, save_steps - (w.steps() % save_steps));
      w.step(chunk);
      sphere_steps += chunk * static_cast<std::int64_t>(w.num_spheres());
      n -= chunk;
      if (w.steps() % save_steps == 0) on_save_point();
      if (ctl.cancel && ctl.cancel->load()) throw Cancelled("run cancelled at step " + std::to_string(w.steps()));
      if (ctl.progress) {
        ctl.progress->sim_time_s.store(w.time());
        ctl.progress->steps.store(w.steps());
        const double el = seconds_since(t0);
        if (el > 0) ctl.progress->sphere_steps_per_s.store(static_cast<double>(sphere_steps) / el);
      }
    }
  }

  void on_save_point() {
    ++save_counter;
    if (cfg.output.vtk_every > 0 && !cfg.output.vtk_dir.empty() && save_counter % cfg.output.vtk_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "particles_%06lld.vtk", static_cast<long long>(vtk_counter++));
      write_vtk(w, (std::filesystem::path(cfg.output.vtk_dir) / name).string());
    }
  }

  double mean_ke() const { return w.num_bodies() ? w.kinetic_energy() / static_cast<double>(w.num_bodies()) : 0.0; }

  double bed_top() const {
    double z = 0;
    for (std::size_t s = 0; s < w.num_spheres(); ++s) z = std::max(z, w.sphere(s).z + w.sphere(s).r);
    return z;
  }

  // ---- stage bookkeeping (stage_recorder.hpp; PHYSICS.md 13, 3.8) -------------------------------
  StageRecorder rec{w};
  StageReport& cur = rec.cur;  // the running stage's report (the rest criterion fills its balance)
  void begin_stage(const char* name, int layer, bool rest_stage) { rec.begin(name, layer, rest_stage); }
  void sample_overlaps() { rec.sample_overlaps(); }
  void end_stage() { res.stages.push_back(rec.end()); }

  double bed_mass() const {
    double mass = 0;
    for (std::size_t b = 0; b < w.num_bodies(); ++b) mass += w.mass(b);
    return mass;
  }
  double bed_weight() const { return bed_mass() * cfg.gravity_m_s2; }
  // Advances n steps one at a time, averaging the vertical forces of the bed on the floor and on the
  // side walls (the force balance of the rest criterion).
  void window_forces(std::int64_t n, double& floor_f, double& side_f) {
    floor_f = side_f = 0;
    for (std::int64_t k = 0; k < n; ++k) {
      advance(1);
      floor_f += -w.geometry(floor_g).force.z;
      for (int sg = 0; sg < 4; ++sg) side_f += -w.geometry(side_g[sg]).force.z;
    }
    floor_f /= static_cast<double>(n);
    side_f /= static_cast<double>(n);
  }

  // A rest stage (PHYSICS.md 13): runs until the mean KE per particle is below the threshold AND the
  // floor and side walls carry the bed's weight within rest_balance_tolerance (5 ms window means),
  // after at least the free-fall time over `fall_height`; at most `time_limit` (then it goes on, with
  // at_rest = false in the report and a warning: the run itself stays valid).
  void rest(const char* name, int layer, double fall_height, double time_limit) {
    begin_stage(name, layer, true);
    const double t_start = w.time();
    const double t_min = std::sqrt(2 * std::max(fall_height, 0.0) / std::max(cfg.gravity_m_s2, 1e-9));
    // 5 ms: long against the contact time (~Rayleigh time) and short against the settling (~0.1 s)
    const std::int64_t window = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.005 / w.dt()));
    const double tol = cfg.bed.rest_balance_tolerance;
    for (;;) {
      const double el = w.time() - t_start;
      const bool last = el >= time_limit;
      if ((el >= t_min && mean_ke() < cfg.bed.settle_ke_per_particle_j) || last) {
        double f = 0, sd = 0;
        window_forces(window, f, sd);
        const double weight = bed_weight(), ke = mean_ke();
        cur.floor_force_n = f;
        cur.side_walls_force_n = sd;
        cur.bed_weight_n = weight;
        cur.balance = weight > 0 ? (f + sd) / weight - 1 : 0;
        cur.mean_ke_j = ke;
        if (ke < cfg.bed.settle_ke_per_particle_j && std::abs(cur.balance) <= tol) {
          cur.at_rest = true;
          spdlog::info("{}: at rest after {:.3f} s: mean KE {:.3g} J per particle, floor {:.2f} N + side walls "
                       "{:.2f} N = weight {:.2f} N {:+.2f} %", name, w.time() - t_start, ke, f, sd, weight,
                       100 * cur.balance);
          break;
        }
        if (last) {
          spdlog::warn("{}: time limit {:.3f} s reached before rest: mean KE {:.3g} J per particle (threshold "
                       "{:.3g}), force balance {:+.2f} % (tolerance {:.2f} %)", name, time_limit, ke,
                       cfg.bed.settle_ke_per_particle_j, 100 * cur.balance, 100 * tol);
          break;
        }
      } else {
        advance(window);
      }
      sample_overlaps();
    }
    end_stage();
  }

  // Fill and settle every layer (pre-compressing all but the top one), trim to the top-layer height,
  // relax briefly and record the wall forces: the settled bed (paper steps 1-2).
  void prepare_settled_bed(const std::vector<Layer>& layers, const std::vector<int>& layer_mat,
                           const std::vector<int>& layer_tmpl) {
    const double Lx = cfg.bed.box_length_x_m, Ly = cfg.bed.box_length_y_m;
    double base = 0, thickness_sum = 0;
    for (std::size_t li = 0; li < layers.size(); ++li) {
      const Layer& L = layers[li];
      const ParticleTemplate& pt = L.particle ? *L.particle : cfg.particle;
      const int mat = layer_mat[li], tmpl = layer_tmpl[li];
      const ClumpTemplate& t = w.template_at(tmpl);
      // E[s^3] of the truncated normal by sampling (deterministic, separate stream)
      double es3 = 0;
      {
        std::mt19937_64 r2(cfg.numerics.seed + 7777 + li);
        for (int k = 0; k < 4000; ++k) es3 += std::pow(draw_scale(pt.size, r2), 3);
        es3 /= 4000;
      }
      const double vmean = t.volume_m3 * es3;
      const bool last = li + 1 == layers.size();
      thickness_sum += L.thickness_m;
      const double target_top = last ? std::max(thickness_sum, cfg.bed.top_layer_height_m) : thickness_sum;
      const double thick = std::max(target_top - base, L.thickness_m);
      std::int64_t count = (cfg.bed.particle_count > 0 && layers.size() == 1)
                               ? cfg.bed.particle_count
                               : static_cast<std::int64_t>(std::ceil(Lx * Ly * thick * kSettledSolidFraction * kFillMargin / vmean));
      const double need = static_cast<double>(count) * vmean / (Lx * Ly * kInsertSolidFraction);
      const double region_top = std::max(li == 0 ? cfg.bed.fill_height_m : 0.0, base + need);
      if (region_top > cfg.bed.fill_height_m + 1e-12)
        spdlog::info("layer {}: insertion region raised to {:.3f} m to hold {} particles", li, region_top, count);
      // Deposition at the fine bed's Bond number (coarse_graining_keep_bond_number): this layer's
      // adhesion x deposition_adhesion_factor while it fills and settles, its own from the trim on.
      const Material final_material = w.material_at(mat);
      const double dep = cfg.deposition_adhesion_factor;
      if (dep != 1.0) {
        Material m = final_material;
        m.eepa.pull_off_force_n *= dep;
        m.eepa.surface_energy_j_m2 *= dep;
        w.set_material(mat, m);
        spdlog::info("layer {}: deposition at the fine bed's Bond number: pull-off force {:.4g} N while it "
                     "fills and settles, {:.4g} N from its trim on", li, m.eepa.pull_off_force_n,
                     final_material.eepa.pull_off_force_n);
      }
      set_stage(Stage::Fill);
      const auto tf = Clock::now();
      const double top = insert_random(w, tmpl, mat, pt.size, count, {0, 0, base}, {Lx, Ly, region_top}, rng, 2000);
      res.fill_s += seconds_since(tf);
      spdlog::info("layer {}: {} particles inserted up to {:.3f} m", li, count, top);
      w.sort_spatially();
      set_stage(Stage::Settle);
      const auto ts = Clock::now();
      rest("settle", static_cast<int>(li), top - base, cfg.bed.settle_max_time_s);
      if (dep != 1.0) w.set_material(mat, final_material);
      w.sort_spatially();  // the bed has moved since the fill's order (cache locality, issue 22)
      res.settle_s += seconds_since(ts);
      if (!last) {
        // A lower layer is filled with a margin like the whole bed; trim it to its thickness (as the
        // top layer is trimmed to top_layer_height_m below), else it settles ~1.5x too thick and
        // the layers above come out thinner than asked.
        std::vector<char> rm(w.num_bodies(), 0);
        std::size_t n = 0;
        for (std::size_t b = 0; b < w.num_bodies(); ++b)
          if (w.position(b).z > target_top) { rm[b] = 1; ++n; }
        if (n > 0) w.remove_bodies(rm);
        spdlog::info("layer {}: trimmed {} particles above {:.3f} m", li, n, target_top);
      }
      if (!last && L.precompression_m > 0) {
        set_stage(Stage::Precompress);
        compress(L.precompression_m, target_top, static_cast<int>(li));
      }
      base = bed_top();
    }

    // ---- trim to the top-layer height, short relaxation, forces on the walls -------------------
    set_stage(Stage::Trim);
    {
      std::vector<char> rm(w.num_bodies(), 0);
      std::size_t n = 0;
      for (std::size_t b = 0; b < w.num_bodies(); ++b)
        if (w.position(b).z > cfg.bed.top_layer_height_m) { rm[b] = 1; ++n; }
      w.remove_bodies(rm);
      w.sort_spatially();
      spdlog::info("trimmed {} particles above {:.3f} m; bed top {:.4f} m", n, cfg.bed.top_layer_height_m, bed_top());
      if (bed_top() < cfg.bed.top_layer_height_m - 4 * w.max_sphere_radius())
        spdlog::warn("settled bed top {:.3f} m is below the top-layer height {:.3f} m", bed_top(),
                     cfg.bed.top_layer_height_m);
    }
    rest("trim", static_cast<int>(layers.size()) - 1, 0.0, cfg.bed.settle_max_time_s);
    {
      const StageReport& t = res.stages.back();
      res.base_force_after_settle_n = t.floor_force_n;
      res.side_walls_vertical_force_after_settle_n = t.side_walls_force_n;
      const double mass = bed_mass();
      res.bed_mass_kg = mass;
      spdlog::info("bed {:.3f} kg (weight {:.2f} N): base carries {:.2f} N, side walls {:.2f} N", mass,
                   mass * cfg.gravity_m_s2, res.base_force_after_settle_n, res.side_walls_vertical_force_after_settle_n);
    }
    w.sort_spatially();  // sorted where the settled bed is held, so that sorting a restored one changes nothing
  }

  // A prepared bed (bed_file.hpp): the measures and stage reports of its preparation, then the World's state.
  std::string snapshot() const {
    const BedMeta m{res.base_force_after_settle_n, res.side_walls_vertical_force_after_settle_n, res.bed_mass_kg,
                    res.fill_s, res.settle_s, res.sphere_steps_reused + sphere_steps, save_counter, vtk_counter, 0};
    std::string out = encode_bed_header(m, res.stages);
    std::string state;
    w.save_state(state);
    out += state;
    return out;
  }

  void restore(const std::string& bytes, const std::string& key) {
    const std::string what = "bed checkpoint " + key.substr(0, 12);
    BedMeta m;
    std::vector<StageReport> stages;
    const std::size_t at = decode_bed_header(bytes, what, m, stages);
    w.load_state(bytes.substr(at), what);
    w.sort_spatially();  // a no-op for a bed held sorted (as this program holds them)
    res.stages = std::move(stages);
    res.base_force_after_settle_n = m.base_force_n;
    res.side_walls_vertical_force_after_settle_n = m.side_force_n;
    res.bed_mass_kg = m.bed_mass_kg;
    res.sphere_steps_reused = m.cost_sphere_steps;
    save_counter = m.save_counter;
    vtk_counter = m.vtk_counter;
  }

  // Pre-compression (paper step 2): the compression plate starts above the highest grain and moves
  // down to `depth` below the trimmed surface `surface` (PHYSICS.md 13: measured from the trimmed
  // surface, not from the highest grain), withdraws to its start height and on until no particle
  // touches it; then the released bed rests (it springs back: the elastic part of each contact's
  // overlap recovers, and a plate that starts while grains are in flight loses stroke).
  void compress(double depth, double surface, int layer) {
    begin_stage("compress", layer, false);
    const double speed = cfg.bed.compression_speed_m_s;
    const double top = std::max(bed_top(), surface);
    const double travel = top - (surface - depth);
    Geometry& g = w.geometry(comp_g);
    g.point = {0.5 * cfg.bed.box_length_x_m, 0.5 * cfg.bed.box_length_y_m, top};
    g.active = true;
    g.velocity = {0, 0, -speed};
    w.geometry_changed();
    const std::int64_t n = static_cast<std::int64_t>(std::ceil(travel / speed / w.dt()));
    const std::int64_t chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.005 / w.dt()));
    for (std::int64_t k = 0; k < n; k += chunk) {
      advance(std::min(chunk, n - k));
      sample_overlaps();
    }
    cur.plate_lowest_z_m = w.geometry(comp_g).point.z;
    spdlog::info("compression plate at {:.4f} m ({:.4f} m below the trimmed surface {:.4f} m; started at {:.4f} m)",
                 w.geometry(comp_g).point.z, depth, surface, top);
    // Withdrawal (engine 1.3): up at the same speed until no particle has touched the plate for
    // kClearS (the bed springs back by a few mm; beyond that the plate moves through empty space and
    // is taken away), at most to its start height and on (grains lifted by an adhesive plate).
    w.geometry(comp_g).velocity = {0, 0, speed};
    constexpr double kClearS = 0.01;
    const std::int64_t clear_needed = std::max<std::int64_t>(10, static_cast<std::int64_t>(std::ceil(kClearS / w.dt())));
    const std::int64_t guard = 2 * n + 1;
    std::int64_t clear = 0;
    for (std::int64_t k = 0; k < guard && clear < clear_needed; k += 10) {
      advance(10);
      clear = std::abs(w.geometry(comp_g).force.z) > 0 ? 0 : clear + 10;
      if (k % chunk < 10) sample_overlaps();
    }
    cur.withdraw_m = w.geometry(comp_g).point.z - cur.plate_lowest_z_m;
    w.geometry(comp_g).velocity = {};
    w.geometry(comp_g).active = false;
    w.geometry_changed();
    end_stage();
    rest("rest after compression", layer, depth, cfg.bed.settle_max_time_s);
    w.sort_spatially();
  }
};

}  // namespace

Result run_bevameter(const Config& cfg_in, const Control& ctl) {
  validate(cfg_in);
  const Config cfg = coarse_grained(cfg_in);  // PHYSICS.md 13.1; identical to cfg_in at scale 1
  if (cfg_in.coarse_graining_scale > 1)
    spdlog::info("coarse-graining scale {:.3g}: sphere radius {:.4g} m (nominal {:.4g} m), f0 {:.4g} N (nominal {:.4g} N)",
                 cfg_in.coarse_graining_scale, cfg.particle.sphere_radius_m, cfg_in.particle.sphere_radius_m,
                 cfg.material.eepa.pull_off_force_n, cfg_in.material.eepa.pull_off_force_n);
  Result res;
  const auto t_run = Clock::now();
  const double dt = time_step(cfg);
  const double rmin = smallest_sphere_radius(cfg);
  WorldSettings ws;
  ws.dt = dt;
  ws.gravity = {0, 0, -cfg.gravity_m_s2};
  ws.skin = cfg.numerics.skin_m > 0 ? cfg.numerics.skin_m : 0.1 * rmin;
  ws.threads = cfg.numerics.threads;
  ws.law = cfg.material.contact_law;
  ws.max_overlap_fraction = cfg.numerics.max_overlap_fraction;
  ws.max_speed = cfg.numerics.max_speed_m_s;
  ws.resort_rebuilds = 20;  // issue 22: keep the memory order spatial as the bed moves
  ws.precision = cfg.numerics.precision;
  World w(ws);
  w.set_wall_material(cfg.wall);
  Runner run(cfg, ctl, w, res);
  run.save_steps = std::max<std::int64_t>(1, std::llround(cfg.bevameter.save_interval_s / dt));
  spdlog::info("dt = {:.4g} s (stability limit {:.4g} s), skin {:.4g} m, {} thread(s){}", dt, max_stable_time_step(cfg),
               ws.skin, w.settings().threads, ws.precision == Precision::Mixed ? ", mixed precision (float contact history)" : "");

  const double Lx = cfg.bed.box_length_x_m, Ly = cfg.bed.box_length_y_m;
  Geometry g;
  g.point = {0, 0, 0};
  g.normal = {0, 0, 1};
  run.floor_g = w.add_geometry(g);
  g.point = {0, 0, 0}; g.normal = {1, 0, 0}; run.side_g[0] = w.add_geometry(g);
  g.point = {Lx, 0, 0}; g.normal = {-1, 0, 0}; run.side_g[1] = w.add_geometry(g);
  g.point = {0, 0, 0}; g.normal = {0, 1, 0}; run.side_g[2] = w.add_geometry(g);
  g.point = {0, Ly, 0}; g.normal = {0, -1, 0}; run.side_g[3] = w.add_geometry(g);
  g.point = {0.5 * Lx, 0.5 * Ly, cfg.bed.box_height_m}; g.normal = {0, 0, -1}; g.active = false;
  run.comp_g = w.add_geometry(g);
  Geometry plate;
  plate.kind = Geometry::Kind::Disc;
  plate.radius = 0.5 * cfg.bevameter.diameter_m;
  plate.thickness = cfg.bevameter.plate_thickness_m;
  plate.normal = {0, 0, 1};
  plate.active = false;
  run.plate_g = w.add_geometry(plate);

  // ---- materials and templates of every layer, registered before anything is filled (a restored
  // bed needs them in the same order) ----------------------------------------------------------
  std::vector<Layer> layers = cfg.bed.layers;
  if (layers.empty()) layers.push_back(Layer{cfg.bed.top_layer_height_m, std::nullopt, std::nullopt, 0.0});
  std::vector<int> layer_mat, layer_tmpl;
  for (const Layer& L : layers) {
    const Material& m = L.material ? *L.material : cfg.material;
    const ParticleTemplate& pt = L.particle ? *L.particle : cfg.particle;
    layer_mat.push_back(w.add_material(m));
    layer_tmpl.push_back(w.add_template(make_template(pt.shape, pt.sphere_radius_m, pt.sphere_spacing_m, m.density_kg_m3)));
  }
  const double total_budget = cfg.bed.settle_max_time_s * static_cast<double>(layers.size()) +
                              2 * cfg.bed.precompression_m / std::max(cfg.bed.compression_speed_m_s, 1e-9) +
                              cfg.bevameter.duration_s;
  if (ctl.progress) ctl.progress->total_time_s.store(total_budget);

  // ---- bed reuse: start from the latest prepared bed held under this run's keys ---------------
  const BedReuse* beds = ctl.beds && ctl.beds->store ? ctl.beds : nullptr;
  enum class From { None, Settled, Precompressed } from = From::None;
  if (beds && beds->load) {
    const std::pair<const std::string*, From> tries[] = {{&beds->precompressed_key, From::Precompressed},
                                                        {&beds->settled_key, From::Settled}};
    for (const auto& [key, stage] : tries) {
      std::string bytes;
      if (key->empty() || !beds->store->load(*key, bytes)) continue;
      try {
        run.restore(bytes, *key);
      } catch (const Error& e) {
        spdlog::warn("{}; discarded, preparing the bed again", e.what());
        beds->store->discard(*key);
        BedReuse again = *beds;
        again.load = false;
        Control c2 = ctl;
        c2.beds = &again;
        return run_bevameter(cfg_in, c2);
      }
      from = stage;
      res.reused_bed = stage == From::Precompressed ? "precompressed" : "settled";
      spdlog::info("bed reuse: starting from the {} bed {} ({} spheres, t = {:.4f} s, {} sphere-steps saved)",
                   res.reused_bed, key->substr(0, 12), w.num_spheres(), w.time(), res.sphere_steps_reused);
      break;
    }
  }

  if (from == From::None) {
    run.prepare_settled_bed(layers, layer_mat, layer_tmpl);
    if (beds && !beds->settled_key.empty()) beds->store->store(beds->settled_key, run.snapshot());
  }

  // ---- pre-compression ------------------------------------------------------------------------
  if (from != From::Precompressed && cfg.bed.precompression_m > 0) {
    run.set_stage(Stage::Precompress);
    const auto tp = Clock::now();
    // the pre-compression and its rest may take their own step; the stored bed has the bed's again
    const double dtc = precompression_time_step(cfg), dtb = w.dt();
    if (dtc != dtb) {
      spdlog::info("pre-compression time step {:.4g} s (bed {:.4g} s)", dtc, dtb);
      w.set_dt(dtc);
    }
    run.compress(cfg.bed.precompression_m, cfg.bed.top_layer_height_m, static_cast<int>(layers.size()) - 1);
    w.set_dt(dtb);
    res.precompress_s = seconds_since(tp);
    if (beds && !beds->precompressed_key.empty()) beds->store->store(beds->precompressed_key, run.snapshot());
  }

  // ---- penetration ----------------------------------------------------------------------------
  run.set_stage(Stage::Penetrate);
  run.begin_stage("penetrate", static_cast<int>(layers.size()) - 1, false);
  if (const double dtp = penetration_time_step(cfg); dtp != w.dt()) {
    spdlog::info("penetration time step {:.4g} s (bed {:.4g} s)", dtp, w.dt());
    w.set_dt(dtp);
    run.save_steps = std::max<std::int64_t>(1, std::llround(cfg.bevameter.save_interval_s / dtp));
    res.dt_s = dtp;
  }
  if (cfg.numerics.penetration_precision == Precision::Mixed && w.precision() != Precision::Mixed) {
    spdlog::info("plate stage in mixed precision (the bed in {})", precision_name(w.precision()));
    w.set_precision(Precision::Mixed);
  }
  const auto tpen = Clock::now();
  {
    // Particles the bed does not hold (lifted off by the adhesive compression plate and left in the
    // air when it withdrew, or still in flight) would set the plate's start height and the sinkage
    // origin: the curve would start on one loose particle (docs/reproduction-findings.md 1). The
    // paper's bed has none; remove them.
    const std::vector<char> rm = detached_bodies(w, 0.0, 0.01 * rmin);
    const auto n = std::count(rm.begin(), rm.end(), char{1});
    if (n > 0) {
      double zmax = 0;
      for (std::size_t b = 0; b < w.num_bodies(); ++b)
        if (rm[b]) zmax = std::max(zmax, w.position(b).z);
      w.remove_bodies(rm);
      spdlog::info("removed {} particle(s) not held by the bed (highest at z = {:.4f} m; bed top {:.4f} m)", n, zmax,
                   run.bed_top());
    }
  }
  const double R = 0.5 * cfg.bevameter.diameter_m, area = M_PI * R * R;
  const double cx = 0.5 * Lx, cy = 0.5 * Ly;
  double surface = 0;
  for (std::size_t s = 0; s < w.num_spheres(); ++s) {
    const SphereState& p = w.sphere(s);
    const double dx = p.x - cx, dy = p.y - cy;
    if (dx * dx + dy * dy <= (R + p.r) * (R + p.r)) surface = std::max(surface, p.z + p.r);
  }
  const double ht = 0.5 * cfg.bevameter.plate_thickness_m;
  {
    Geometry& P = w.geometry(run.plate_g);
    P.point = {cx, cy, surface + cfg.bevameter.start_gap_m + ht};
    P.velocity = {0, 0, -cfg.bevameter.speed_m_s};
    P.active = true;
    w.geometry_changed();
  }
  const double t_pen0 = w.time();
  const std::int64_t nsave = std::llround(cfg.bevameter.duration_s / cfg.bevameter.save_interval_s);
  double z_first = 0, peak = 0;
  bool touched = false, unloading = false;
  std::size_t next_unload = 0;
  std::vector<double> unload_at = cfg.bevameter.unload_at_sinkage_m;
  std::sort(unload_at.begin(), unload_at.end());
  const double region_r = 0.5 * cfg.bed.porosity_region_fraction * std::min(Lx, Ly);
  for (std::int64_t k = 0; k < nsave; ++k) {
    // Engine 1.4: until the plate touches, step by step: the sinkage origin is the plate's height at
    // the first step with a plate force (resolution speed x dt), not at the first saved sample with
    // one (up to speed x save_interval low: 1 mm at 0.1 m/s and 0.01 s, which shifted p(0.05 m) by up
    // to 2 %; bench/README.md "Mixed precision"). The steps are the same, one call each.
    for (std::int64_t q = 0; q < run.save_steps; ++q) {
      if (touched) {
        run.advance(run.save_steps - q);
        break;
      }
      run.advance(1);
      const Geometry& P = w.geometry(run.plate_g);
      if (P.force.z == 0) continue;
      touched = true;
      z_first = P.point.z - ht;
      const double margin = 2 * w.max_sphere_radius();
      const Porosity por = measure_porosity(w, cx, cy, region_r, margin, z_first - margin,
                                            cfg.bed.porosity_samples, cfg.numerics.seed);
      res.porosity = por.union_sampled;
      res.porosity_stderr = por.stderr_;
      res.porosity_mass_based = por.mass_based;
      spdlog::info("first plate contact at z = {:.4f} m: porosity {:.4f} +- {:.4f} (union sampling, {} points, "
                   "cylinder r = {:.3f} m, z {:.3f}..{:.3f} m), mass-based {:.4f}",
                   z_first, por.union_sampled, por.stderr_, por.samples, region_r, por.z_lo, por.z_hi,
                   por.mass_based);
    }
    run.sample_overlaps();
    const Geometry& P = w.geometry(run.plate_g);
    TraceSample s{};
    s.t_s = w.time() - t_pen0;
    s.plate_z_m = P.point.z - ht;
    s.force_n = P.force.z;
    s.pressure_pa = s.force_n / area;
    s.sinkage_m = touched ? z_first - s.plate_z_m : 0.0;
    res.trace.push_back(s);
    // optional unload-reload cycles
    peak = std::max(peak, s.force_n);
    Geometry& Pm = w.geometry(run.plate_g);
    if (!unloading && next_unload < unload_at.size() && touched && s.sinkage_m >= unload_at[next_unload]) {
      unloading = true;
      Pm.velocity = {0, 0, cfg.bevameter.speed_m_s};
    } else if (unloading && s.force_n <= cfg.bevameter.unload_fraction * peak) {
      unloading = false;
      ++next_unload;
      Pm.velocity = {0, 0, -cfg.bevameter.speed_m_s};
    }
  }
  res.penetrate_s = seconds_since(tpen);
  run.end_stage();
  if (!touched) spdlog::warn("the bevameter plate never touched the bed");
  run.set_stage(Stage::Done);

  res.spheres = static_cast<std::int64_t>(w.num_spheres());
  res.particles = static_cast<std::int64_t>(w.num_bodies());
  res.steps = w.steps();
  if (res.dt_s == 0) res.dt_s = dt;
  res.wall_s = seconds_since(t_run);
  res.sphere_steps = run.sphere_steps;
  res.sphere_steps_per_s = res.wall_s > 0 ? static_cast<double>(run.sphere_steps) / res.wall_s : 0;
  return res;
}

}  // namespace soilsweep::dem
