// Bekker joint fits: round trips on every published soil, ill-posedness verdict.
#include <gtest/gtest.h>

#include <cmath>

#include "soilsweep/fitting/bekker.hpp"
#include "support.hpp"

namespace soilsweep::fitting {
namespace {

using test::load_soils;
using test::power_curve;

std::vector<PlateCurve> bekker_curves(const test::Soil& s, double noise, unsigned seed,
                                      test::Noise kind = test::Noise::relative) {
  std::vector<PlateCurve> out;
  for (double d : {0.2, 0.4}) {  // b = 0.1 and 0.2 m
    const auto c = power_curve(s.kc / (d / 2) + s.kphi, s.n, d, noise, seed++, kind);
    out.push_back(PlateCurve{d, c.z, c.p, {}});
  }
  return out;
}

TEST(Bekker, ExactCurvesOfEveryPublishedSoil) {
  for (const auto& s : load_soils()) {
    const BekkerFit f = fit_bekker(bekker_curves(s, 0.0, 0));
    ASSERT_TRUE(f.ok) << s.name << ": " << f.message;
    EXPECT_NEAR(f.n.value, s.n, 1e-7) << s.name;
    EXPECT_NEAR(f.kc.value, s.kc, 1e-6 * (std::abs(s.kc) + std::abs(s.kphi) * 0.1)) << s.name;
    EXPECT_NEAR(f.kphi.value / s.kphi, 1.0, 1e-6) << s.name;
    EXPECT_EQ(f.plate_radii_m.size(), 2u);
    // Plates of 0.1 and 0.2 m radius: rows [10, 1] and [5, 1].
    EXPECT_GT(f.condition_number, 10);
    EXPECT_LT(f.condition_number, 40);
  }
}

TEST(Bekker, NoisyRoundTripOfEveryPublishedSoil) {
  // 3% multiplicative noise fitted with the relative error model: n within 0.02; kc, kphi and n
  // within their 95% intervals up to the binomial 99.9% bound on the number of misses.
  FitOptions rel;
  rel.errors = ErrorModel::relative;
  int cases = 0, misses = 0;
  unsigned seed = 500;
  for (const auto& s : load_soils()) {
    const BekkerFit f = fit_bekker(bekker_curves(s, 0.03, seed += 2), rel);
    ASSERT_TRUE(f.ok) << s.name << ": " << f.message;
    EXPECT_NEAR(f.n.value, s.n, 0.02) << s.name;
    misses += !f.kc.contains(s.kc) + !f.kphi.contains(s.kphi) + !f.n.contains(s.n);
    cases += 3;
    // A soil with kc = 0 (Chrono SCM presets) must come out with kc's interval around zero,
    // and a published kc < 0 artefact must be called ill-posed.
    if (s.kc < 0) {
      EXPECT_TRUE(f.ill_posed) << s.name;
    }
    if (s.kc == 0) {
      EXPECT_TRUE(f.kc.straddles_zero() || f.ill_posed) << s.name;
    }
  }
  const double mean = 0.05 * cases, sd = std::sqrt(cases * 0.05 * 0.95);
  EXPECT_LE(misses, mean + 3.1 * sd) << misses << " of " << cases;
}

TEST(Bekker, WellSeparatedPlatesOfAFrictionalSoilAreWellPosed) {
  test::Soil s;
  s.n = 0.79;
  s.kc = 102e3;
  s.kphi = 5301e3;  // LETE sand
  FitOptions rel;
  rel.errors = ErrorModel::relative;
  const BekkerFit f = fit_bekker(bekker_curves(s, 0.01, 7), rel);
  ASSERT_TRUE(f.ok);
  EXPECT_FALSE(f.ill_posed) << f.reason;
  EXPECT_NE(f.reason.find("well-posed"), std::string::npos);
}

TEST(Bekker, ClosePlatesAreIllConditionedAndSaySo) {
  // 0.040 vs 0.045 m plates (the shipped measured data): plate-system condition number in the
  // hundreds; with 3% noise the kc interval is wide and straddles zero for a small kc.
  const double d1 = 0.040, d2 = 0.045;
  const double radii[2] = {d1 / 2, d2 / 2};
  const double cond = plate_system_condition_number(radii);
  EXPECT_GT(cond, 100);
  EXPECT_LT(cond, 1000);
  std::vector<PlateCurve> curves;
  unsigned seed = 11;
  for (double d : {d1, d2}) {
    const auto c = power_curve(0.5e3 / (d / 2) + 1500e3, 0.9, d, 0.03, seed++);
    curves.push_back(PlateCurve{d, c.z, c.p, {}});
  }
  FitOptions rel;
  rel.errors = ErrorModel::relative;
  const BekkerFit f = fit_bekker(curves, rel);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_NEAR(f.condition_number, cond, 1e-9 * cond);
  EXPECT_TRUE(f.ill_posed);
  EXPECT_NE(f.reason.find("straddles zero"), std::string::npos) << f.reason;
}

TEST(Bekker, NeedsTwoPlateSizes) {
  const auto c = power_curve(1e6, 0.8, 0.2, 0.0, 0);
  const std::vector<PlateCurve> one{PlateCurve{0.2, c.z, c.p, {}}, PlateCurve{0.2, c.z, c.p, {}}};
  const BekkerFit f = fit_bekker(one);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.message.find("two plate sizes"), std::string::npos);
}

}  // namespace
}  // namespace soilsweep::fitting
