// Figures of `soilsweep reproduce`: the paper's Figures 10-13 layout (one multiplot per pre-compression
// and plate diameter: pull-off force across, static friction down; recorded p-z points and the fitted
// Bernstein law in each panel) and the Figure 14 match. Same gnuplot subprocess as `soilsweep plot`
// (gnuplot.hpp); the data and script of each figure are kept next to its PNG.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "soilsweep/analysis/gnuplot.hpp"
#include "soilsweep/analysis/reproduce.hpp"

namespace soilsweep::analysis::reproduce {
namespace {

using fitting::GridAxis;

constexpr double kMm = 1e3, kKpa = 1e-3;

using gnuplot::fmt;

// Fitted law from z = 0 to zmax as rows "z_mm p_kPa".
std::string law_rows(double k, double n, double zmax) { return gnuplot::law_rows(k, n, zmax, 0, 80); }

std::string point_rows(const Curve& c) {
  std::string s;
  for (const auto& p : c) s += fmt("%.6g %.6g\n", p.sinkage_m() * kMm, p.pressure_pa() * kKpa);
  return s;
}

double curve_zmax(const Curve& c) {
  const auto by_z = [](const v1::TracePoint& a, const v1::TracePoint& b) { return a.sinkage_m() < b.sinkage_m(); };
  return c.empty() ? 0.0 : std::max_element(c.begin(), c.end(), by_z)->sinkage_m();
}
double curve_pmax(const Curve& c) {
  const auto by_p = [](const v1::TracePoint& a, const v1::TracePoint& b) { return a.pressure_pa() < b.pressure_pa(); };
  return c.empty() ? 0.0 : std::max_element(c.begin(), c.end(), by_p)->pressure_pa();
}

struct Files {
  std::string base, png, dat, gp;
};

Files files_for(const Inputs& in, const std::string& name) {
  Files f;
  f.base = in.figures_dir + "/" + name;
  f.png = f.base + ".png";
  f.dat = f.base + ".dat";
  f.gp = f.base + ".gp";
  return f;
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream o(path);
  o << text;
  return static_cast<bool>(o);
}

// One Figures 10-13 panel grid; returns the gnuplot script (data written to files.dat).
std::string grid_script(const Inputs& in, const Figure& fig, const Files& files, std::string& data) {
  double xmax = 0, ymax = 0;
  for (const auto& row : fig.panels)
    for (const Job* j : row) {
      if (!j) continue;
      const Curve& c = curve_of(in, j->job_id);
      xmax = std::max(xmax, curve_zmax(c));
      ymax = std::max(ymax, std::max(curve_pmax(c), j->soil.k_si * std::pow(curve_zmax(c), j->soil.n)));
    }
  const std::size_t rows = fig.panels.size(), cols = fig.pull_offs.size();
  std::string g;
  g += fmt("set terminal pngcairo size %.0f,%.0f enhanced font ',10'\n", 360.0 * cols + 80, 280.0 * rows + 90);
  g += "set output " + gnuplot::quote(files.png) + "\n";
  const std::string title =
      fmt("Figure %.0f layout: pre-compression %.3g m, plate %.3g m", fig.paper_number, fig.precompression_m,
          fig.diameter_m) +
      fmt(" (paper: %.3f m, %.1f m)", fig.paper_precompression_m, fig.paper_diameter_m) + ", sweep " + in.sweep +
      ". Pull-off force (POF) across, static friction (SF) down";
  // Explicit margins leave room for the figure title above the first row of panel titles.
  g += fmt("set multiplot layout %.0f,%.0f rowsfirst margins 0.06,0.98,0.05,", rows, cols) +
       fmt("%.3f spacing 0.06,%.3f title ", 1.0 - 80.0 / (280.0 * rows + 90), 0.25 / rows) + gnuplot::quote(title) +
       " noenhanced\n";
  g += fmt("set xrange [0:%.6g]\nset yrange [0:%.6g]\n", std::max(xmax * kMm, 1e-3), std::max(ymax * kKpa * 1.05, 1e-3));
  g += "set grid\nset key left top samplen 1 spacing 0.9 font ',8'\n";
  g += "set xlabel 'sinkage z [mm]' offset 0,0.5\nset ylabel 'p [kPa]' offset 1.5,0\n";
    int block = 0;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) {
      const Job* j = fig.panels[r][c];
      g += "set title " +
           gnuplot::quote(fmt("SF %.3g, POF %.3g N", fig.frictions[r], fig.pull_offs[c]) + (j ? "" : " (no result)")) +
           " noenhanced\n";
      if (!j) {
        g += "plot 1/0 notitle\n";
        continue;
      }
      const Curve& cv = curve_of(in, j->job_id);
      data += fmt("# block %.0f: job %.0f, recorded curve\n", block, static_cast<double>(j->job_id)) + point_rows(cv) +
              "\n\n";
      data += fmt("# block %.0f: fitted law\n", block + 1) + law_rows(j->soil.k_si, j->soil.n, curve_zmax(cv)) + "\n\n";
      g += "plot " + gnuplot::quote(files.dat) + fmt(" index %.0f using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4'", block) +
           " title 'DEM', \\\n     " + gnuplot::quote(files.dat) +
           fmt(" index %.0f using 1:2 with lines lw 2 lc rgb '#d62728' title ", block + 1) +
           gnuplot::quote(fmt("k = %.0f, n = %.2f", j->soil.k_si * kKpa, j->soil.n)) + "\n";
      block += 2;
    }
  g += "unset multiplot\n";
  return g;
}

// Figure 14: the field law and the soils that Eq. 6 and L2 select, on the match's depth range.
std::string match_script(const Inputs& in, const Files& files, std::string& data) {
  const FieldMatch& m = in.match;
  double zmax = m.z_hi_m;
  std::string g = "set terminal pngcairo size 900,650 enhanced font ',11'\nset output " + gnuplot::quote(files.png) + "\n";
  g += "set title " +
       gnuplot::quote(fmt("Figure 14: field response k = %.0f kN/m^(n+2), n = %.2f and the selected soils",
                           fitting::paper::kFieldKSi * kKpa, fitting::paper::kFieldN) +
                       fmt(" (plate %.3g m)", m.diameter_m)) +
       " noenhanced\n";
  g += "set xlabel 'sinkage z [mm]'\nset ylabel 'pressure p [kPa]'\nset grid\nset key left top box opaque\n";
  std::vector<std::pair<const Job*, std::string>> picks{{m.eq6, "Eq. 6"}, {m.l2, "L2 (log)"}};
  int block = 0;
  std::string plot;
  const char* colors[] = {"#d62728", "#2ca02c"};
  for (std::size_t i = 0; i < picks.size(); ++i) {
    const Job* j = picks[i].first;
    if (!j || (i == 1 && j == m.eq6)) continue;
    const Curve& c = curve_of(in, j->job_id);
    std::string pts;
    for (const auto& p : c)
      if (p.sinkage_m() <= zmax * 1.0000001) pts += fmt("%.6g %.6g\n", p.sinkage_m() * kMm, p.pressure_pa() * kKpa);
    data += fmt("# block %.0f: job %.0f\n", block, static_cast<double>(j->job_id)) + pts + "\n\n";
    data += fmt("# block %.0f: fit\n", block + 1) + law_rows(j->soil.k_si, j->soil.n, zmax) + "\n\n";
    const std::string who = (i == 1 || m.l2 != m.eq6) ? picks[i].second : std::string("Eq. 6 and L2");
    const std::string name = who + fmt(": SF %.3g, POF %.3g N, ", j->soil.value(GridAxis::friction),
                                       j->soil.value(GridAxis::pull_off)) +
                             fmt("pre-compression %.3g m", j->soil.value(GridAxis::precompression));
    const std::string color = std::string("'") + colors[i] + "'";
    plot += (plot.empty() ? "plot " : ", \\\n     ") + gnuplot::quote(files.dat) +
            fmt(" index %.0f using 1:2 with points pt 6 ps 0.7 lc rgb ", block) + color + " title " +
            gnuplot::quote(name + ", DEM") + ", \\\n     " + gnuplot::quote(files.dat) +
            fmt(" index %.0f using 1:2 with lines lw 2 lc rgb ", block + 1) + color + " title " +
            gnuplot::quote(fmt("k = %.0f, n = %.2f", j->soil.k_si * kKpa, j->soil.n));
    block += 2;
  }
  data += fmt("# block %.0f: field law\n", block) +
          law_rows(fitting::paper::kFieldKSi, fitting::paper::kFieldN, zmax) + "\n\n";
  plot += (plot.empty() ? "plot " : ", \\\n     ") + gnuplot::quote(files.dat) +
          fmt(" index %.0f using 1:2 with lines lw 3 dt 2 lc rgb 'black' title ", block) +
          gnuplot::quote(fmt("field: k = %.0f, n = %.2f (Variable hill climb, dry)", fitting::paper::kFieldKSi * kKpa,
                             fitting::paper::kFieldN));
  g += fmt("set xrange [0:%.6g]\nset yrange [0:*]\n", zmax * kMm) + plot + "\n";
  return g;
}

}  // namespace

bool write_figures(Inputs& in) {
  std::vector<std::pair<Files, std::string>> scripts;
  for (auto& fig : in.figures) {
    const Files files = files_for(in, fmt("figure-%.0f", fig.paper_number));
    std::string data = "# soilsweep reproduce: sinkage_mm pressure_kPa; blocks separated by two blank lines\n";
    const std::string g = grid_script(in, fig, files, data);
    if (!write_text(files.dat, data) || !write_text(files.gp, g)) {
      in.figures_problem = "cannot write " + files.dat;
      return false;
    }
    fig.png = files.png;
    fig.script = files.gp;
    fig.data = files.dat;
    scripts.push_back({files, g});
  }
  if (in.match.eq6) {
    const Files files = files_for(in, "figure-14");
    std::string data = "# soilsweep reproduce: sinkage_mm pressure_kPa; blocks separated by two blank lines\n";
    const std::string g = match_script(in, files, data);
    if (!write_text(files.dat, data) || !write_text(files.gp, g)) {
      in.figures_problem = "cannot write " + files.dat;
      return false;
    }
    in.match.png = files.png;
    scripts.push_back({files, g});
  }
  const std::string exe = gnuplot::find();
  if (exe.empty()) {
    in.figures_problem = "gnuplot not found (install Debian package gnuplot-nox, or set SOILSWEEP_GNUPLOT); wrote the "
                         "data and scripts in " + in.figures_dir + ", no PNG";
    return false;
  }
  for (const auto& [files, g] : scripts) {
    const int rc = gnuplot::run(exe, files.gp);
    if (rc != 0) {
      in.figures_problem = exe + " " + files.gp + " failed (exit " + std::to_string(rc) + ")";
      return false;
    }
  }
  return true;
}

}  // namespace soilsweep::analysis::reproduce
