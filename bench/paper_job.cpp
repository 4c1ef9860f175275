// What one paper-fidelity job costs (issue 22 item 6; bench/README.md "paper-job"):
//   paper_job [--preset NAME|FILE] [--set path=value]... [--plates D1,D2] [--threads T] [--beds DIR] [--json FILE] [--log-level debug]
// runs one grid point of a preset (default `paper`) on each plate diameter, the way a worker runs the
// sweep's jobs: through the worker's bed library (worker::BedCache in DIR, default
// build/paper-job-beds, keys = spec::bed_keys as the worker computes them), so the first plate
// prepares (or takes from the library) the settled bed and pre-compresses it, and the second plate
// starts from that pre-compressed bed. Prints every stage (simulated time, steps, wall time, rest),
// then per plate the sphere-steps, rate, k and n, and the job's cost: the settled bed (made once per
// friction x pull-off, shared by the 18 jobs of its grid row) apart from the job proper
// (pre-compression + both penetrations). Machine: cores and load average are printed. --json writes the
// same measurement for `soilsweep reproduce --paper-job FILE` (docs/reproduction.md's cost section).
// --plate-precision mixed is --set numerics.penetration_precision=MIXED (an A/B of the precision on one
// bed): the beds are those of the spec as given (keys and preparation unchanged), the plate stages run in
// mixed precision from them (the double bed's contact histories and sphere records rounded to float once);
// a spec with numerics.precision: MIXED instead prepares its own beds in mixed precision, under its own keys.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/bed_cache.hpp"
#include "soilsweep/worker/sim_config.hpp"

using namespace soilsweep;

namespace {
std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a;
  f >> a;
  return a.empty() ? "?" : a;
}
}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  std::string preset = "paper", beds = "build/paper-job-beds", json_path;
  std::vector<std::string> sets;
  std::vector<double> plates = {0.2, 0.4};
  int threads = 2;
  bool plate_mixed = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) { std::fprintf(stderr, "paper_job: %s needs a value\n", a.c_str()); return 2; }
    const std::string v = argv[++i];
    if (a == "--preset") preset = v;
    else if (a == "--set") sets.push_back(v);
    else if (a == "--threads") threads = std::atoi(v.c_str());
    else if (a == "--beds") beds = v;
    else if (a == "--json") json_path = v;
    else if (a == "--log-level") spdlog::set_level(spdlog::level::from_str(v));  // debug: per-stage list statistics
    else if (a == "--plate-precision") {
      dem::Precision pr = dem::Precision::Double;
      if (!dem::parse_precision(v, pr)) { std::fprintf(stderr, "paper_job: --plate-precision must be double or mixed\n"); return 2; }
      plate_mixed = pr == dem::Precision::Mixed;
    }
    else if (a == "--plates") {
      plates.clear();
      std::stringstream ss(v);
      for (std::string d; std::getline(ss, d, ',');) plates.push_back(std::atof(d.c_str()));
    } else { std::fprintf(stderr, "paper_job: unknown option %s\n", a.c_str()); return 2; }
  }
  if (threads < 1 || plates.empty()) { std::fprintf(stderr, "paper_job: --threads >= 1 and one plate at least\n"); return 2; }
  try {
    setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 0);
    v1::SimSpec base = spec::load_sim_spec(preset);
    for (const auto& s : sets) spec::apply_set(base, s, "--set");
    if (plate_mixed) base.mutable_numerics()->set_penetration_precision(v1::MIXED);
    worker::BedCache library(beds, 64LL << 30);
    std::printf("paper-job: preset %s, %u cores, %d threads, load %s, bed library %s\n", preset.c_str(),
                std::thread::hardware_concurrency(), threads, load_average().c_str(), beds.c_str());
    for (const auto& s : sets) std::printf("  --set %s\n", s.c_str());
    if (plate_mixed) std::printf("  --plate-precision mixed (numerics.penetration_precision: the beds in double, the plate stages in mixed precision)\n");
    double job_wall = 0, library_wall = 0, job_ss = 0, library_ss = 0;
    nlohmann::ordered_json doc, jplates = nlohmann::ordered_json::array(), jstages = nlohmann::ordered_json::array();
    const std::time_t now = std::time(nullptr);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    doc["tool"] = "bench/paper_job";
    doc["preset"] = preset;
    doc["sets"] = sets;
    doc["engine"] = dem::engine_version();
    doc["measured_at"] = when;
    doc["cores"] = std::thread::hardware_concurrency();
    doc["threads"] = threads;
    doc["load_at_start"] = load_average();
    doc["plate_precision"] = base.numerics().penetration_precision() == v1::MIXED || base.numerics().precision() == v1::MIXED ? "mixed" : "double";
    double library_bed_s = NAN, precompression_s = NAN;
    // written after every plate (a run stopped after the first keeps what it measured); "complete"
    // once every plate ran
    auto write_json = [&](bool complete) {
      if (json_path.empty()) return;
      doc["complete"] = complete;
      doc["load_at_end"] = load_average();
      doc["library_bed_s"] = library_bed_s;
      doc["precompression_s"] = precompression_s;
      doc["job_s"] = job_wall;
      doc["plates"] = jplates;
      doc["stages"] = jstages;
      std::ofstream out(json_path);
      out << doc.dump(2) << "\n";
      if (!out) throw std::runtime_error("cannot write " + json_path);
    };
    for (double d : plates) {
      v1::SimSpec s = base;
      s.mutable_bevameter()->set_diameter_m(d);
      s.mutable_numerics()->set_threads(threads);
      spec::validate(s, "paper_job");
      dem::Config c = worker::to_dem_config(s);
      const spec::BedKeys k = spec::bed_keys(s, threads, dem::engine_version());
      std::printf("plate %.3g m: bed keys settled %s, pre-compressed %s (files KEY.bed in %s)\n", d, k.settled.c_str(),
                  k.precompressed.c_str(), beds.c_str());
      std::fflush(stdout);
      dem::BedReuse reuse;
      reuse.store = &library;
      reuse.settled_key = k.settled;
      reuse.precompressed_key = k.precompressed;
      dem::Control ctl;
      ctl.beds = &reuse;
      const dem::Result r = dem::run_bevameter(c, ctl);
      std::printf("\nplate %.3g m: started from bed '%s' (%lld spheres at the plate stage, dt %.3g s)\n", d,
                  r.reused_bed.c_str(), static_cast<long long>(r.spheres), r.dt_s);
      std::printf("  %-26s %5s %9s %9s %9s %6s %8s\n", "stage", "layer", "sim s", "steps", "wall s", "rest", "balance");
      for (const auto& st : r.stages)
        std::printf("  %-26s %5d %9.4f %9lld %9.1f %6s %+8.4f\n", st.name.c_str(), st.layer, st.sim_time_s,
                    static_cast<long long>(st.steps), st.wall_s, st.rest_stage ? (st.at_rest ? "yes" : "NO") : "-",
                    st.balance);
      // Stages the run computed itself (a reused bed lists its stages with the wall time they cost
      // when it was made): a run from the settled bed computes the pre-compression and penetration.
      double prep = 0, settle = 0, pen = 0;
      const bool from_settled = r.reused_bed == "settled", from_pre = r.reused_bed == "precompressed";
      for (const auto& st : r.stages) {
        if (st.name == "penetrate") pen += st.wall_s;
        else if (st.name == "settle" || st.name == "trim") settle += st.wall_s;  // the settled bed (fill inside settle)
        else prep += st.wall_s;                                                  // compress, rest after compression
      }
      const fitting::PowerFit f = [&] {
        std::vector<double> z, p;
        for (const auto& t : r.trace) z.push_back(t.sinkage_m), p.push_back(t.pressure_pa);
        return fitting::fit_bernstein(z, p);
      }();
      std::printf("  wall %.1f s this run (library bed %.1f s%s, pre-compression %.1f s%s, penetration %.1f s); "
                  "%.4g sphere-steps computed, %.4g sphere-steps/s; k = %.5g kN/m^(n+2), n = %.4f, porosity %.4f\n",
                  r.wall_s, settle, (from_settled || from_pre) ? " reused, not run" : "", prep,
                  from_pre ? " reused, not run" : "", pen, static_cast<double>(r.sphere_steps), r.sphere_steps_per_s,
                  f.ok ? f.k / 1e3 : NAN, f.ok ? f.n : NAN, r.porosity);
      for (const auto& st : r.stages)
        jstages.push_back({{"plate_m", d}, {"name", st.name}, {"layer", st.layer}, {"sim_s", st.sim_time_s},
                           {"steps", st.steps}, {"wall_s", st.wall_s}, {"rest_stage", st.rest_stage},
                           {"at_rest", st.at_rest}, {"balance", st.balance}});
      // what the stages cost when they were made (a reused bed brings its own stage reports)
      if (std::isnan(library_bed_s)) library_bed_s = settle;
      if (std::isnan(precompression_s)) precompression_s = prep;
      jplates.push_back({{"diameter_m", d}, {"reused_bed", r.reused_bed}, {"spheres", r.spheres}, {"dt_s", r.dt_s},
                         {"penetration_s", pen}, {"sphere_steps", r.sphere_steps},
                         {"sphere_steps_per_s", r.sphere_steps_per_s}, {"k_kn", f.ok ? f.k / 1e3 : 0.0},
                         {"n", f.ok ? f.n : 0.0}, {"porosity", r.porosity}});
      job_wall += pen + (from_pre ? 0 : prep);
      write_json(false);
      if (!from_settled && !from_pre) library_wall += settle;
      job_ss += static_cast<double>(r.sphere_steps);
      library_ss += static_cast<double>(r.sphere_steps_reused);
    }
    std::printf("\none job (pre-compression + %zu penetrations, settled bed from the library): %.1f s = %.1f min wall on "
                "%d threads; the settled bed itself: %.1f s (0 when the library held it; one per friction x pull-off)\n",
                plates.size(), job_wall, job_wall / 60, threads, library_wall);
    std::printf("sphere-steps computed by this job: %.4g (reused checkpoints had cost %.4g); load now %s\n", job_ss,
                library_ss, load_average().c_str());
    write_json(true);
    if (!json_path.empty()) std::printf("measurement written to %s\n", json_path.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_job: %s\n", e.what());
    return 1;
  }
}
