// Matching rules: the paper's Eq. 6 (integral difference) and L2 curve distances.
#include "soilsweep/fitting/match.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace soilsweep::fitting {
namespace {

// A curve p(z) by linear interpolation of points sorted by sinkage (z > 0 only).
struct Interp {
  std::vector<double> z, p;
  explicit Interp(std::span<const double> zs, std::span<const double> ps) {
    std::vector<size_t> idx;
    for (size_t i = 0; i < std::min(zs.size(), ps.size()); ++i)
      if (zs[i] > 0 && std::isfinite(ps[i])) idx.push_back(i);
    std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return zs[a] < zs[b]; });
    for (size_t i : idx) {
      z.push_back(zs[i]);
      p.push_back(ps[i]);
    }
  }
  bool usable() const { return z.size() >= 2 && z.back() > z.front(); }
  double operator()(double x) const {
    if (x <= z.front()) return p.front();
    if (x >= z.back()) return p.back();
    const auto it = std::upper_bound(z.begin(), z.end(), x);
    const size_t i = static_cast<size_t>(it - z.begin());
    const double w = (x - z[i - 1]) / (z[i] - z[i - 1]);
    return p[i - 1] + w * (p[i] - p[i - 1]);
  }
};

double law(double k, double n, double z) { return z > 0 ? k * std::pow(z, n) : 0.0; }

}  // namespace

double power_law_integral(double k, double n, double z0, double z1) {
  return k * (std::pow(z1, n + 1) - std::pow(std::max(z0, 0.0), n + 1)) / (n + 1);
}

std::optional<MatchRule> parse_match_rule(const std::string& s) {
  if (s == "eq6") return MatchRule::eq6;
  if (s == "l2" || s == "l2-log") return MatchRule::l2_log;
  if (s == "l2-linear") return MatchRule::l2_linear;
  return std::nullopt;
}

const char* match_rule_name(MatchRule r) {
  switch (r) {
    case MatchRule::eq6: return "eq6";
    case MatchRule::l2_log: return "l2-log";
    case MatchRule::l2_linear: return "l2-linear";
  }
  return "?";
}

MatchResult match(const MatchTarget& t, std::span<const Candidate> cands, const MatchOptions& opt) {
  MatchResult res;
  if (!(opt.z_hi_m > opt.z_lo_m) || opt.z_lo_m < 0) {
    res.message = "the depth range must satisfy 0 <= z_lo < z_hi";
    return res;
  }
  if (!(t.k > 0) || !std::isfinite(t.n)) {
    res.message = "the target law needs k > 0 and a finite n";
    return res;
  }
  res.target_area_pa_m = power_law_integral(t.k, t.n, opt.z_lo_m, opt.z_hi_m);
  const Interp tcurve(t.z_m, t.p_pa);
  const bool t_has = opt.use_curves && tcurve.usable();
  std::vector<MatchScore> scores;
  for (size_t i = 0; i < cands.size(); ++i) {
    const Candidate& c = cands[i];
    if (opt.diameter_m && std::abs(c.diameter_m - *opt.diameter_m) > 1e-9) continue;
    if (!(c.k > 0) || !std::isfinite(c.n)) continue;
    ++res.considered;
    MatchScore s;
    s.index = i;
    s.eq6_abs_pa_m = std::abs(res.target_area_pa_m - power_law_integral(c.k, c.n, opt.z_lo_m, opt.z_hi_m));
    s.eq6_rel = s.eq6_abs_pa_m / res.target_area_pa_m;
    const Interp ccurve(c.z_m, c.p_pa);
    const bool c_has = opt.use_curves && ccurve.usable();
    s.curves_used = t_has && c_has;
    // Shared range: recorded curves limit it; laws extend over the stated range.
    double lo = opt.z_lo_m, hi = opt.z_hi_m;
    if (s.curves_used) {
      lo = std::max(tcurve.z.front(), ccurve.z.front());
      hi = std::min(tcurve.z.back(), ccurve.z.back());
    }
    if (!(hi > lo)) {
      s.l2_log = s.l2_linear_pa = INFINITY;
    } else {
      double sl = 0, sq = 0;
      for (int g = 0; g < opt.grid; ++g) {
        const double z = lo + (hi - lo) * (g + 0.5) / opt.grid;
        const double pt = s.curves_used ? tcurve(z) : law(t.k, t.n, z);
        const double pc = s.curves_used ? ccurve(z) : law(c.k, c.n, z);
        sq += (pt - pc) * (pt - pc);
        const double floor = 1e-9 * std::max(std::abs(pt), std::abs(pc)) + 1e-12;
        const double d = std::log(std::max(pt, floor)) - std::log(std::max(pc, floor));
        sl += d * d;
      }
      s.l2_log = std::sqrt(sl / opt.grid);
      s.l2_linear_pa = std::sqrt(sq / opt.grid);
    }
    s.shared_lo_m = lo;
    s.shared_hi_m = hi;
    scores.push_back(s);
  }
  auto key = [&](const MatchScore& s) {
    switch (opt.rule) {
      case MatchRule::eq6: return s.eq6_abs_pa_m;
      case MatchRule::l2_log: return s.l2_log;
      case MatchRule::l2_linear: return s.l2_linear_pa;
    }
    return s.eq6_abs_pa_m;
  };
  std::stable_sort(scores.begin(), scores.end(), [&](const MatchScore& a, const MatchScore& b) { return key(a) < key(b); });
  if (opt.top > 0 && scores.size() > static_cast<size_t>(opt.top)) scores.resize(static_cast<size_t>(opt.top));
  res.ranked = std::move(scores);
  res.ok = true;
  if (res.considered == 0) res.message = "no candidate for the requested plate diameter";
  return res;
}

}  // namespace soilsweep::fitting
