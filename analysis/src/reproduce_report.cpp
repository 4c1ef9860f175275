// The Markdown document of `soilsweep reproduce`. Every number is computed from Inputs (the
// database) and the paper preset; the paper's own values come from fitting/paper_claims.hpp.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "soilsweep/analysis/reproduce.hpp"

namespace soilsweep::analysis::reproduce {

std::string f(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string f(const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

std::string hours(double s) {
  if (!std::isfinite(s)) return "n/a";
  if (s < 120) return f("%.1f s", s);
  if (s < 7200) return f("%.1f min", s / 60);
  return f("%.1f h", s / 3600);
}

namespace {

namespace fs = std::filesystem;
using fitting::GridAxis;
using fitting::Quantity;
using fitting::Verdict;


std::string utc(double unix_s) {
  if (!(unix_s > 0)) return "unknown";
  const std::time_t t = static_cast<std::time_t>(unix_s);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return b;
}

// Path of `target` as seen from the document's folder.
std::string link(const Inputs& in, const std::string& target) {
  const fs::path doc_dir = fs::absolute(fs::path(in.out_path)).parent_path();
  return fs::absolute(target).lexically_relative(doc_dir).generic_string();
}

std::string verdict_cell(Verdict v) { return v == Verdict::agrees ? "**agrees**" : v == Verdict::differs ? "**differs**" : "not testable"; }

std::string num(double v, const char* fmt = "%.4g") { return std::isfinite(v) ? f(fmt, v) : std::string("n/a"); }


void summary(const Inputs& in, std::string& md) {
  int a = 0, d = 0, u = 0;
  for (const auto& c : in.claims) (c.verdict == Verdict::agrees ? a : c.verdict == Verdict::differs ? d : u)++;
  md += "## Summary: agrees / differs\n\n";
  md += f("%d claims of the paper checked: **%d agree, %d differ**, %d not testable on this grid. Section 6 lists the "
          "likely reasons of each difference.\n\n",
          static_cast<int>(in.claims.size()), a, d, u);
  md += "| claim | the paper | found here | verdict |\n|---|---|---|---|\n";
  for (const auto& c : in.claims) md += "| `" + c.id + "` | " + c.paper + " | " + c.found + " | " + verdict_cell(c.verdict) + " |\n";
  md += "\nThe rule of each verdict is printed with the claim in sections 3-5.\n\n";
}

void fidelity(const Inputs& in, const Fidelity& fi, std::string& md) {
  md += "## 1. The sweep and its fidelity\n\n";
  md += f("Sweep `%s`: %d jobs, %zu results with a fit, %d failed, %d not finished; %zu grid points", in.sweep.c_str(),
          in.total_jobs, in.jobs.size(), in.failed_jobs, in.unfinished_jobs, in.soils.size());
  md += f(" (up to %d seed(s) each). Grid levels:", fi.replicates);
  for (std::size_t a = 0; a < fitting::kGridAxes; ++a) {
    const auto lv = fitting::axis_levels(in.results, static_cast<GridAxis>(a));
    md += std::string(a ? ";" : "") + " " + fitting::grid_axis_name(static_cast<GridAxis>(a)) + " ";
    for (std::size_t i = 0; i < lv.size(); ++i) md += (i ? ", " : "") + f("%g", lv[i]);
    if (*fitting::grid_axis_unit(static_cast<GridAxis>(a))) md += std::string(" ") + fitting::grid_axis_unit(static_cast<GridAxis>(a));
  }
  md += ". The paper's grid: static friction 0.2-0.8, pull-off force 0 to -60 N, pre-compression 0-0.2 m in steps "
        "of 0.025 m, plates 0.2 and 0.4 m (288 simulations).\n\n";
  md += "Read from the specs stored with the jobs, against the paper preset `" + in.paper_preset_name + "`:\n\n";
  md += "| quantity | this sweep | paper preset | |\n|---|---|---|---|\n";
  for (const auto& r : fi.rows) {
    const bool text = !r.sweep_text.empty() || !r.paper_text.empty();
    const std::string sw = text ? r.sweep_text : num(r.sweep) + (r.unit.empty() ? "" : " " + r.unit);
    const std::string pp = text ? r.paper_text : num(r.paper) + (r.unit.empty() ? "" : " " + r.unit);
    std::string note = r.varies ? "varies between jobs" : r.differs() ? "differs" : "same";
    if (!text && r.differs() && !r.varies && r.paper != 0) note += f(" (x %.3g)", r.sweep / r.paper);
    md += "| " + r.what + " | " + sw + " | " + pp + " | " + note + " |\n";
  }
  md += f("| largest plate / particle length | %.3g | %.3g | |\n", fi.plate_per_particle, fi.paper_plate_per_particle);
  md += f("| box width / largest plate | %.3g | %.3g | |\n", fi.box_per_plate, fi.paper_box_per_plate);
  md += f("| trimmed bed height / largest plate | %.3g | %.3g | |\n\n", fi.depth_per_plate, fi.paper_depth_per_plate);
  md += "The catalogue itself (porosity, k, n with intervals, R^2 of every soil): `soilsweep query --db " +
        fs::path(in.db_path).filename().string() + " --sweep " + in.sweep + "` (`--csv` or `--json`).\n\n";
}

void figures(const Inputs& in, std::string& md) {
  md += "## 2. Pressure-sinkage curves (the layout of Figures 10-13)\n\n";
  md += in.figure_note + " Each panel shows the recorded curve (points, sinkage from first contact) and its fitted "
        "Bernstein law p = k z^n (line, k in kN/m^(n+2)). Pull-off force (POF) increases across and static friction "
        "(SF) down, as in the paper; all panels of a figure share their axes. (The paper captions Figure 13 "
        "\"0.100 m\", but its heading says 0.200 m; it is the 0.200 m, 0.4 m figure.)\n\n";
  if (!in.figures_made) md += "*Figures not made: " + in.figures_problem + ".*\n\n";
  for (const auto& fig : in.figures) {
    md += f("**Figure %d layout**: pre-compression %g m, plate %g m (paper: %.3f m, %.1f m).\n\n", fig.paper_number,
            fig.precompression_m, fig.diameter_m, fig.paper_precompression_m, fig.paper_diameter_m);
    if (in.figures_made)
      md += f("![Figure %d layout](", fig.paper_number) + link(in, fig.png) + ")\n\n";
  }
}

void ranges(const Inputs& in, const Fidelity& fi, std::string& md) {
  md += "## 3. Ranges\n\n| claim | the paper | found here | rule | verdict |\n|---|---|---|---|---|\n";
  for (const auto& c : in.claims)
    if (c.kind == fitting::ClaimKind::range || c.kind == fitting::ClaimKind::fit_quality)
      md += "| `" + c.id + "` | " + c.paper + " | " + c.found + " | " + c.rule + " | " + verdict_cell(c.verdict) + " |\n";
  md += f("\nPorosity is sampled in the union volume of the spheres at first plate contact; the mass-based porosity "
          "of the same beds ranges from %.3f to %.3f.\n\n",
          fi.porosity_mass_min, fi.porosity_mass_max);
}

void step_table(const Inputs& in, std::string& md) {
  const std::vector<fitting::GridSoil> beds = fitting::beds_of(in.soils);
  md += "Every paired step of every axis (the change from one level to the next with the other three axes held; "
        "porosity over beds, i.e. with the plate diameter collapsed):\n\n";
  md += "| axis | quantity | pairs | mean per step | sd | % > 0 | % < 0 | main-effect range |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t a = 0; a < fitting::kGridAxes; ++a) {
    const auto ax = static_cast<GridAxis>(a);
    for (Quantity q : {Quantity::ln_p_ref, Quantity::ln_k, Quantity::n, Quantity::porosity}) {
      if (q == Quantity::porosity && ax == GridAxis::diameter) continue;
      const auto& set = q == Quantity::porosity ? beds : in.soils;
      const auto s = fitting::adjacent_steps(set, ax, q, in.z_ref_m);
      if (s.pairs == 0) continue;
      md += "| " + std::string(fitting::grid_axis_name(ax)) + " | " + fitting::quantity_name(q) + f(" | %d | %+.4g | %.4g | %.0f | %.0f | %.4g |\n", s.pairs, s.mean, s.sd, 100 * s.consistency(+1), 100 * s.consistency(-1), fitting::main_effect_range(set, ax, q, in.z_ref_m));
    }
  }
  md += "\nMean porosity at each pull-off level (over beds): ";
  const auto mm = fitting::marginal_means(beds, GridAxis::pull_off, Quantity::porosity, 0);
  for (std::size_t i = 0; i < mm.size(); ++i) md += (i ? ", " : "") + f("%g N: %.4f", mm[i].level, mm[i].mean);
  md += ".\n\n";
}

void trends(const Inputs& in, std::string& md) {
  md += "## 4. Trends\n\n";
  md += f("Stiffness is measured as ln p(z_ref) = ln k + n ln z_ref, the log of the fitted pressure at the reference "
          "sinkage z_ref = %.4g m (half the shallowest fitted depth of the grid, so every law is interpolated there). "
          "k alone is not a stiffness: its unit depends on n, and k and n trade off in the fit. The steps run in the "
          "paper's \"increasing\" sense: friction up, pull-off force from 0 towards -60 N, pre-compression up.\n\n",
          in.z_ref_m);
  md += "| claim | the paper | found here | rule | verdict |\n|---|---|---|---|---|\n";
  for (const auto& c : in.claims)
    if (c.kind == fitting::ClaimKind::stiffness_trend || c.kind == fitting::ClaimKind::porosity_trend ||
        c.kind == fitting::ClaimKind::plate_size)
      md += "| `" + c.id + "` | " + c.paper + " | " + c.found + " | " + c.rule + " | " + verdict_cell(c.verdict) + " |\n";
  md += "\n";
  step_table(in, md);
}

std::string soil_cells(const Job* j) {
  if (!j) return "| | | | | | ";
  return f("| %g | %g N | %g m | %.3f | %.4g | %.3f ", j->soil.value(GridAxis::friction), j->soil.value(GridAxis::pull_off),
           j->soil.value(GridAxis::precompression), j->soil.porosity, j->soil.k_si * 1e-3, j->soil.n);
}

void field_match(const Inputs& in, std::string& md) {
  const FieldMatch& m = in.match;
  md += "## 5. Figure 14: matching the field response\n\n";
  md += f("Target: Variable hill climb, dry, k = %.0f kN/m^(n+2), n = %.2f. Candidates: the %zu soils on the %g m plate "
          "(the paper used 0.4 m). Depth range 0 to %.4g m: the smaller of 0.1 m (`--zmax`) and the shallowest fitted "
          "depth on that plate, so that no law is extrapolated. Ranked by `fitting::match`, the library behind "
          "`soilsweep match`: Eq. 6 (absolute difference of the p-z integrals) and L2 (RMS of the log-pressure "
          "difference of the laws).\n\n",
          fitting::paper::kFieldKSi * 1e-3, fitting::paper::kFieldN, m.considered, m.diameter_m, m.z_hi_m);
  if (!m.eq6) {
    md += "No match: " + m.message + "\n\n";
    return;
  }
  md += "| | static friction | pull-off | pre-compression | porosity | k [kN/m^(n+2)] | n | Eq. 6 rel. diff. | L2 (log) |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  md += f("| paper, Table 4 | %g | %g N | %.3f m | %.2f | %.0f | %.2f | | |\n", fitting::paper::kTable4Friction,
          fitting::paper::kTable4PullOffN, fitting::paper::kTable4PrecompressionM, fitting::paper::kTable4Porosity,
          fitting::paper::kTable4KSi * 1e-3, fitting::paper::kTable4N);
  md += "| Eq. 6 selects " + soil_cells(m.eq6) + f("| %.4f | %.4f |\n", m.eq6_rel, m.l2_log_of_eq6);
  md += "| L2 selects " + soil_cells(m.l2) + f("| %.4f | %.4f |\n\n", m.eq6_rel_of_l2, m.l2_log);
  md += m.eq6 == m.l2 ? "Both rules select the same soil.\n\n" : "The two rules select different soils.\n\n";
  for (const auto& c : in.claims)
    if (c.kind == fitting::ClaimKind::field_match)
      md += "- `" + c.id + "`: " + c.found + ". Rule: " + c.rule + ". Verdict: " + verdict_cell(c.verdict) + ".\n";
  md += "\n";
  if (in.figures_made && !m.png.empty()) md += "![Figure 14](" + link(in, m.png) + ")\n\n";
}

// The title of a hypothesis: its text up to the first ':' or '('.
std::string title_of(const std::string& h) {
  const auto cut = h.find_first_of(":(");
  std::string t = cut == std::string::npos ? h.substr(0, 40) : h.substr(0, cut);
  while (!t.empty() && t.back() == ' ') t.pop_back();
  return t;
}

void reasons(const Inputs& in, const Fidelity& fi, std::string& md) {
  md += "## 6. Differences and their likely reasons\n\n";
  md += "These are hypotheses, not findings. Each names a quantity of this sweep's set-up that differs from the "
        "paper's (read from the stored specs), or a detail the paper leaves open (PHYSICS.md section 14), and the run "
        "that would test it. For each claim that differs, the table lists them most likely first: the set-up "
        "quantities by how far this sweep is from the paper in them (largest first), then the open details. The list "
        "below the table gives each hypothesis once.\n\n";
  std::vector<std::string> all;
  std::string table = "| claim | found here | likely reasons |\n|---|---|---|\n";
  for (const auto& c : in.claims) {
    if (c.verdict != Verdict::differs) continue;
    std::string ids;
    for (const auto& r : likely_reasons(c, fi, in)) {
      auto it = std::find(all.begin(), all.end(), r);
      if (it == all.end()) it = all.insert(all.end(), r);
      const int h = static_cast<int>(it - all.begin()) + 1;
      ids += (ids.empty() ? "" : ", ") + f("H%d %s", h, title_of(r).c_str());
    }
    table += "| `" + c.id + "` | " + c.found + " | " + ids + " |\n";
  }
  if (all.empty()) {
    md += "No claim differs.\n\n";
    return;
  }
  md += table + "\n";
  // The hypotheses the fidelity study (--fidelity-db) put to the test, by the spec field it changed.
  static const std::pair<const char*, const char*> kTested[] = {{"Plate speed", "bevameter.speed_m_s"},
                                                                {"Particle scale", "particle.sphere_radius_m"},
                                                                {"Bed depth", "bed.top_layer_height_m"},
                                                                {"Confinement", "bed.box_length_x_m"}};
  for (std::size_t i = 0; i < all.size(); ++i) {
    std::string h = all[i];
    for (const auto& [title, field] : kTested)
      if (h.rfind(title, 0) == 0) h += fidelity_evidence(in, field);
    md += f("- **H%zu.** ", i + 1) + h + "\n";
  }
  md += "\n";
}

void cost(const Inputs& in, std::string& md) {
  const Cost c = cost_of(in);
  md += "## 7. Cost\n\n";
  md += f("Measured from the results table: %d jobs on %d worker(s), %d thread(s) per job%s.\n\n", c.jobs, c.workers,
          c.threads_per_job, c.threads_known ? "" : " (numerics.threads = 0, i.e. the worker's --threads, not stored: assumed 1; give --job-threads)");
  md += "| per job | mean | median | min | max |\n|---|---|---|---|---|\n";
  md += f("| wall time | %s | %s | %s | %s |\n", hours(c.wall_mean_s).c_str(), hours(c.wall_median_s).c_str(),
          hours(c.wall_min_s).c_str(), hours(c.wall_max_s).c_str());
  md += f("| sphere-steps per second | | %.3g | %.3g | %.3g |\n", c.rate_median, c.rate_min, c.rate_max);
  md += f("| spheres | %.0f | | | |\n| steps | %.0f | | | |\n| sphere-steps | %.3g | | | |\n\n", c.spheres_mean,
          c.steps_mean, c.sphere_steps_mean);
  md += f("Whole sweep: %.3g sphere-steps computed, %s of job wall time in total, %s from submission to the last "
          "result. Bed reuse (docs/DESIGN.md \"Bed reuse\"): %d jobs ran from scratch, %d from a settled and %d from a "
          "pre-compressed bed another job had prepared; the same runs each from scratch would have cost %.3g "
          "sphere-steps (%.1f %% more than computed, reuse saved %.1f %%). The sphere-steps and wall times above are "
          "those computed, so a job that started from a held bed counts only its own stages.\n\n",
          c.sphere_steps_sum, hours(c.wall_sum_s).c_str(), hours(c.elapsed_s).c_str(), c.from_scratch, c.from_settled,
          c.from_precompressed, c.sphere_steps_independent_sum,
          100.0 * (c.sphere_steps_independent_sum / c.sphere_steps_sum - 1.0),
          100.0 * (1.0 - c.sphere_steps_sum / c.sphere_steps_independent_sum));
  md += "### Projection of the full `paper` sweep\n\n";
  md += f("The paper preset's bed (%s) holds an estimated **%.3g spheres** at this sweep's mean porosity %.3f "
          "(%.3g at porosity 0.50, %.3g at 0.24). This comes from the bed volume, the triple-sphere union volume and "
          "the mean cube of the size distribution; scaling this sweep's own sphere count by bed volume and (r/r_paper)^3 "
          "gives %.3g. ",
          in.paper_preset_name.c_str(), c.paper_spheres, c.porosity_used, c.paper_spheres_lo, c.paper_spheres_hi,
          c.paper_spheres_scaled);
  md += f("Its time step is %.3g s and the paper runs %.3g s (setup plus penetration): **%.3g steps** and **%.3g "
          "sphere-steps per job**. At this sweep's median rate of %.3g sphere-steps/s per job (%.3g per core), one "
          "job takes **%.3g core-hours** and the %d jobs take **%.3g core-hours**. If each bed is reused for both plate "
          "diameters (the setup stage run once per bed), the sweep needs %.3g core-hours.\n\n",
          c.paper_dt_s, c.paper_steps * c.paper_dt_s, c.paper_steps, c.paper_sphere_steps, c.rate_median,
          c.rate_median / c.threads_per_job, c.paper_job_core_h, c.paper_jobs, c.paper_sweep_core_h,
          c.paper_sweep_core_h_reuse);
  md += f("| nodes x cores | jobs at once | waves | wall time |\n|---|---|---|---|\n");
  for (int nodes : {1, 3, 9, 18}) {
    const int slots = nodes * kNodeCores / c.threads_per_job;
    const int waves = (c.paper_jobs + slots - 1) / slots;
    md += f("| %d x %d | %d | %d | %.3g h |\n", nodes, kNodeCores, std::min(slots, c.paper_jobs), waves,
            waves * c.paper_job_core_h / c.threads_per_job);
  }
  md += f("\nCaveats: the rate was measured on beds of about %.0f spheres. At %.3g spheres the per-sphere cost changes "
          "with cache use and neighbour-list size (bench/README.md measures the engine at larger beds), so the projection "
          "is off by that ratio. This sweep ran %.3g times the nominal (setup + penetration) / dt steps per job; the "
          "projection uses the nominal count.\n\n",
          c.spheres_mean, c.paper_spheres, c.measured_steps_ratio);
  md += render_paper_job(in);
}

}  // namespace

std::string render_report(const Inputs& in) {
  const Fidelity fi = fidelity_of(in);
  std::string md;
  md += "# Reproducing the paper: bevameter DEM soil models (sweep `" + in.sweep + "`)\n\n";
  md += "This document checks soilsweep against *Development of soft soil models using DEM for two-way EDEM + MBD "
        "off-road mobility simulations* (shared/seed/bevameter-dem-paper.txt): its p-z curves (Figures 10-13), the "
        "ranges and trends of section 6, and the field match of Figure 14. `soilsweep reproduce` generated it from "
        "the database `" + fs::path(in.db_path).filename().string() + "` (sweep finished " + utc(in.sweep_finished_at) +
        "). Every number here is computed from that database; the paper's values are quoted from its text. "
        "Regenerate with:\n\n```\n" + in.command + "\n```\n\n";
  int gaps = 0;
  std::string which;
  for (const auto& r : fi.rows)
    if (r.differs()) which += std::string(gaps++ ? ", " : "") + r.what;
  md += gaps == 0 ? std::string("The sweep runs at the paper preset's fidelity (section 1).\n\n")
                  : f("**Fidelity:** %d of %zu set-up quantities differ from the paper preset (", gaps, fi.rows.size()) +
                        which + "; section 1). A difference below may come from these rather than from soilsweep's "
                        "physics (section 6).\n\n";
  summary(in, md);
  fidelity(in, fi, md);
  figures(in, md);
  ranges(in, fi, md);
  trends(in, md);
  field_match(in, md);
  reasons(in, fi, md);
  cost(in, md);
  md += render_fidelity_study(in);
  return md;
}

}  // namespace soilsweep::analysis::reproduce
