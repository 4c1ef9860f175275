// soilsweep plot [CURVE.csv] [--db FILE --job ID ...] -o out.png [--log] [--raw] [--title T]
// p-z curves with their fitted Bernstein law, like the paper's Figures 10-14, drawn by gnuplot run
// as a subprocess. Measured trials: mean sinkage per pressure level with +-1 sd bars (the
// trial-to-trial spread), optionally every raw point, and the law combined over the trials; simulated jobs from the database: the
// recorded curve as points. Fits as lines. Writes OUT.dat and OUT.gp next to the PNG; without
// gnuplot (or SOILSWEEP_GNUPLOT pointing elsewhere) it says so, keeps those files and exits 2.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "fit_common.hpp"
#include "soilsweep/analysis/gnuplot.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/trials.hpp"

namespace soilsweep::cli {
namespace gnuplot = analysis::gnuplot;
namespace {

using fitcmd::kKilo;
using namespace soilsweep::fitting;

struct PlotArgs {
  std::string curve, db, out, title;
  std::vector<std::int64_t> jobs;
  bool log = false, raw = false, no_fit = false;
};

// One gnuplot data block and how to draw it.
struct Block {
  std::string data;   // rows "x y [dx]"
  std::string style;  // gnuplot "using ... with ..." part
  std::string title;
};

using gnuplot::fmt;

std::string law_rows(double k, double n, double zmax) { return gnuplot::law_rows(k, n, zmax, 1, 120); }

std::string fit_title(const CombinedFit& f) {
  return fmt("fit k = %.0f kN/m^{n+2}, n = %.3f", f.k.value * kKilo, f.n.value) +
         fmt(" (mean of %.0f trial fits), R^2 = %.3f", f.trials, f.r2);
}

void measured_blocks(const PlotArgs& a, std::vector<Block>& blocks) {
  const MeasuredData data = fitcmd::read_curve_file(a.curve);
  int color = 1 + static_cast<int>(blocks.size());
  for (const PlateData& p : prepare_plates(data)) {
    const std::string lc = " lc " + std::to_string(color++);
    const std::string plate = fmt("d = %.3f m", p.diameter_m);
    if (a.raw) {
      Block raw;
      for (size_t i = 0; i < p.pooled.z_m.size(); ++i)
        raw.data += fmt("%.6g %.6g\n", p.pooled.z_m[i] * 1e3, p.pooled.p_pa[i] * kKilo);
      raw.style = "using 1:2 with points pt 1 ps 0.3" + lc;
      raw.title = plate + ", raw trial points";
      blocks.push_back(raw);
    }
    Block avg;
    for (size_t i = 0; i < p.averaged.p_pa.size(); ++i)
      avg.data += fmt("%.6g %.6g %.6g\n", p.averaged.z_mean_m[i] * 1e3, p.averaged.p_pa[i] * kKilo,
                      p.averaged.z_sd_m[i] * 1e3);
    avg.style = "using 1:2:3 with xerrorbars pt 7 ps 0.7" + lc;
    avg.title = plate + ", mean of " + std::to_string(p.averaged.trials) + " trials +- 1 sd";
    if (!avg.data.empty()) blocks.push_back(avg);
    if (a.no_fit) continue;
    // The combined law of the trials (trials.hpp): the geometric mean of the trial curves.
    const CombinedFit f = combine_trials(p.trials);
    if (!f.ok) {
      std::fprintf(stderr, "soilsweep: %s plate %.4g m: no fit drawn: %s\n", a.curve.c_str(), p.diameter_m,
                   f.message.c_str());
      continue;
    }
    // Drawn to the deepest trial mean (beyond it only the softest trials record: the load cap).
    double z_draw = f.z_max_m;
    if (!p.averaged.z_mean_m.empty())
      z_draw = *std::max_element(p.averaged.z_mean_m.begin(), p.averaged.z_mean_m.end());
    blocks.push_back(Block{law_rows(f.k.value, f.n.value, z_draw), "using 1:2 with lines lw 2" + lc,
                           plate + ", " + fit_title(f)});
  }
}

void db_blocks(const PlotArgs& a, std::vector<Block>& blocks) {
  try {
    auto d = db::Database::open(a.db, {db::OpenMode::ReadOnly});
    analysis::LoadOptions lo;
    lo.fitted_only = false;
    lo.job_ids = a.jobs;
    const auto runs = analysis::load_runs(d, {}, lo);
    int color = 1 + static_cast<int>(blocks.size());
    for (std::int64_t id : a.jobs) {
      const analysis::StoredRun* run = nullptr;
      for (const auto& v : runs)
        if (v.row.job_id == id) run = &v;
      if (!run) throw ExitCode{fail("--job " + std::to_string(id) + ": no stored result with this job id in " + a.db)};
      const db::ResultView* r = &run->row;
      const std::string lc = " lc " + std::to_string(color++);
      const std::string name = "job " + std::to_string(id) + fmt(" (d = %.3f m)", r->diameter_m);
      Block c;
      double zmax = 0;
      for (const auto& p : run->trace) {
        if (!(p.sinkage_m() >= 0)) continue;
        c.data += fmt("%.6g %.6g\n", p.sinkage_m() * 1e3, p.pressure_pa() * kKilo);
        zmax = std::max(zmax, p.sinkage_m());
      }
      c.style = "using 1:2 with points pt 6 ps 0.5" + lc;
      c.title = name + ", simulated";
      if (!c.data.empty()) blocks.push_back(c);
      if (!a.no_fit && r->fit_ok && zmax > 0)
        blocks.push_back(Block{law_rows(r->k_si, r->n, zmax), "using 1:2 with lines lw 2" + lc,
                               name + fmt(", fit k = %.0f kN/m^{n+2}, n = %.3f", r->k_si * kKilo, r->n)});
    }
  } catch (const db::Error& e) {
    throw ExitCode{fail("--db " + a.db + ": " + e.what())};
  }
}

}  // namespace

void register_plot(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand("plot", "Plot p-z curves with fitted laws to a PNG (gnuplot)");
  cmd->add_option("curve", a->curve, "Measured curve CSV (format: shared/data/README.md)");
  auto* dbo = cmd->add_option("--db", a->db, "SQLite soil-response database (with --job)");
  auto* jo = cmd->add_option("--job", a->jobs, "Job id(s) whose stored curve and fit to draw (repeatable)");
  dbo->needs(jo);
  jo->needs(dbo);
  cmd->add_option("-o,--output", a->out, "Output PNG")->required();
  cmd->add_option("--title", a->title, "Plot title");
  cmd->add_flag("--log", a->log, "Log-log axes");
  cmd->add_flag("--raw", a->raw, "Also draw every raw trial point");
  cmd->add_flag("--no-fit", a->no_fit, "Do not draw fitted laws");
  cmd->callback([a] {
    if (a->curve.empty() && a->db.empty()) throw ExitCode{fail("give CURVE.csv and/or --db FILE --job ID")};
    std::vector<Block> blocks;
    if (!a->curve.empty()) measured_blocks(*a, blocks);
    if (!a->db.empty()) db_blocks(*a, blocks);
    if (blocks.empty()) throw ExitCode{fail("nothing to plot")};
    std::string base = a->out;
    if (base.size() > 4 && base.substr(base.size() - 4) == ".png") base.resize(base.size() - 4);
    const std::string dat = base + ".dat", gp = base + ".gp";
    {
      std::ofstream d(dat);
      if (!d) throw ExitCode{fail(dat + ": cannot write")};
      d << "# soilsweep plot data: sinkage_mm pressure_kPa [sinkage_sd_mm]; blocks separated by two blank lines\n";
      for (size_t i = 0; i < blocks.size(); ++i) d << "# block " << i << ": " << blocks[i].title << "\n" << blocks[i].data << "\n\n";
    }
    {
      std::ofstream g(gp);
      if (!g) throw ExitCode{fail(gp + ": cannot write")};
      g << "set terminal pngcairo size 960,680 enhanced font ',11'\n";
      g << "set output " << gnuplot::quote(a->out) << "\n";
      g << "set xlabel 'sinkage z [mm]'\nset ylabel 'pressure p [kPa]'\nset key left top box opaque\nset grid\n";
      if (a->log) g << "set logscale xy\n";
      else g << "set xrange [0:*]\nset yrange [0:*]\n";
      const std::string title = a->title.empty() ? (a->curve.empty() ? a->db : a->curve) : a->title;
      g << "set title " << gnuplot::quote(title) << " noenhanced\n";
      g << "plot ";
      for (size_t i = 0; i < blocks.size(); ++i)
        g << (i ? ", \\\n     " : "") << gnuplot::quote(dat) << " index " << i << " " << blocks[i].style << " title "
          << gnuplot::quote(blocks[i].title);
      g << "\n";
    }
    const std::string exe = gnuplot::find();
    if (exe.empty()) {
      std::fprintf(stderr,
                   "soilsweep: gnuplot not found (install Debian package gnuplot-nox, or set SOILSWEEP_GNUPLOT); "
                   "wrote the data %s and the script %s, no PNG\n", dat.c_str(), gp.c_str());
      throw ExitCode{2};
    }
    const int rc = gnuplot::run(exe, gp);
    if (rc != 0) throw ExitCode{fail(exe + " " + gp + " failed (exit " + std::to_string(rc) + "); data in " + dat)};
    std::printf("wrote %s (data %s, script %s)\n", a->out.c_str(), dat.c_str(), gp.c_str());
  });
}

}  // namespace soilsweep::cli
