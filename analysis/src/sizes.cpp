// particle_scale and container_effect against the database (diagnose.hpp): the database's
// soils are grouped into series that differ only in grain size (sphere radius) or only in box size,
// at the simulated plate diameter the measurement is matched at; fitting's size_effect decides.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "soilsweep/analysis/diagnose.hpp"

namespace soilsweep::analysis {
namespace dg = fitting::diagnose;

namespace {

std::vector<dg::SizeSeries> series_of(const std::vector<SimSoil>& soils, const Target& t, double sim_d,
                                      const std::string& best_job, bool grain, std::vector<double>& sizes) {
  std::map<std::string, dg::SizeSeries> groups;
  std::set<double> all;
  const double zr = std::sqrt(t.lo * t.hi);
  for (const auto& s : soils) {
    if (!s.has_spec) continue;
    const double size = grain ? s.spec.particle().sphere_radius_m()
                              : std::min(s.spec.bed().box_length_x_m(), s.spec.bed().box_length_y_m());
    if (!(size > 0)) continue;
    all.insert(size);
    if (std::abs(s.diameter_m - sim_d) > 1e-9) continue;
    auto& g = groups[soil_key(s.spec, false, grain, !grain)];
    if (g.label.empty()) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s; plate %.3g m; %s varied", s.label.c_str(), s.diameter_m,
                    grain ? "sphere radius" : "box side");
      g.label = buf;
      g.plate_diameter_m = s.diameter_m;
    }
    dg::SizePoint p;
    p.job = std::to_string(s.job);
    p.size_m = size;
    p.ratio = grain ? s.diameter_m / (2 * size) : size / s.diameter_m;
    p.ln_p_ref = soil_ln_p(s, zr);
    p.se_ln_p_ref = soil_se_ln_p(s, zr);
    p.replicates = static_cast<int>(s.replicates.size());
    p.rmse_lnp = rmse_lnp(t, s.curve, t.lo, t.hi);
    // One soil per size in a series (replicates at one size would be a seed study, not a size trend).
    const bool dup = std::any_of(g.points.begin(), g.points.end(), [&](const dg::SizePoint& q) {
      return std::abs(q.size_m - size) <= 1e-12 * size;
    });
    if (!dup) g.points.push_back(p);
    if (p.job == best_job) g.contains_best_match = true;
  }
  sizes.assign(all.begin(), all.end());
  std::vector<dg::SizeSeries> out;
  for (auto& [k, g] : groups)
    if (g.points.size() >= 2) out.push_back(std::move(g));
  return out;
}

}  // namespace

void size_effects(dg::Diagnosis& d, const std::vector<SimSoil>& soils, const Target& t, double sim_d,
                  const std::string& best_job) {
  for (auto& e : d.effects) {
    const bool grain = e.id == "particle_scale";
    if (!grain && e.id != "container_effect") continue;
    dg::SizeContext ctx;
    ctx.z_ref_m = std::sqrt(t.lo * t.hi);
    ctx.measured_sd_ln_p = t.sd_ln_p_ref;
    ctx.measured_trials = t.trials;
    ctx.soils = static_cast<long>(soils.size());
    const auto series = series_of(soils, t, sim_d, best_job, grain, ctx.sizes_m);
    e = dg::size_effect(e.id, series, ctx);
  }
}

}  // namespace soilsweep::analysis
