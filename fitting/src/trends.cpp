#include "soilsweep/fitting/trends.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace soilsweep::fitting {
namespace {

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

// Equal in every axis but `skip`.
bool same_except(const GridSoil& a, const GridSoil& b, GridAxis skip) {
  for (std::size_t i = 0; i < kGridAxes; ++i)
    if (i != static_cast<std::size_t>(skip) && !same(a.at[i], b.at[i])) return false;
  return true;
}

void add(StepStats& s, std::vector<double>& d, double v) {
  if (!std::isfinite(v)) return;
  d.push_back(v);
  if (v > 0) ++s.positive;
  if (v < 0) ++s.negative;
}

StepStats finish(StepStats s, const std::vector<double>& d) {
  s.pairs = static_cast<int>(d.size());
  if (d.empty()) return s;
  double sum = 0;
  for (double v : d) sum += v;
  s.mean = sum / d.size();
  double ss = 0;
  for (double v : d) ss += (v - s.mean) * (v - s.mean);
  s.sd = d.size() > 1 ? std::sqrt(ss / (d.size() - 1)) : 0.0;
  s.min = *std::min_element(d.begin(), d.end());
  s.max = *std::max_element(d.begin(), d.end());
  return s;
}

void collect(std::span<const GridSoil> soils, GridAxis axis, double from, double to, Quantity q, double z_ref,
             const SoilFilter& keep, StepStats& s, std::vector<double>& d) {
  for (const auto& a : soils) {
    if (!same(a.value(axis), from) || (keep && !keep(a))) continue;
    for (const auto& b : soils) {
      if (!same(b.value(axis), to) || (keep && !keep(b)) || !same_except(a, b, axis)) continue;
      add(s, d, quantity_of(b, q, z_ref) - quantity_of(a, q, z_ref));
    }
  }
}

}  // namespace

const char* grid_axis_name(GridAxis a) {
  switch (a) {
    case GridAxis::friction: return "static friction";
    case GridAxis::pull_off: return "pull-off force";
    case GridAxis::precompression: return "pre-compression";
    case GridAxis::diameter: return "plate diameter";
  }
  return "?";
}

const char* grid_axis_unit(GridAxis a) {
  switch (a) {
    case GridAxis::friction: return "";
    case GridAxis::pull_off: return "N";
    case GridAxis::precompression: return "m";
    case GridAxis::diameter: return "m";
  }
  return "";
}

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::ln_k: return "ln k";
    case Quantity::n: return "n";
    case Quantity::porosity: return "porosity";
    case Quantity::ln_p_ref: return "ln p(z_ref)";
  }
  return "?";
}

double quantity_of(const GridSoil& s, Quantity q, double z_ref_m) {
  switch (q) {
    case Quantity::ln_k: return s.k_si > 0 ? std::log(s.k_si) : NAN;
    case Quantity::n: return s.n;
    case Quantity::porosity: return s.porosity;
    case Quantity::ln_p_ref: return s.k_si > 0 && z_ref_m > 0 ? std::log(s.k_si) + s.n * std::log(z_ref_m) : NAN;
  }
  return NAN;
}

std::vector<GridSoil> average_replicates(std::span<const GridSoil> soils,
                                         const std::vector<std::vector<std::size_t>>& groups) {
  std::vector<GridSoil> out;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    GridSoil m = soils[g.front()];
    std::array<double, 4> sum{};  // ln k, n, porosity, r2
    for (const std::size_t i : g) {
      const GridSoil& s = soils[i];
      const std::array<double, 4> v{std::log(s.k_si), s.n, s.porosity, s.r2};
      for (std::size_t j = 0; j < 4; ++j) sum[j] += v[j];
      m.fit_z_max_m = std::min(m.fit_z_max_m, s.fit_z_max_m);
    }
    m.replicates = static_cast<int>(g.size());
    const double c = m.replicates;
    m.k_si = std::exp(sum[0] / c);
    m.n = sum[1] / c;
    m.porosity = sum[2] / c;
    m.r2 = sum[3] / c;
    out.push_back(m);
  }
  return out;
}

std::vector<double> axis_levels(std::span<const GridSoil> soils, GridAxis a) {
  std::vector<double> v;
  for (const auto& s : soils) {
    const double x = s.value(a);
    if (std::none_of(v.begin(), v.end(), [&](double y) { return same(x, y); })) v.push_back(x);
  }
  std::sort(v.begin(), v.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
  return v;
}

double StepStats::consistency(int sign) const {
  if (pairs == 0) return 0.0;
  return static_cast<double>(sign > 0 ? positive : negative) / pairs;
}

double StepStats::standard_error() const { return pairs > 1 ? sd / std::sqrt(static_cast<double>(pairs)) : NAN; }

StepStats level_change(std::span<const GridSoil> soils, GridAxis axis, double from, double to, Quantity q,
                       double z_ref_m, const SoilFilter& keep) {
  StepStats s;
  std::vector<double> d;
  collect(soils, axis, from, to, q, z_ref_m, keep, s, d);
  return finish(s, d);
}

StepStats adjacent_steps(std::span<const GridSoil> soils, GridAxis axis, Quantity q, double z_ref_m,
                         const SoilFilter& keep) {
  const auto lv = axis_levels(soils, axis);
  StepStats s;
  std::vector<double> d;
  for (std::size_t i = 0; i + 1 < lv.size(); ++i) collect(soils, axis, lv[i], lv[i + 1], q, z_ref_m, keep, s, d);
  return finish(s, d);
}

std::vector<LevelMean> marginal_means(std::span<const GridSoil> soils, GridAxis axis, Quantity q, double z_ref_m) {
  std::vector<LevelMean> out;
  for (double lv : axis_levels(soils, axis)) {
    LevelMean m{lv, 0.0, 0};
    for (const auto& s : soils) {
      const double v = quantity_of(s, q, z_ref_m);
      if (same(s.value(axis), lv) && std::isfinite(v)) {
        m.mean += v;
        ++m.soils;
      }
    }
    if (m.soils > 0) m.mean /= m.soils;
    out.push_back(m);
  }
  return out;
}

double main_effect_range(std::span<const GridSoil> soils, GridAxis axis, Quantity q, double z_ref_m) {
  const auto mm = marginal_means(soils, axis, q, z_ref_m);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& m : mm) {
    if (m.soils == 0) continue;
    lo = std::min(lo, m.mean);
    hi = std::max(hi, m.mean);
  }
  return hi >= lo ? hi - lo : 0.0;
}

std::vector<GridSoil> beds_of(std::span<const GridSoil> soils) {
  std::vector<GridSoil> beds;
  std::vector<int> count;
  for (const auto& s : soils) {
    auto it = std::find_if(beds.begin(), beds.end(),
                           [&](const GridSoil& b) { return same_except(b, s, GridAxis::diameter); });
    if (it == beds.end()) {
      GridSoil b = s;
      b.at[static_cast<std::size_t>(GridAxis::diameter)] = 0.0;
      beds.push_back(b);
      count.push_back(1);
    } else {
      const std::size_t i = static_cast<std::size_t>(it - beds.begin());
      it->porosity = (it->porosity * count[i] + s.porosity) / (count[i] + 1);
      ++count[i];
    }
  }
  return beds;
}

Range range_of(std::span<const GridSoil> soils, Quantity q, double z_ref_m) {
  Range r{INFINITY, -INFINITY, 0};
  for (const auto& s : soils) {
    const double v = q == Quantity::ln_k ? s.k_si : quantity_of(s, q, z_ref_m);  // k itself, not its log
    if (!std::isfinite(v)) continue;
    r.min = std::min(r.min, v);
    r.max = std::max(r.max, v);
    ++r.count;
  }
  if (r.count == 0) r.min = r.max = NAN;
  return r;
}

}  // namespace soilsweep::fitting
