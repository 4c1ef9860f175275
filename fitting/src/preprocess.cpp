// Preprocessing of loading traces: spikes, first contact, unloading, trial averaging.
#include "soilsweep/fitting/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/offset.hpp"

namespace soilsweep::fitting {

std::vector<size_t> find_spikes(std::span<const double> z, double threshold, int half_window) {
  // Each reading against the median of its neighbours' readings; where the neighbourhood is
  // one-sided (the first and last samples) they are carried to it along the local trend (the
  // median step between successive neighbours), so a trace sampled every few mm keeps its ends.
  std::vector<size_t> out;
  const long n = static_cast<long>(z.size());
  std::vector<double> w, steps;
  auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<long>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    double med = *mid;
    if (v.size() % 2 == 0) med = 0.5 * (med + *std::max_element(v.begin(), mid));
    return med;
  };
  for (long i = 0; i < n; ++i) {
    const long lo = std::max(0L, i - half_window), hi = std::min(n - 1, i + half_window);
    steps.clear();
    for (long j = lo; j < hi; ++j)
      if (j != i && j + 1 != i) steps.push_back(z[static_cast<size_t>(j + 1)] - z[static_cast<size_t>(j)]);
      else if (j + 1 == i && i + 1 <= hi) steps.push_back(0.5 * (z[static_cast<size_t>(i + 1)] - z[static_cast<size_t>(j)]));
    // A symmetric neighbourhood needs no trend (its median is unbiased along a straight trace,
    // and it tolerates runs of spikes that would spoil the median step).
    const double step = steps.empty() || i - lo == hi - i ? 0.0 : median(steps);
    w.clear();
    for (long j = lo; j <= hi; ++j)
      if (j != i) w.push_back(z[static_cast<size_t>(j)] + step * static_cast<double>(i - j));
    if (w.empty()) continue;
    if (std::abs(z[static_cast<size_t>(i)] - median(w)) > threshold) out.push_back(static_cast<size_t>(i));
  }
  return out;
}

std::vector<bool> loading_branch(std::span<const double> p, double unload_fraction, double threshold_pa,
                                 std::span<const double> z) {
  std::vector<bool> keep(p.size(), true);
  double pmax = -INFINITY, zmax = -INFINITY;
  for (size_t i = 0; i < p.size(); ++i) {
    const bool advancing = i < z.size() && z[i] > zmax;
    if (pmax > 0 && p[i] < pmax * (1 - unload_fraction) - threshold_pa && !advancing) keep[i] = false;
    pmax = std::max(pmax, p[i]);
    if (i < z.size()) zmax = std::max(zmax, z[i]);
  }
  return keep;
}

namespace {

// Sum of squared pressure residuals of the Bernstein law fitted to (z - z0, p); points at or
// below z0 count with a model pressure of zero, so every z0 scores the same points.
double profile_sse(const std::vector<double>& z, const std::vector<double>& p, double z0) {
  std::vector<double> zs(z.size());
  for (size_t i = 0; i < z.size(); ++i) zs[i] = z[i] - z0;
  const PowerFit f = fit_bernstein(zs, p);
  if (!f.ok) return INFINITY;
  double sse = 0;
  for (size_t i = 0; i < z.size(); ++i) {
    const double e = p[i] - (zs[i] > 0 ? f.k * std::pow(zs[i], f.n) : 0.0);
    sse += e * e;
  }
  return sse;
}

// z0 in [lo, hi) minimising profile_sse: a 13-point grid, then golden section around the best.
double profile_contact(const std::vector<double>& z, const std::vector<double>& p, double lo, double hi) {
  hi = lo + (hi - lo) * (1 - 1e-3);  // keep the first loaded sample strictly after the contact
  if (!(hi > lo)) return lo;
  constexpr int kGrid = 13;
  int best = 0;
  double best_sse = INFINITY;
  for (int g = 0; g < kGrid; ++g) {
    const double s = profile_sse(z, p, lo + (hi - lo) * g / (kGrid - 1));
    if (s < best_sse) {
      best_sse = s;
      best = g;
    }
  }
  double a = lo + (hi - lo) * std::max(0, best - 1) / (kGrid - 1);
  double b = lo + (hi - lo) * std::min(kGrid - 1, best + 1) / (kGrid - 1);
  const double r = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = profile_sse(z, p, c), fd = profile_sse(z, p, d);
  for (int it = 0; it < 20; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = profile_sse(z, p, c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = profile_sse(z, p, d);
    }
  }
  const double mid = 0.5 * (a + b);
  return profile_sse(z, p, mid) <= best_sse ? mid : lo + (hi - lo) * best / (kGrid - 1);
}

}  // namespace

Contact estimate_contact(std::span<const double> z, std::span<const double> p, const std::vector<bool>& keep_in,
                         const PreprocessOptions& opt) {
  Contact c;
  const size_t n = std::min(z.size(), p.size());
  auto kept = [&](size_t i) { return keep_in.empty() || (i < keep_in.size() && keep_in[i]); };
  size_t first = n;
  for (size_t i = 0; i < n; ++i)
    if (kept(i) && p[i] > opt.contact_threshold_pa) {
      first = i;
      break;
    }
  if (first == n) return c;
  c.touched = true;
  c.first_loaded = first;
  c.bracket_hi_m = z[first];
  // Samples before the first loaded one: the contact lies between the lowest of them (the start
  // of the recorded travel) or the file's zero, whichever is lower, and the first loaded sample. The readings below the threshold are
  // not taken as unloaded one by one: on a soft or strongly convex soil the foot of the curve
  // lies below the threshold and within the load cell's noise for several samples.
  // The file's zero belongs to the bracket too (a logger zeroed at the surface).
  // A trace whose samples before the first loaded one all read sinkage <= 0 recorded no travel
  // before contact (a logger zeroed at the surface): it begins loaded, the file's zero holds.
  bool before = false, travel = false;
  for (size_t i = 0; i < first; ++i)
    if (kept(i)) {
      c.bracket_lo_m = std::min(before ? c.bracket_lo_m : 0.0, z[i]);
      before = true;
      travel = travel || z[i] > 0;
    }
  if (opt.zero == ZeroRule::paper) {
    c.z0_m = z[first];
    c.how = "paper";
    return c;
  }
  if (opt.zero == ZeroRule::file) {
    c.how = "file";
    return c;
  }
  // The samples from the bracket's low end to the end of the loading branch.
  std::vector<double> zz, pp;
  {
    std::vector<double> pa(p.begin() + static_cast<long>(first), p.begin() + static_cast<long>(n));
    std::vector<double> za(z.begin() + static_cast<long>(first), z.begin() + static_cast<long>(n));
    const std::vector<bool> branch = loading_branch(pa, opt.unload_fraction, opt.contact_threshold_pa, za);
    for (size_t i = 0; i < first && before; ++i)
      if (kept(i) && z[i] >= c.bracket_lo_m) {
        zz.push_back(z[i]);
        pp.push_back(p[i]);
      }
    for (size_t i = first; i < n; ++i)
      if (kept(i) && branch[i - first]) {
        zz.push_back(z[i]);
        pp.push_back(p[i]);
      }
  }
  if (before && travel && c.bracket_lo_m < c.bracket_hi_m) {
    c.how = "bracket";
    c.z0_m = zz.size() >= 4 ? profile_contact(zz, pp, c.bracket_lo_m, c.bracket_hi_m)
                            : c.bracket_lo_m + 0.5 * (c.bracket_hi_m - c.bracket_lo_m);
    return c;
  }
  // Begins loaded (or the unloaded samples do not lie before the loaded one): the file's zero,
  // unless the seating-offset law is preferred by its own test.
  c.how = "file zero";
  if (zz.size() >= 8) {
    const ModelFit b = fit_bernstein_model(zz, pp);
    const ModelFit o = fit_offset(zz, pp);
    if (b.ok && o.ok) {
      c.delta_bic = b.bic - o.bic;
      // A seating error puts the contact after the file's zero, by more than the sensor's
      // resolution and with an interval clear of zero; a negative z0 is the offset law bending
      // to the curve's shape, not a seating.
      const Param* z0 = o.find("z0");
      if (c.delta_bic > kSeatingDeltaBic && z0 && z0->value > kMinSeatingM && z0->lo > 0) {
        c.z0_m = o.value("z0");
        c.how = "seating offset";
      }
    }
  }
  return c;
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
  out.contact = estimate_contact(t.sinkage_m, t.pressure_pa, keep, opt);
  if (!out.contact.touched) return out;
  const size_t contact = out.contact.first_loaded;
  out.touched = true;
  const double z0 = out.contact.z0_m;
  double first_z = NAN;
  for (size_t i = 0; i < contact; ++i)
    if (keep[i]) {
      if (std::isnan(first_z)) first_z = t.sinkage_m[i];
      ++out.before_contact;
    }
  out.seating_m = std::isnan(first_z) ? 0.0 : t.sinkage_m[contact] - first_z;
  std::vector<double> p_after(t.pressure_pa.begin() + static_cast<long>(contact), t.pressure_pa.begin() + static_cast<long>(n));
  std::vector<double> z_after(t.sinkage_m.begin() + static_cast<long>(contact), t.sinkage_m.begin() + static_cast<long>(n));
  const std::vector<bool> branch = loading_branch(p_after, opt.unload_fraction, opt.contact_threshold_pa, z_after);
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
