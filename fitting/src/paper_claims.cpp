#include "soilsweep/fitting/paper_claims.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace soilsweep::fitting {
namespace {

std::string f(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string f(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

double pct(double x) { return 100.0 * x; }

std::string steps_text(const StepStats& s, const char* what, int sign) {
  if (s.pairs == 0) return "no paired steps in the grid";
  return f("mean change of %s: %+.3g per paired step (sd %.3g, %d pairs, range %+.3g to %+.3g); %.0f %% of the "
           "steps %s",
           what, s.mean, s.sd, s.pairs, s.min, s.max, pct(s.consistency(sign)), sign > 0 ? "> 0" : "< 0");
}

// The directional rule: the mean has the sign and enough steps share it.
Verdict directional(const StepStats& s, int sign) {
  if (s.pairs == 0) return Verdict::untestable;
  return (sign * s.mean > 0 && s.consistency(sign) >= kSignConsistency) ? Verdict::agrees : Verdict::differs;
}

std::string directional_rule(const char* what, int sign) {
  return f("agrees when the mean step of %s is %s 0 and at least %.0f %% of the paired steps are %s 0", what,
           sign > 0 ? ">" : "<", pct(kSignConsistency), sign > 0 ? ">" : "<");
}

bool is_zero_pull_off(const GridSoil& s) { return std::abs(s.value(GridAxis::pull_off)) < 1e-9; }

Claim trend(std::string id, ClaimKind kind, std::string paper_text, const StepStats& s, const char* what, int sign) {
  return Claim{std::move(id), kind, std::move(paper_text), steps_text(s, what, sign), directional_rule(what, sign),
               directional(s, sign)};
}

}  // namespace

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::agrees: return "agrees";
    case Verdict::differs: return "differs";
    case Verdict::untestable: return "not testable";
  }
  return "?";
}

std::vector<Claim> range_claims(std::span<const GridSoil> results) {
  std::vector<Claim> out;
  const Range por = range_of(results, Quantity::porosity, 0);
  const Range k = range_of(results, Quantity::ln_k, 0);
  const Range n = range_of(results, Quantity::n, 0);
  auto have = [](const Range& r) { return r.count > 0 ? Verdict::agrees : Verdict::untestable; };
  {
    Verdict v = have(por);
    if (v == Verdict::agrees && !(std::abs(por.min - paper::kPorosityMin) <= kPorosityEndTolerance &&
                                  std::abs(por.max - paper::kPorosityMax) <= kPorosityEndTolerance))
      v = Verdict::differs;
    out.push_back({"range.porosity", ClaimKind::range,
                   f("porosity from %.2f to %.2f", paper::kPorosityMin, paper::kPorosityMax),
                   f("porosity from %.3f to %.3f (%d results)", por.min, por.max, por.count),
                   f("agrees when each end is within %.2f of the paper's", kPorosityEndTolerance), v});
  }
  {
    Verdict v = have(k);
    if (v == Verdict::agrees && !(std::abs(std::log(k.min / paper::kKMinSi)) <= std::log(kKEndFactor) &&
                                  std::abs(std::log(k.max / paper::kKMaxSi)) <= std::log(kKEndFactor)))
      v = Verdict::differs;
    out.push_back({"range.k", ClaimKind::range,
                   f("k from ~%.0f to ~%.0f kN/m^(n+2)", paper::kKMinSi * 1e-3, paper::kKMaxSi * 1e-3),
                   f("k from %.4g to %.4g kN/m^(n+2)", k.min * 1e-3, k.max * 1e-3),
                   f("agrees when each end is within a factor %.2g of the paper's", kKEndFactor), v});
  }
  {
    Verdict v = have(n);
    if (v == Verdict::agrees && !(std::abs(n.min - paper::kNMin) <= kNEndTolerance &&
                                  std::abs(n.max - paper::kNMax) <= kNEndTolerance))
      v = Verdict::differs;
    out.push_back({"range.n", ClaimKind::range, f("n from %.2f to %.2f", paper::kNMin, paper::kNMax),
                   f("n from %.3f to %.3f", n.min, n.max),
                   f("agrees when each end is within %.2f of the paper's", kNEndTolerance), v});
  }
  {
    int above = 0, fits = 0, good = 0;
    for (const auto& s : results) {
      if (!std::isfinite(s.n)) continue;
      ++fits;
      if (s.n > 1) ++above;
      if (s.r2 >= kGoodR2) ++good;
    }
    const double frac = fits ? static_cast<double>(above) / fits : 0.0;
    out.push_back({"range.n_above_one", ClaimKind::range,
                   f("%d of %d soils have n > 1, all others n < 1", paper::kSoilsAboveOne, paper::kSoils),
                   f("%d of %d soils have n > 1 (%.1f %%)", above, fits, pct(frac)),
                   f("agrees when at most %.0f %% of the soils have n > 1", pct(kAboveOneFraction)),
                   fits == 0 ? Verdict::untestable : (frac <= kAboveOneFraction ? Verdict::agrees : Verdict::differs)});
    const double gfrac = fits ? static_cast<double>(good) / fits : 0.0;
    out.push_back({"fit.bernstein", ClaimKind::fit_quality,
                   "all pressure-sinkage responses match the Bernstein form p = k z^n closely",
                   f("%d of %d fits have R^2 >= %.2f (%.0f %%)", good, fits, kGoodR2, pct(gfrac)),
                   f("agrees when at least %.0f %% of the fits have R^2 >= %.2f", pct(kGoodR2Fraction), kGoodR2),
                   fits == 0 ? Verdict::untestable : (gfrac >= kGoodR2Fraction ? Verdict::agrees : Verdict::differs)});
  }
  return out;
}

std::vector<Claim> trend_claims(std::span<const GridSoil> soils, double z_ref_m) {
  std::vector<Claim> out;
  const Quantity S = Quantity::ln_p_ref;
  out.push_back(trend("trend.precompression_stiffens", ClaimKind::stiffness_trend,
                      "increasing pre-compression height stiffens the response",
                      adjacent_steps(soils, GridAxis::precompression, S, z_ref_m), "ln p(z_ref)", +1));
  out.push_back(trend("trend.pull_off_stiffens", ClaimKind::stiffness_trend,
                      "increasing constant pull-off force (0 to -60 N) stiffens the response",
                      adjacent_steps(soils, GridAxis::pull_off, S, z_ref_m), "ln p(z_ref)", +1));
  {
    const double rf = main_effect_range(soils, GridAxis::friction, S, z_ref_m);
    const double rp = main_effect_range(soils, GridAxis::precompression, S, z_ref_m);
    const double ro = main_effect_range(soils, GridAxis::pull_off, S, z_ref_m);
    const bool testable = axis_levels(soils, GridAxis::friction).size() > 1 &&
                          axis_levels(soils, GridAxis::precompression).size() > 1 &&
                          axis_levels(soils, GridAxis::pull_off).size() > 1;
    out.push_back({"trend.friction_matters_less", ClaimKind::stiffness_trend,
                   "varying static friction has a less significant impact on the response",
                   f("main-effect range of ln p(z_ref): static friction %.3g, pre-compression %.3g, pull-off force %.3g",
                     rf, rp, ro),
                   "main-effect range = largest minus smallest mean of ln p(z_ref) over the levels of the axis; "
                   "agrees when static friction's is smaller than both others'",
                   !testable ? Verdict::untestable : (rf < rp && rf < ro ? Verdict::agrees : Verdict::differs)});
  }
  const std::vector<GridSoil> beds = beds_of(soils);
  out.push_back(trend("trend.precompression_lowers_porosity", ClaimKind::porosity_trend,
                      "increasing pre-compression height reduces porosity",
                      adjacent_steps(beds, GridAxis::precompression, Quantity::porosity, 0), "porosity", -1));
  out.push_back(trend("trend.friction_raises_porosity", ClaimKind::porosity_trend,
                      "increasing static friction increases porosity",
                      adjacent_steps(beds, GridAxis::friction, Quantity::porosity, 0), "porosity", +1));
  {
    const auto lv = axis_levels(beds, GridAxis::pull_off);
    Claim c{"trend.pull_off_porosity_step", ClaimKind::porosity_trend,
            "a step change in porosity when pull-off force is introduced, which stabilises for f0 < -20 N", "",
            f("step = paired change of porosity from f0 = 0 to the first non-zero level; later = each paired "
              "change between adjacent levels both <= %.0f N; agrees when at least %.0f %% of the step's pairs "
              "share its sign and every later mean change is at most %.2g of the step's",
              paper::kPlateauPullOffN, pct(kSignConsistency), kPlateauRatio),
            Verdict::untestable};
    if (lv.size() >= 2 && std::abs(lv[0]) < 1e-9) {
      const StepStats step = level_change(beds, GridAxis::pull_off, lv[0], lv[1], Quantity::porosity, 0);
      const int sign = step.mean >= 0 ? +1 : -1;
      c.found = f("step 0 -> %g N: mean %+.4f (%d pairs, %.0f %% same sign)", lv[1], step.mean, step.pairs,
                  pct(step.consistency(sign)));
      double worst = 0;
      int later = 0;
      for (std::size_t i = 1; i + 1 < lv.size(); ++i) {
        if (!(lv[i] <= paper::kPlateauPullOffN + 1e-9 && lv[i + 1] <= paper::kPlateauPullOffN + 1e-9)) continue;
        const StepStats s = level_change(beds, GridAxis::pull_off, lv[i], lv[i + 1], Quantity::porosity, 0);
        if (s.pairs == 0) continue;
        ++later;
        worst = std::max(worst, std::abs(s.mean));
        c.found += f("; %g -> %g N: mean %+.4f", lv[i], lv[i + 1], s.mean);
      }
      if (step.pairs > 0 && later > 0)
        c.verdict = (step.consistency(sign) >= kSignConsistency && worst <= kPlateauRatio * std::abs(step.mean))
                        ? Verdict::agrees
                        : Verdict::differs;
      else
        c.found += "; no pair of adjacent levels both <= -20 N: stabilisation not testable";
    } else {
      c.found = "the grid has no f0 = 0 level, or a single pull-off level";
    }
    out.push_back(c);
  }
  {
    const auto dl = axis_levels(soils, GridAxis::diameter);
    const bool two = dl.size() >= 2;
    const double small = two ? dl.front() : 0, large = two ? dl.back() : 0;
    const auto nonzero = [](const GridSoil& s) { return !is_zero_pull_off(s); };
    const StepStats a = two ? level_change(soils, GridAxis::diameter, large, small, S, z_ref_m, nonzero) : StepStats{};
    const StepStats b =
        two ? level_change(soils, GridAxis::diameter, large, small, S, z_ref_m, is_zero_pull_off) : StepStats{};
    const std::string sizes = two ? f("%g m vs %g m plate", small, large) : std::string("one plate size");
    Claim ca = trend("trend.small_plate_stiffer", ClaimKind::plate_size,
                     "the 0.2 m plate gives a stiffer response than the 0.4 m plate (f0 != 0), consistently", a,
                     "ln p(z_ref) from the large to the small plate", +1);
    ca.found = sizes + ", f0 != 0: " + ca.found;
    out.push_back(ca);
    Claim cb{"trend.plate_exception_at_zero_pull_off", ClaimKind::plate_size,
             "except at f0 = 0 N, where the smaller plate is not stiffer",
             sizes + ", f0 = 0: " + steps_text(b, "ln p(z_ref) from the large to the small plate", +1),
             "agrees when the rule of trend.small_plate_stiffer fails at f0 = 0 (mean <= 0 or fewer than " +
                 f("%.0f %%", pct(kSignConsistency)) + " of the pairs > 0)",
             Verdict::untestable};
    if (b.pairs > 0) cb.verdict = directional(b, +1) == Verdict::agrees ? Verdict::differs : Verdict::agrees;
    out.push_back(cb);
  }
  return out;
}

double nearest_level(std::span<const GridSoil> soils, GridAxis a, double value) {
  double best = NAN;
  for (double lv : axis_levels(soils, a))
    if (std::isnan(best) || std::abs(lv - value) < std::abs(best - value)) best = lv;
  return best;
}

std::optional<GridSoil> soil_nearest(std::span<const GridSoil> soils, double friction, double pull_off_n,
                                     double precompression_m, double diameter_m) {
  const std::array<double, kGridAxes> want{nearest_level(soils, GridAxis::friction, friction),
                                           nearest_level(soils, GridAxis::pull_off, pull_off_n),
                                           nearest_level(soils, GridAxis::precompression, precompression_m),
                                           nearest_level(soils, GridAxis::diameter, diameter_m)};
  for (const auto& s : soils) {
    bool ok = true;
    for (std::size_t i = 0; i < kGridAxes; ++i)
      ok = ok && std::abs(s.at[i] - want[i]) <= 1e-9 * std::max(1.0, std::abs(want[i]));
    if (ok) return s;
  }
  return std::nullopt;
}

std::vector<Claim> field_match_claims(std::span<const GridSoil> soils, const std::optional<GridSoil>& selected) {
  std::vector<Claim> out;
  const auto t4 = soil_nearest(soils, paper::kTable4Friction, paper::kTable4PullOffN, paper::kTable4PrecompressionM,
                               paper::kMatchDiameterM);
  auto where = [](const GridSoil& s) {
    return f("static friction %g, pull-off %g N, pre-compression %.3g m, plate %g m", s.value(GridAxis::friction),
             s.value(GridAxis::pull_off), s.value(GridAxis::precompression), s.value(GridAxis::diameter));
  };
  {
    Claim c{"match.eq6_selects_table4", ClaimKind::field_match,
            f("for the field response k = %.0f kN/m^(n+2), n = %.2f, Eq. 6 selects static friction %.1f, pull-off "
              "%.0f N, pre-compression %.3f m (Table 4)",
              paper::kFieldKSi * 1e-3, paper::kFieldN, paper::kTable4Friction, paper::kTable4PullOffN,
              paper::kTable4PrecompressionM),
            "no soil to select", "agrees when Eq. 6's choice is the grid point nearest to Table 4's values",
            Verdict::untestable};
    if (selected && t4) {
      c.found = "Eq. 6 selects " + where(*selected) +
                f(" (k = %.4g kN/m^(n+2), n = %.3f, porosity %.3f); nearest grid point to Table 4: ",
                  selected->k_si * 1e-3, selected->n, selected->porosity) +
                where(*t4);
      bool same = true;
      for (std::size_t i = 0; i < kGridAxes; ++i) same = same && std::abs(selected->at[i] - t4->at[i]) <= 1e-9;
      c.verdict = same ? Verdict::agrees : Verdict::differs;
    }
    out.push_back(c);
  }
  {
    Claim c{"match.table4_soil", ClaimKind::field_match,
            f("the soil of Table 4 has k = %.0f kN/m^(n+2), n = %.2f, porosity %.2f", paper::kTable4KSi * 1e-3,
              paper::kTable4N, paper::kTable4Porosity),
            "no soil near Table 4's grid point",
            f("agrees when k is within a factor %.2g, n within %.2f and porosity within %.2f of Table 4", kKEndFactor,
              kNEndTolerance, kPorosityEndTolerance),
            Verdict::untestable};
    if (t4) {
      c.found = where(*t4) + f(": k = %.4g kN/m^(n+2), n = %.3f, porosity %.3f", t4->k_si * 1e-3, t4->n, t4->porosity);
      const bool ok = std::abs(std::log(t4->k_si / paper::kTable4KSi)) <= std::log(kKEndFactor) &&
                      std::abs(t4->n - paper::kTable4N) <= kNEndTolerance &&
                      std::abs(t4->porosity - paper::kTable4Porosity) <= kPorosityEndTolerance;
      c.verdict = ok ? Verdict::agrees : Verdict::differs;
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace soilsweep::fitting
