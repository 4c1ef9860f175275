// Preprocessing of measured traces for the diagnosis (diagnose_models.hpp): sinkage spikes,
// unload-reload excursions, and the small statistics the detectors share.
#include <algorithm>
#include <cmath>
#include <limits>

#include "soilsweep/fitting/diagnose_models.hpp"
#include "soilsweep/fitting/stats.hpp"

namespace soilsweep::fitting::diagnose {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double hi = *mid;
  return 0.5 * (*std::max_element(v.begin(), mid) + hi);
}

// Indices of a longest non-decreasing subsequence of v (patience sorting, O(N log N)).
std::vector<size_t> longest_nondecreasing(std::span<const double> v) {
  std::vector<size_t> tails;            // index of the smallest tail of each length
  std::vector<long> prev(v.size(), -1);
  for (size_t i = 0; i < v.size(); ++i) {
    auto it = std::upper_bound(tails.begin(), tails.end(), v[i],
                               [&](double x, size_t j) { return x < v[j]; });
    if (it != tails.begin()) prev[i] = static_cast<long>(*(it - 1));
    if (it == tails.end()) tails.push_back(i);
    else *it = i;
  }
  std::vector<size_t> out;
  for (long i = tails.empty() ? -1 : static_cast<long>(tails.back()); i >= 0; i = prev[static_cast<size_t>(i)])
    out.push_back(static_cast<size_t>(i));
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<size_t> find_spikes(std::span<const double> z_m, double sigmas, double span_fraction) {
  std::vector<size_t> spikes;
  const size_t n = z_m.size();
  if (n < 5) return spikes;
  const std::vector<size_t> s = longest_nondecreasing(z_m);
  if (s.size() < 3) return spikes;
  // Robust step scale: 1.4826 MAD of the first differences (a spike spoils at most two).
  std::vector<double> dz;
  for (size_t i = 1; i < n; ++i) dz.push_back(z_m[i] - z_m[i - 1]);
  const double med = median(dz);
  for (double& x : dz) x = std::abs(x - med);
  const double step_scale = 1.4826 * median(dz);
  const double span = z_m[s.back()] - z_m[s.front()];
  const double tau = std::max(sigmas * step_scale, span_fraction * span);
  // Each point against the median of its nearest monotone-response neighbours (three on each
  // side, itself excluded): robust to bursts of spikes and to spikes at either end.
  std::vector<char> far(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const auto pos = std::lower_bound(s.begin(), s.end(), i);
    std::vector<double> nb;
    auto back = pos;
    for (int c = 0; c < 3 && back != s.begin(); ++c) nb.push_back(z_m[*--back]);
    auto fwd = (pos != s.end() && *pos == i) ? pos + 1 : pos;
    for (int c = 0; c < 3 && fwd != s.end(); ++c, ++fwd) nb.push_back(z_m[*fwd]);
    if (nb.empty()) continue;
    far[i] = std::abs(z_m[i] - median(nb)) > tau;
  }
  // A far point is a spike unless the plate got there and back in steps no larger than tau: a
  // deep unload-reload excursion (or a final unload, which has no way back) leaves the monotone
  // response by more than tau, but gradually; a glitch jumps there (docs/diagnosis.md). Each pass
  // chains from the last point reached gradually (or on the monotone response), so a glitch inside
  // an excursion does not cut the excursion off.
  std::vector<char> from_left(n, 0), to_right(n, 0);
  for (size_t i = 0, a = 0; i < n; ++i) {
    from_left[i] = !far[i] || i == 0 || std::abs(z_m[i] - z_m[a]) <= tau;
    if (from_left[i]) a = i;
  }
  for (size_t i = n, a = n - 1; i-- > 0;) {
    to_right[i] = !far[i] || i + 1 == n || std::abs(z_m[i] - z_m[a]) <= tau;
    if (to_right[i]) a = i;
  }
  for (size_t i = 0; i < n; ++i)
    if (far[i] && !(from_left[i] && to_right[i])) spikes.push_back(i);
  return spikes;
}

LinReg linear_regression(std::span<const double> x, std::span<const double> y) {
  LinReg r;
  const size_t n = std::min(x.size(), y.size());
  r.n = static_cast<int>(n);
  if (n < 2) return r;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0)) return r;
  r.c1 = sxy / sxx;
  r.c0 = my - r.c1 * mx;
  r.dof = static_cast<int>(n) - 2;
  double sse = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e = y[i] - r.c0 - r.c1 * x[i];
    sse += e * e;
  }
  r.sigma = r.dof > 0 ? std::sqrt(sse / r.dof) : std::numeric_limits<double>::infinity();
  r.se1 = r.sigma / std::sqrt(sxx);
  r.se0 = r.sigma * std::sqrt(1.0 / static_cast<double>(n) + mx * mx / sxx);
  r.ok = true;
  return r;
}

double t_pvalue(double t, double dof) {
  if (!std::isfinite(t)) return std::isnan(t) ? 1.0 : 0.0;
  if (!(dof > 0)) return 1.0;
  return std::clamp(2.0 * (1.0 - student_t_cdf(std::abs(t), dof)), 0.0, 1.0);
}

MeanTest mean_test(std::span<const double> v) {
  MeanTest m;
  m.n = static_cast<int>(v.size());
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= m.n;
  if (m.n < 2) {
    m.se = std::numeric_limits<double>::infinity();
    m.lo = -m.se;
    m.hi = m.se;
    return m;
  }
  double ss = 0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(ss / (m.n - 1));
  m.se = m.sd / std::sqrt(static_cast<double>(m.n));
  const double t = student_t_quantile(0.975, m.n - 1);
  m.lo = m.mean - t * m.se;
  m.hi = m.mean + t * m.se;
  m.p_value = m.se > 0 ? t_pvalue(m.mean / m.se, m.n - 1) : (m.mean != 0 ? 0.0 : 1.0);
  return m;
}

std::vector<UnloadBranch> find_unloads(std::span<const double> z_m, std::span<const double> p_pa,
                                       const std::vector<bool>& skip, double drop,
                                       double floor_fraction) {
  std::vector<UnloadBranch> out;
  const size_t n = std::min(z_m.size(), p_pa.size());
  auto skipped = [&](size_t i) { return i < skip.size() && skip[i]; };
  double peak = 0;
  for (size_t i = 0; i < n; ++i)
    if (!skipped(i)) peak = std::max(peak, p_pa[i]);
  const double p_floor = floor_fraction * peak;
  double pmax = -std::numeric_limits<double>::infinity();
  size_t u = 0;
  for (size_t i = 0; i < n; ++i) {
    if (skipped(i)) continue;
    if (p_pa[i] >= pmax) {
      pmax = p_pa[i];
      u = i;
      continue;
    }
    if (!(pmax >= p_floor) || !(pmax > 0) || p_pa[i] >= (1.0 - drop) * pmax) continue;
    UnloadBranch b;
    b.start = u;
    b.z_u = z_m[u];
    b.p_u = pmax;
    size_t end = i;
    while (end < n && (skipped(end) || p_pa[end] < pmax)) ++end;
    b.end = end;
    b.bottom = u;
    for (size_t j = u + 1; j < end; ++j)
      if (!skipped(j) && p_pa[j] < p_pa[b.bottom]) b.bottom = j;
    // Unloading begins where the sinkage peaks (the running pressure maximum may sit a noisy
    // point or two earlier); the branch runs from there down to the pressure minimum.
    size_t top = u;
    for (size_t j = u; j <= b.bottom; ++j)
      if (!skipped(j) && z_m[j] > z_m[top]) top = j;
    b.z_u = z_m[top];
    b.p_u = p_pa[top];
    std::vector<double> zz, pp;
    for (size_t j = top; j <= b.bottom; ++j) {
      if (skipped(j)) continue;
      zz.push_back(z_m[j]);
      pp.push_back(p_pa[j]);
    }
    b.points = static_cast<int>(zz.size());
    const LinReg r = linear_regression(zz, pp);
    if (r.ok && zz.size() >= 3 && r.c1 > 0) {
      b.slope_pa_per_m = r.c1;
      b.slope_se = r.se1;
      b.ok = true;
    }
    out.push_back(b);
    i = end == 0 ? 0 : end - 1;  // the loop's ++i lands on `end`, which regains pmax
  }
  return out;
}

}  // namespace soilsweep::fitting::diagnose
