// The measured-data half of the diagnosis: preprocessing of every trial, the shape-model
// table, and the detectors in catalogue order (docs/diagnosis.md).
#include "soilsweep/fitting/diagnose.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "diagnose_internal.hpp"

namespace soilsweep::fitting::diagnose {
namespace {

TrialAnalysis analyse_trial(const Trial& tr, const Options& opt) {
  TrialAnalysis a;
  a.id = tr.id;
  a.plate_diameter_m = tr.plate_diameter_m;
  a.z_m = tr.z_m;
  a.p_pa = tr.p_pa;
  const size_t n = std::min(tr.z_m.size(), tr.p_pa.size());
  a.spikes = find_spikes(std::span<const double>(tr.z_m.data(), n), opt.spike_sigmas,
                         opt.spike_span_fraction);
  std::vector<bool> spike(n, false), excursion(n, false);
  for (size_t i : a.spikes) spike[i] = true;
  a.unloads = find_unloads(std::span<const double>(tr.z_m.data(), n),
                           std::span<const double>(tr.p_pa.data(), n), spike, opt.unload_drop,
                           opt.window_fraction);
  for (const auto& b : a.unloads)
    for (size_t i = b.start + 1; i < b.end && i < n; ++i) excursion[i] = true;
  double pmax = 0;
  for (size_t i = 0; i < n; ++i)
    if (!spike[i] && !excursion[i]) pmax = std::max(pmax, tr.p_pa[i]);
  const double p_lo = opt.window_fraction * pmax;
  std::vector<double> zc, pc, zn, pn;
  for (size_t i = 0; i < n; ++i) {
    if (excursion[i] || !(tr.p_pa[i] >= p_lo) || !(tr.p_pa[i] > 0) || !(tr.z_m[i] > 0)) continue;
    zn.push_back(tr.z_m[i]);
    pn.push_back(tr.p_pa[i]);
    if (spike[i]) continue;
    a.window.push_back(i);
    zc.push_back(tr.z_m[i]);
    pc.push_back(tr.p_pa[i]);
  }
  ShapeOptions so;
  so.min_side_points = opt.min_side_points;
  a.naive = fit_shape(zn, pn, ShapeSpec{}, so);
  a.power = fit_shape(zc, pc, ShapeSpec{}, so);
  for (const ShapeSpec& s : candidate_shapes()) a.shapes.push_back(fit_shape(zc, pc, s, so));
  return a;
}

}  // namespace

const Effect& Diagnosis::effect(const std::string& id) const {
  for (const auto& e : effects)
    if (e.id == id) return e;
  throw std::out_of_range("no effect " + id);
}

Diagnosis diagnose_measured(const std::vector<Trial>& trials, const Options& opt) {
  Diagnosis d;
  for (const Trial& t : trials) d.trials.push_back(analyse_trial(t, opt));
  const detail::ShapeTable table = detail::shape_table(d.trials);
  d.best_model = table.specs[table.best].name();
  ShapeOptions robust;
  robust.min_side_points = opt.min_side_points;
  robust.robust = Robust::cauchy;
  d.shared_z_lo_m = 0;
  d.shared_z_hi_m = std::numeric_limits<double>::infinity();
  double base = 0, ext = 0;
  long pts = 0;
  for (auto& t : d.trials) {
    t.best = t.shapes[table.best];
    std::vector<double> z, p;
    for (size_t i : t.window) { z.push_back(t.z_m[i]); p.push_back(t.p_pa[i]); }
    t.robust = fit_shape(z, p, t.best.spec, robust);
    d.shared_z_lo_m = std::max(d.shared_z_lo_m, t.best.z_lo);
    d.shared_z_hi_m = std::min(d.shared_z_hi_m, t.best.z_hi);
    for (size_t i : t.window) {
      const double lp = std::log(t.p_pa[i]);
      if (t.naive.ok) base += std::pow(lp - t.naive.predict_ln(t.z_m[i]), 2);
      if (t.robust.ok) ext += std::pow(lp - t.robust.predict_ln(t.z_m[i]), 2);
      ++pts;
    }
  }
  if (pts) {
    d.rmse_lnp_baseline = std::sqrt(base / pts);
    d.rmse_lnp_extended = std::sqrt(ext / pts);
  }
  if (d.trials.empty() || !std::isfinite(table.bic[table.best])) {
    d.notes.push_back("no trial has enough loading points for the shape models");
  }
  for (const std::string& id : effect_ids()) {
    if (id == "seating_offset") d.effects.push_back(detail::detect_seating_offset(d, table, opt));
    else if (id == "layered_bed") d.effects.push_back(detail::detect_layered_bed(d, table, opt));
    else if (id == "depth_gradient") d.effects.push_back(detail::detect_depth_gradient(d, table, opt));
    else if (id == "plate_size_effect") d.effects.push_back(detail::detect_plate_size(d, opt));
    else if (id == "particle_scale")
      d.effects.push_back(detail::not_evaluable(
          id, "simulated results at two or more grain sizes (a --db holding a grain-size series)"));
    else if (id == "container_effect")
      d.effects.push_back(detail::not_evaluable(
          id, "simulated results at two or more box sizes (a --db holding a box-size series)"));
    else if (id == "unload_reload") d.effects.push_back(detail::detect_unload_reload(d, opt));
    else if (id == "outliers") d.effects.push_back(detail::detect_outliers(d, opt));
  }
  return d;
}

}  // namespace soilsweep::fitting::diagnose
