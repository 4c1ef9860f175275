// One run of the numerical speed-up study (issue 8 item 3; bench/study/run-speedup-study.sh):
// the `coarse` preset on a scaled bed, at a given plate speed and time-step fraction, fitted to
// p = k z^n (paper Eq. 5). Prints one tab-separated line:
//   speed_m_s fraction seed dt_s k n k_se n_se r2 porosity porosity_se inertial_number p_end_pa
//   sinkage_m spheres steps sphere_steps wall_s diameter_m penetration_sphere_steps
//   precompression_steps precompression_wall_s (the pre-compression and its rest, as the bed recorded them)
//   speedup_study --speed V --fraction F [--seed S] [--scale X] [--threads T] [--fixed-bed DIR]
//                 [--preset NAME] [--diameter D] [--precision double|mixed] [--precompression-fraction F]
//                 [--compression-speed V]
// --precision (numerics.precision): with --fixed-bed, the plate stage only
// (numerics.penetration_precision), from the fixed bed prepared in double (which must exist: a double run
// prepares it), so the A/B is the precision's alone; without it, the whole run.
// --preset: the preset to scale (default coarse); --diameter: the plate diameter in m after scaling
// (default: the preset's, scaled). The fixed bed does not depend on the plate, so two plates share it.
// --fixed-bed DIR: the bed (fill, settle, pre-compression) is prepared once at 6 % of the Rayleigh
// time and kept in DIR (bed reuse); every run then starts from that same bed and only the
// penetration runs at --fraction (numerics.penetration_rayleigh_fraction) and --speed.
// --precompression-fraction F (with --fixed-bed): the pre-compression and its rest at F x the Rayleigh
// time (numerics.precompression_rayleigh_fraction), from the same settled bed, kept under its own key.
// --compression-speed V: the compression plate at V m/s (bed.compression_speed_m_s; default the
// preset's); with --fixed-bed, from the same settled bed, its pre-compressed bed under its own key.
// --scale X multiplies the box lengths, the bed height, the pre-compression, the plate diameter and
// the sinkage (plate travel) of the preset by X (particles keep their size); the study uses 0.6.
// Inertial number at the end of penetration: I = gamma_dot d / sqrt(p / rho) with gamma_dot = v / D
// (plate speed over plate diameter), d the volume-equivalent diameter of a mean particle, p the
// mean plate pressure over the last 10 % of the sinkage.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "soilsweep/dem/clump.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"

using namespace soilsweep;

namespace {
// Prepared beds as files in one directory (the study's fixed bed).
class DirStore final : public dem::BedStore {
 public:
  explicit DirStore(std::string dir) : dir_(std::move(dir)) { std::filesystem::create_directories(dir_); }
  bool load(const std::string& key, std::string& bytes) override {
    std::ifstream f(dir_ + "/" + key + ".bed", std::ios::binary);
    if (!f) return false;
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    return true;
  }
  void store(const std::string& key, const std::string& bytes) override {
    const std::string tmp = dir_ + "/" + key + ".bed.tmp";
    std::ofstream(tmp, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::filesystem::rename(tmp, dir_ + "/" + key + ".bed");
  }
  void discard(const std::string& key) override { std::filesystem::remove(dir_ + "/" + key + ".bed"); }

 private:
  std::string dir_;
};
}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  double speed = 0.1, fraction = 0.15, scale = 0.6;
  int threads = 1;
  std::uint64_t seed = 1;
  std::string fixed_bed, preset = "coarse";
  double diameter = 0;
  bool mixed = false;
  double pre_fraction = 0, compression_speed = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--speed") speed = std::atof(v);
    else if (k == "--fraction") fraction = std::atof(v);
    else if (k == "--seed") seed = std::strtoull(v, nullptr, 10);
    else if (k == "--scale") scale = std::atof(v);
    else if (k == "--threads") threads = std::atoi(v);
    else if (k == "--fixed-bed") fixed_bed = v;
    else if (k == "--preset") preset = v;
    else if (k == "--diameter") diameter = std::atof(v);
    else if (k == "--precompression-fraction") pre_fraction = std::atof(v);
    else if (k == "--compression-speed") {
      compression_speed = std::atof(v);
      if (!(compression_speed > 0)) {
        std::fprintf(stderr, "speedup_study: --compression-speed must be a speed > 0 in m/s (got %s)\n", v);
        return 2;
      }
    }
    else if (k == "--precision") {
      dem::Precision pr = dem::Precision::Double;
      if (!dem::parse_precision(v, pr)) {
        std::fprintf(stderr, "speedup_study: --precision must be double or mixed (got %s)\n", v);
        return 2;
      }
      mixed = pr == dem::Precision::Mixed;
    }
    else { std::fprintf(stderr, "speedup_study: unknown option %s\n", k.c_str()); return 2; }
  }
  try {
    setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
    dem::Config c = worker::to_dem_config(spec::load_sim_spec(preset));
    const double travel = c.bevameter.speed_m_s * c.bevameter.duration_s * scale;  // sinkage budget, m
    c.bed.box_length_x_m *= scale;
    c.bed.box_length_y_m *= scale;
    c.bed.box_height_m *= scale;
    c.bed.fill_height_m *= scale;
    c.bed.top_layer_height_m *= scale;
    c.bed.precompression_m *= scale;
    c.bevameter.diameter_m = diameter > 0 ? diameter : c.bevameter.diameter_m * scale;
    c.bevameter.speed_m_s = speed;
    if (compression_speed > 0) c.bed.compression_speed_m_s = compression_speed;
    c.bevameter.duration_s = travel / speed;
    c.numerics.time_step_s = 0;
    c.numerics.rayleigh_fraction = fraction;
    c.numerics.seed = seed;
    c.numerics.threads = threads;
    // Engine 1.2: the preset's instability bound applies (PHYSICS.md 3.8; engine 1.1 studies set 0.9 here).
    dem::Control ctl;
    std::unique_ptr<DirStore> store;
    dem::BedReuse reuse;
    if (!fixed_bed.empty()) {
      c.numerics.rayleigh_fraction = 0.06;  // the bed's step, the same for every run
      c.numerics.penetration_rayleigh_fraction = fraction;
      store = std::make_unique<DirStore>(fixed_bed);
      const std::string key = "study-" + preset + "-seed" + std::to_string(seed) + "-scale" + std::to_string(scale) + "-threads" +
                              std::to_string(threads);
      reuse.store = store.get();
      reuse.settled_key = key + "-settled";
      // a pre-compression of its own step (numerics.precompression_rayleigh_fraction) from the same settled bed
      c.numerics.precompression_rayleigh_fraction = pre_fraction;
      std::string pre_tail = pre_fraction > 0 ? "-pcf" + std::to_string(pre_fraction) : "";
      if (compression_speed > 0) pre_tail += "-cs" + std::to_string(compression_speed);
      reuse.precompressed_key = c.bed.precompression_m > 0 ? key + "-precompressed" + pre_tail : "";
      ctl.beds = &reuse;
      std::string bytes;
      if (mixed && !store->load(reuse.precompressed_key.empty() ? reuse.settled_key : reuse.precompressed_key, bytes))
        throw std::runtime_error("--precision mixed with --fixed-bed needs the fixed bed in " + fixed_bed +
                                 " (prepared by a double run of the same preset, seed, scale and threads)");
    }
    if (mixed) (fixed_bed.empty() ? c.numerics.precision : c.numerics.penetration_precision) = dem::Precision::Mixed;
    const dem::Result r = dem::run_bevameter(c, ctl);
    std::vector<double> z, p;
    double zmax = 0;
    for (const auto& s : r.trace) zmax = std::max(zmax, s.sinkage_m);
    double pend = 0;
    int nend = 0;
    for (const auto& s : r.trace) {
      z.push_back(s.sinkage_m);
      p.push_back(s.pressure_pa);
      if (s.sinkage_m >= 0.9 * zmax) pend += s.pressure_pa, ++nend;
    }
    pend /= std::max(nend, 1);
    const fitting::PowerFit f = fitting::fit_bernstein(z, p);
    double pen_ss = 0;  // sphere-steps of the plate stage alone (what the speed and fraction change)
    double pre_steps = 0, pre_wall = 0;  // steps and wall s of the pre-compression and its rest (stored with the bed)
    for (const auto& st : r.stages) {
      if (st.name == "penetrate") pen_ss += static_cast<double>(st.steps) * static_cast<double>(r.spheres);
      if (st.name == "compress" || st.name == "rest after compression") {
        pre_steps += static_cast<double>(st.steps);
        pre_wall += st.wall_s;
      }
    }
    const dem::ClumpTemplate t = dem::make_template(c.particle.shape, c.particle.sphere_radius_m,
                                                    c.particle.sphere_spacing_m, c.material.density_kg_m3);
    const double d = std::cbrt(6 * t.volume_m3 / std::numbers::pi);
    const double inertial = (speed / c.bevameter.diameter_m) * d / std::sqrt(std::max(pend, 1e-9) / c.material.density_kg_m3);
    std::printf("%g\t%g\t%llu\t%.4g\t%.6g\t%.5f\t%.4g\t%.4f\t%.4f\t%.5f\t%.5f\t%.3g\t%.5g\t%.4f\t%lld\t%lld\t%.4g\t%.1f\t%g\t%.4g\t%.0f\t%.1f\n",
                speed, fraction, static_cast<unsigned long long>(seed), r.dt_s, f.ok ? f.k : NAN, f.ok ? f.n : NAN,
                f.k_se, f.n_se, f.r2, r.porosity, r.porosity_stderr, inertial, pend, zmax,
                static_cast<long long>(r.spheres), static_cast<long long>(r.steps),
                static_cast<double>(r.spheres) * static_cast<double>(r.steps), r.wall_s, c.bevameter.diameter_m, pen_ss, pre_steps, pre_wall);
    return f.ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "speedup_study: %s\n", e.what());
    return 1;
  }
}
