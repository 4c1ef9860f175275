// Preprocessing of loading traces: spikes, first contact, unloading, trial averaging.
#include "soilsweep/fitting/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace soilsweep::fitting {

std::vector<size_t> find_spikes(std::span<const double> z, double threshold, int half_window) {
  std::vector<size_t> out;
  const long n = static_cast<long>(z.size());
  std::vector<double> w;
  for (long i = 0; i < n; ++i) {
    w.clear();
    for (long j = std::max(0L, i - half_window); j <= std::min(n - 1, i + half_window); ++j)
      if (j != i) w.push_back(z[static_cast<size_t>(j)]);
    if (w.empty()) continue;
    const auto mid = w.begin() + static_cast<long>(w.size() / 2);
    std::nth_element(w.begin(), mid, w.end());
    double med = *mid;
    if (w.size() % 2 == 0) med = 0.5 * (med + *std::max_element(w.begin(), mid));
    if (std::abs(z[static_cast<size_t>(i)] - med) > threshold) out.push_back(static_cast<size_t>(i));
  }
  return out;
}

std::vector<bool> loading_branch(std::span<const double> p, double unload_fraction,
                                 double threshold_pa) {
  std::vector<bool> keep(p.size(), true);
  double pmax = -INFINITY;
  for (size_t i = 0; i < p.size(); ++i) {
    if (pmax > 0 && p[i] < pmax * (1 - unload_fraction) - threshold_pa) keep[i] = false;
    pmax = std::max(pmax, p[i]);
  }
  return keep;
}

PreparedTrial prepare_trial(const Trial& t, const PreprocessOptions& opt) {
  PreparedTrial out;
  out.name = t.name;
  out.plate_diameter_m = t.plate_diameter_m;
  const size_t n = std::min(t.sinkage_m.size(), t.pressure_pa.size());
  std::vector<bool> keep(n, true);
  for (size_t i : find_spikes(t.sinkage_m, opt.spike_threshold_m, opt.spike_half_window)) {
    keep[i] = false;
    ++out.spikes_removed;
  }
  size_t contact = n;
  for (size_t i = 0; i < n; ++i)
    if (keep[i] && t.pressure_pa[i] > opt.contact_threshold_pa) {
      contact = i;
      break;
    }
  if (contact == n) return out;
  out.touched = true;
  const double z0 = opt.rezero ? t.sinkage_m[contact] : 0.0;
  double first_z = NAN;
  for (size_t i = 0; i < contact; ++i)
    if (keep[i]) {
      if (std::isnan(first_z)) first_z = t.sinkage_m[i];
      ++out.before_contact;
    }
  out.seating_m = std::isnan(first_z) ? 0.0 : t.sinkage_m[contact] - first_z;
  std::vector<double> p_after(t.pressure_pa.begin() + static_cast<long>(contact), t.pressure_pa.begin() + static_cast<long>(n));
  const std::vector<bool> branch = loading_branch(p_after, opt.unload_fraction, opt.contact_threshold_pa);
  for (size_t i = contact; i < n; ++i) {
    if (!keep[i]) continue;
    if (!branch[i - contact]) {
      ++out.unloading_removed;
      continue;
    }
    out.z_m.push_back(t.sinkage_m[i] - z0);
    out.p_pa.push_back(t.pressure_pa[i]);
    out.line.push_back(i < t.line.size() ? t.line[i] : 0);
  }
  return out;
}

namespace {
// Sinkage where the trial first reaches pressure P (linear between the bracketing points of its
// running-maximum envelope); NAN when it never does.
double sinkage_at(const PreparedTrial& t, double P) {
  double pm = -INFINITY, zm = 0;
  for (size_t i = 0; i < t.p_pa.size(); ++i) {
    const double p = t.p_pa[i];
    if (p >= P) {
      if (!(pm > -INFINITY) || p == pm) return t.z_m[i];
      const double w = (P - pm) / (p - pm);
      return zm + w * (t.z_m[i] - zm);
    }
    if (p > pm) {
      pm = p;
      zm = t.z_m[i];
    }
  }
  return NAN;
}
}  // namespace

AveragedCurve average_trials(std::span<const PreparedTrial> trials, int levels) {
  AveragedCurve out;
  double lo = -INFINITY, hi = INFINITY;
  for (const auto& t : trials) {
    if (!t.touched || t.p_pa.size() < 2) continue;
    out.plate_diameter_m = t.plate_diameter_m;
    ++out.trials;
    lo = std::max(lo, t.p_pa.front());
    hi = std::min(hi, *std::max_element(t.p_pa.begin(), t.p_pa.end()));
  }
  if (out.trials == 0 || !(hi > lo) || levels < 2) return out;
  for (int l = 0; l < levels; ++l) {
    const double P = lo + (hi - lo) * l / (levels - 1);
    std::vector<double> zs;
    for (const auto& t : trials) {
      if (!t.touched || t.p_pa.size() < 2) continue;
      const double z = sinkage_at(t, P);
      if (std::isfinite(z)) zs.push_back(z);
    }
    if (zs.empty()) continue;
    const double mean = std::accumulate(zs.begin(), zs.end(), 0.0) / static_cast<double>(zs.size());
    double ss = 0;
    for (double z : zs) ss += (z - mean) * (z - mean);
    out.p_pa.push_back(P);
    out.z_mean_m.push_back(mean);
    out.z_sd_m.push_back(zs.size() > 1 ? std::sqrt(ss / static_cast<double>(zs.size() - 1)) : 0.0);
    out.z_min_m.push_back(*std::min_element(zs.begin(), zs.end()));
    out.z_max_m.push_back(*std::max_element(zs.begin(), zs.end()));
  }
  return out;
}

PooledCurve pool_trials(std::span<const PreparedTrial> trials, int first_id) {
  PooledCurve out;
  int id = first_id;
  for (const auto& t : trials) {
    const int this_id = id++;
    if (!t.touched) continue;
    out.trial.insert(out.trial.end(), t.z_m.size(), this_id);
    out.plate_diameter_m = t.plate_diameter_m;
    ++out.trials;
    out.z_m.insert(out.z_m.end(), t.z_m.begin(), t.z_m.end());
    out.p_pa.insert(out.p_pa.end(), t.p_pa.begin(), t.p_pa.end());
  }
  return out;
}

std::vector<PlateData> prepare_plates(const MeasuredData& data, const PreprocessOptions& opt,
                                      int average_levels) {
  std::vector<PlateData> out;
  int first_id = 0;
  for (double d : data.plate_diameters()) {
    PlateData pd;
    pd.diameter_m = d;
    for (const Trial* t : data.trials_of(d)) {
      pd.trials.push_back(prepare_trial(*t, opt));
      pd.spikes_removed += pd.trials.back().spikes_removed;
      pd.unloading_removed += pd.trials.back().unloading_removed;
    }
    pd.pooled = pool_trials(pd.trials, first_id);
    pd.pooled.plate_diameter_m = d;
    first_id += static_cast<int>(pd.trials.size());
    pd.averaged = average_trials(pd.trials, average_levels);
    pd.averaged.plate_diameter_m = d;
    out.push_back(std::move(pd));
  }
  return out;
}

}  // namespace soilsweep::fitting
