// soilsweep run (SPEC_FILE | --preset NAME) [--set path=value ...] --out DIR [--vtk EVERY]
// Runs one virtual bevameter test and writes DIR/trace.csv and DIR/summary.json.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"

namespace soilsweep::cli {
namespace {

struct RunArgs {
  std::string spec_file, preset, out;
  std::vector<std::string> sets;
  int vtk_every = 0;
  bool quiet = false;
};

void write_trace(const std::filesystem::path& p, const dem::Result& r) {
  std::ofstream f(p);
  f << "t_s,plate_z_m,force_N,pressure_Pa,sinkage_m\n";
  char line[256];
  for (const auto& s : r.trace) {
    std::snprintf(line, sizeof line, "%.6g,%.9g,%.9g,%.9g,%.9g\n", s.t_s, s.plate_z_m, s.force_n, s.pressure_pa,
                  s.sinkage_m);
    f << line;
  }
  if (!f) throw ExitCode{fail("cannot write " + p.string())};
}

void write_summary(const std::filesystem::path& p, const dem::Result& r, const std::string& name) {
  std::ofstream f(p);
  auto num = [](double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.10g", std::isfinite(v) ? v : 0.0);
    return std::string(b);
  };
  f << "{\n"
    << "  \"name\": \"" << name << "\",\n"
    << "  \"engine_version\": \"" << dem::engine_version() << "\",\n"
    << "  \"porosity\": " << num(r.porosity) << ",\n"
    << "  \"porosity_stderr\": " << num(r.porosity_stderr) << ",\n"
    << "  \"porosity_mass_based\": " << num(r.porosity_mass_based) << ",\n"
    << "  \"spheres\": " << r.spheres << ",\n"
    << "  \"particles\": " << r.particles << ",\n"
    << "  \"steps\": " << r.steps << ",\n"
    << "  \"dt_s\": " << num(r.dt_s) << ",\n"
    << "  \"wall_s\": " << num(r.wall_s) << ",\n"
    << "  \"fill_s\": " << num(r.fill_s) << ",\n"
    << "  \"settle_s\": " << num(r.settle_s) << ",\n"
    << "  \"precompress_s\": " << num(r.precompress_s) << ",\n"
    << "  \"penetrate_s\": " << num(r.penetrate_s) << ",\n"
    << "  \"sphere_steps_per_s\": " << num(r.sphere_steps_per_s) << ",\n"
    << "  \"bed_mass_kg\": " << num(r.bed_mass_kg) << ",\n"
    << "  \"base_force_after_settle_N\": " << num(r.base_force_after_settle_n) << ",\n"
    << "  \"side_walls_vertical_force_after_settle_N\": " << num(r.side_walls_vertical_force_after_settle_n) << ",\n"
    << "  \"trace_points\": " << r.trace.size() << ",\n"
    << "  \"stages\": [";
  // every stage of the procedure (engine 1.2, PHYSICS.md 13): cost, rest criterion, overlap statistics
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    const auto& st = r.stages[i];
    f << (i ? ",\n" : "\n") << "    {\"name\": \"" << st.name << "\", \"layer\": " << st.layer
      << ", \"sim_time_s\": " << num(st.sim_time_s) << ", \"wall_s\": " << num(st.wall_s) << ", \"steps\": " << st.steps
      << ", \"rest_stage\": " << (st.rest_stage ? "true" : "false") << ", \"at_rest\": " << (st.at_rest ? "true" : "false")
      << ", \"mean_ke_J\": " << num(st.mean_ke_j) << ", \"floor_force_N\": " << num(st.floor_force_n)
      << ", \"side_walls_force_N\": " << num(st.side_walls_force_n) << ", \"bed_weight_N\": " << num(st.bed_weight_n)
      << ", \"balance\": " << num(st.balance) << ", \"max_overlap_fraction\": " << num(st.max_overlap_fraction)
      << ", \"p99_overlap_fraction\": " << num(st.p99_overlap_fraction);
    if (st.name == "compress")
      f << ", \"plate_lowest_z_m\": " << num(st.plate_lowest_z_m) << ", \"withdraw_m\": " << num(st.withdraw_m);
    f << "}";
  }
  f << (r.stages.empty() ? "]\n" : "\n  ]\n") << "}\n";
  if (!f) throw ExitCode{fail("cannot write " + p.string())};
}

void run_command(const RunArgs& a) {
  if (a.spec_file.empty() == a.preset.empty()) throw ExitCode{fail("run: give exactly one of SPEC_FILE or --preset NAME", 2)};
  const std::string source = a.preset.empty() ? a.spec_file : a.preset;
  v1::SimSpec spec;
  dem::Config cfg;
  try {
    spec = spec::load_sim_spec(source);
    for (const auto& s : a.sets) spec::apply_set(spec, s, "--set");
    spec::validate(spec, source);
    cfg = worker::to_dem_config(spec);
    dem::validate(cfg);
  } catch (const spec::SpecError& e) {
    throw ExitCode{fail(e.what())};
  } catch (const dem::Error& e) {
    throw ExitCode{fail(source + ": " + e.what())};
  }
  const std::filesystem::path out(a.out);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw ExitCode{fail("--out " + a.out + ": cannot create directory: " + ec.message())};
  if (a.vtk_every > 0) {
    cfg.output.vtk_dir = (out / "vtk").string();
    cfg.output.vtk_every = a.vtk_every;
    std::filesystem::create_directories(cfg.output.vtk_dir, ec);
  }
  dem::Progress progress;
  std::atomic<bool> done{false};
  dem::Control ctl;
  ctl.progress = &progress;
  const auto t0 = std::chrono::steady_clock::now();
  // progress line on the terminal: simulated time, stage, ETA
  std::thread reporter([&] {
    while (!done.load()) {
      for (int k = 0; k < 20 && !done.load(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (done.load() || a.quiet) break;
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double st = progress.sim_time_s.load(), tot = progress.total_time_s.load();
      const double eta = st > 0 && tot > st ? el * (tot - st) / st : 0;
      std::fprintf(stderr, "[%s] sim %.3f / <=%.3f s, step %lld, %.3g sphere-steps/s, elapsed %.0f s, ETA <= %.0f s\n",
                   dem::stage_name(static_cast<dem::Stage>(progress.stage.load())), st, tot,
                   static_cast<long long>(progress.steps.load()), progress.sphere_steps_per_s.load(), el, eta);
    }
  });
  dem::Result r;
  try {
    r = dem::run_bevameter(cfg, ctl);
  } catch (const std::exception& e) {
    done = true;
    reporter.join();
    throw ExitCode{fail(source + ": " + e.what())};
  }
  done = true;
  reporter.join();
  write_trace(out / "trace.csv", r);
  write_summary(out / "summary.json", r, spec.name());
  std::printf("%s: %lld particles (%lld spheres), %lld steps of %.3g s in %.1f s (%.3g sphere-steps/s); porosity %.4f "
              "+- %.4f; %zu trace points -> %s\n",
              spec.name().c_str(), static_cast<long long>(r.particles), static_cast<long long>(r.spheres),
              static_cast<long long>(r.steps), r.dt_s, r.wall_s, r.sphere_steps_per_s, r.porosity, r.porosity_stderr,
              r.trace.size(), out.string().c_str());
}

}  // namespace

void register_run(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run one virtual bevameter test (fill, settle, trim, pre-compress, penetrate)");
  cmd->add_option("spec", a->spec_file, "SimSpec file (.textproto or .json)");
  cmd->add_option("--preset", a->preset, "Preset name (tiny, coarse, paper)");
  cmd->add_option("--set", a->sets, "Override a field by path, e.g. --set material.static_friction=0.4")->take_all();
  cmd->add_option("--out", a->out, "Output directory for trace.csv and summary.json")->required();
  cmd->add_option("--vtk", a->vtk_every, "Write a VTK frame of the particles every EVERY save intervals (DIR/vtk/)");
  cmd->add_flag("--quiet", a->quiet, "No progress lines");
  cmd->callback([a] { run_command(*a); });
}

}  // namespace soilsweep::cli
