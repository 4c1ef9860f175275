// The reports of a calibration (calibrate.hpp): terminal text, --json, and the plot of the best
// soil's curves against the target.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/analysis/gnuplot.hpp"
#include "soilsweep/analysis/json.hpp"

namespace soilsweep::analysis::calibrate {
namespace {

constexpr double kKilo = 1e-3;  // N -> kN

std::string f(const char* fmt, double a, double b = 0, double c = 0) { return gnuplot::fmt(fmt, a, b, c); }

const char* batch_name(int b) { return b == 0 ? "catalogue" : b == 1 ? "initial design" : "expected improvement"; }

}  // namespace

std::string report_text(const Report& r) {
  std::string o;
  o += "target: " + r.target.source + " (" + r.target.kind + ", " + std::to_string(r.target.plates.size()) +
       " plate(s); scatter " + f("%.3g", r.target.scatter) + " in ln p)\n";
  o += "simulations: " + std::to_string(r.runs_new) + " run, " + std::to_string(r.runs_reused) +
       " reused from the database (" + std::to_string(r.runs_reused_own) + " by an earlier run of this calibration), " + std::to_string(r.runs_failed) + " failed; " +
       std::to_string(r.evaluations.size()) + " of " + std::to_string(r.lattice_points) + " lattice soils evaluated (" +
       std::to_string(r.jobs_per_point) + " job(s) each)\n";
  o += "stopped: " + r.stop_reason + "\n";
  for (const auto& w : r.warnings) o += "warning: " + w + "\n";
  if (r.best < 0) return o + "no soil to report\n";
  const Evaluation& b = r.evaluations[static_cast<size_t>(r.best)];
  o += "best soil (misfit " + f("%.4f", b.misfit) + " = RMS over plates of the L2 log-pressure distance):\n";
  for (size_t a = 0; a < r.axis_paths.size(); ++a) {
    o += "  ";
    o += r.axis_paths[a];
    o += " = " + f("%.6g", b.values[a]) + "\n";
  }
  o += "  plate_m  target k_kN/m^n+2  target n  sim k_kN/m^n+2  sim n  l2_log\n";
  for (size_t p = 0; p < r.target.plates.size(); ++p) {
    const auto& tp = r.target.plates[p];
    o += f("  %7.4g", tp.diameter_m) + f("  %17.6g", tp.k * kKilo) + f("  %8.4f", tp.n) + f("  %14.6g", b.plate_k[p] * kKilo) +
         f("  %5.3f", b.plate_n[p]) + f("  %6.4f\n", b.plate_misfits[p]);
  }
  o += "  jobs:";
  for (const auto& k : b.job_keys) {
    o += ' ';
    o.append(k, 0, 12);
  }
  o += "\n";
  if (!r.axes.empty() && r.region_threshold <= 0) {
    o += "consistent with the data: not estimated (no surrogate); every axis NOT DETERMINED so far\n";
  } else if (!r.axes.empty()) {
    o += "consistent with the data (surrogate: misfit possibly below " + f("%.4f", r.region_threshold) + "; " +
         std::to_string(r.region_points) + " of " + std::to_string(r.lattice_points) + " lattice soils; noise " +
         f("%.3g", r.noise_sd) + " in ln p):\n";
    for (const auto& v : r.axes)
      o += "  " + v.path + ": " + f("%.6g", v.lo) + " .. " + f("%.6g", v.hi) + (v.determined ? "" : "  NOT DETERMINED by the data") +
           f("  (misfit varies by %.3g along this axis alone)\n", v.sensitivity);
    bool any = false;
    for (const auto& v : r.axes) any = any || !v.determined;
    if (any) o += "  axes marked NOT DETERMINED: the data cannot tell their values apart (ill-posed on those axes)\n";
  }
  return o;
}

std::string report_json(const Report& r) {
  auto num = [](double v) { return json_number(v, kFitDigits); };
  Json j;
  j["target"] = {{"source", r.target.source}, {"kind", r.target.kind}, {"scatter_ln_p", num(r.target.scatter)}};
  if (r.target.kind == "bekker") {
    j["target"]["kc_kN_per_m_n1"] = num(r.target.kc * kKilo);
    j["target"]["kphi_kN_per_m_n2"] = num(r.target.kphi * kKilo);
  }
  j["target"]["plates"] = Json::array();
  for (const auto& p : r.target.plates)
    j["target"]["plates"].push_back({{"diameter_m", num(p.diameter_m)}, {"k_kN_per_m_n2", num(p.k * kKilo)}, {"n", num(p.n)},
                                     {"scatter_ln_p", num(p.scatter)}});
  j["axes"] = r.axis_paths;
  j["simulations"] = {{"run", r.runs_new}, {"reused", r.runs_reused}, {"reused_own", r.runs_reused_own}, {"failed", r.runs_failed},
                      {"jobs_per_soil", r.jobs_per_point}, {"soils_evaluated", r.evaluations.size()},
                      {"lattice_soils", r.lattice_points}};
  j["stop_reason"] = r.stop_reason;
  j["tolerance_ln_p"] = num(r.tolerance);
  j["last_expected_improvement"] = num(r.last_expected_improvement);
  j["noise_sd_ln_p"] = num(r.noise_sd);
  j["best"] = nullptr;
  if (r.best >= 0) {
    const Evaluation& b = r.evaluations[static_cast<size_t>(r.best)];
    Json bj = {{"misfit", num(b.misfit)}};
    for (size_t a = 0; a < r.axis_paths.size(); ++a) bj["values"][r.axis_paths[a]] = num(b.values[a]);
    bj["plates"] = Json::array();
    for (size_t p = 0; p < b.plate_misfits.size(); ++p)
      bj["plates"].push_back({{"diameter_m", num(r.target.plates[p].diameter_m)}, {"l2_log", num(b.plate_misfits[p])},
                              {"k_kN_per_m_n2", num(b.plate_k[p] * kKilo)}, {"n", num(b.plate_n[p])}});
    bj["jobs"] = b.job_keys;
    j["best"] = bj;
  }
  j["region"] = {{"threshold_misfit", num(r.region_threshold)}, {"soils", r.region_points}, {"axes", Json::array()}};
  for (const auto& v : r.axes)
    j["region"]["axes"].push_back({{"path", v.path}, {"best", num(v.best)}, {"lo", num(v.lo)}, {"hi", num(v.hi)},
                                   {"determined", v.determined}, {"sensitivity_ln_p", num(v.sensitivity)}});
  j["evaluations"] = Json::array();
  for (const auto& e : r.evaluations) {
    Json ej = {{"phase", batch_name(e.batch)}, {"batch", e.batch}, {"values", Json::array()}, {"misfit", num(e.misfit)},
               {"reused", e.reused}, {"failed", e.failed}};
    for (double v : e.values) ej["values"].push_back(num(v));
    if (e.batch >= 2) ej["expected_improvement"] = num(e.expected_improvement);
    if (e.failed) ej["error"] = e.error;
    j["evaluations"].push_back(ej);
  }
  j["warnings"] = r.warnings;
  return j.dump(2);
}

std::string write_plot(const Report& r, const std::string& png, const std::string& stem) {
  const std::string data = stem + ".dat", script = stem + ".gp";
  std::ofstream d(data);
  d << "# soilsweep calibrate plot data: sinkage_mm pressure_kPa; per plate: target, then best soil; blocks "
       "separated by two blank lines\n";
  const Evaluation* b = r.best >= 0 ? &r.evaluations[static_cast<size_t>(r.best)] : nullptr;
  std::ofstream g(script);
  g << "set terminal pngcairo size 900,600 noenhanced\nset output " << gnuplot::quote(png) << "\n";
  g << "set xlabel 'sinkage (mm)'\nset ylabel 'pressure (kPa)'\nset key left top\nset grid\n";
  g << "set title " << gnuplot::quote("calibrate: " + r.target.source) << "\nplot ";
  int block = 0;
  for (size_t p = 0; p < r.target.plates.size(); ++p) {
    const auto& tp = r.target.plates[p];
    for (size_t i = 0; i < tp.z.size(); ++i) d << f("%.6g %.6g\n", tp.z[i] * 1e3, tp.p[i] * kKilo);
    d << "\n\n";
    g << (block ? ", " : "") << gnuplot::quote(data) << " index " << block << " with points pt 7 ps 0.6 lc " << p + 1
      << " title " << gnuplot::quote(f("target, plate %.4g m", tp.diameter_m));
    ++block;
    if (b && p < b->plate_z.size()) {
      for (size_t i = 0; i < b->plate_z[p].size(); ++i) d << f("%.6g %.6g\n", b->plate_z[p][i] * 1e3, b->plate_p[p][i] * kKilo);
      d << "\n\n";
      g << ", " << gnuplot::quote(data) << " index " << block << " with lines lw 2 lc " << p + 1 << " title "
        << gnuplot::quote(f("best DEM soil, plate %.4g m (l2 log %.3f)", tp.diameter_m, b->plate_misfits[p]));
      ++block;
    }
  }
  g << "\n";
  return script;
}

}  // namespace soilsweep::analysis::calibrate
