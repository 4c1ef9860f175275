// Bekker joint fits: round trips on every published soil, ill-posedness verdict.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../common/binomial.hpp"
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
    // A published kc < 0 artefact must be called ill-posed (every one of 400 measured draws). A
    // soil with kc = 0 (Chrono SCM presets) should come out with kc's interval around zero; whether
    // one draw's does is a matter of chance (not so, and not ill-posed, in 8 of 400 measured draws
    // of the two soils), so it is counted with the other intervals in `misses`, not asserted per draw.
    if (s.kc < 0) {
      EXPECT_TRUE(f.ill_posed) << s.name;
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
  // hundreds, the same for every draw; with 3% noise and a small kc (0.5 kN/m^(n+1)) the kc
  // interval is wide (its se above kc itself) and straddles zero, and the verdict says so. Whether
  // one draw straddles is a matter of chance, so the claim is checked as a rate over kSeeds seeds:
  // measured over 4000 seeds (power_curve seeds 1000000 + 2i and + 2i + 1, i < 4000, the draws of
  // tests/common/draws.hpp), the fit was ill-posed in 3753 and named a straddling interval in 3711
  // (mean se of kc 1.16 kN/m^(n+1)); the counts here (other seeds) must reach what those rates'
  // one-sided 95% lower bounds allow but with probability 1e-3 (tests/common/binomial.hpp), 84 and
  // 83 of 100.
  const double d1 = 0.040, d2 = 0.045, kc = 0.5e3;
  const double radii[2] = {d1 / 2, d2 / 2};
  const double cond = plate_system_condition_number(radii);
  EXPECT_GT(cond, 100);
  EXPECT_LT(cond, 1000);
  constexpr int kSeeds = 100;
  int ill = 0, straddles = 0;
  double kc_se = 0;
  FitOptions rel;
  rel.errors = ErrorModel::relative;
  for (int i = 0; i < kSeeds; ++i) {
    std::vector<PlateCurve> curves;
    unsigned seed = 11u + 2u * static_cast<unsigned>(i);
    for (double d : {d1, d2}) {
      const auto c = power_curve(kc / (d / 2) + 1500e3, 0.9, d, 0.03, seed++);
      curves.push_back(PlateCurve{d, c.z, c.p, {}});
    }
    const BekkerFit f = fit_bekker(curves, rel);
    ASSERT_TRUE(f.ok) << f.message;
    EXPECT_NEAR(f.condition_number, cond, 1e-9 * cond);
    // The verdict follows its criteria on every draw: a straddling kc interval is named.
    const bool says_straddles = f.reason.find("the 95% interval of kc") != std::string::npos &&
                                f.reason.find("straddles zero") != std::string::npos;
    EXPECT_EQ(says_straddles, f.kc.straddles_zero()) << "seed " << seed - 2 << ": " << f.reason;
    EXPECT_EQ(f.ill_posed, f.kc.value < 0 || f.kphi.value < 0 || f.kc.straddles_zero() || f.kphi.straddles_zero())
        << f.reason;
    ill += f.ill_posed;
    straddles += says_straddles;
    kc_se += f.kc.se / kSeeds;
  }
  const int min_ill = soilsweep::test::min_successes(kSeeds, soilsweep::test::rate_lower_bound(3753, 4000));
  const int min_straddles = soilsweep::test::min_successes(kSeeds, soilsweep::test::rate_lower_bound(3711, 4000));
  std::printf("close plates: ill-posed %d/%d (at least %d), kc straddles zero %d/%d (at least %d), mean se(kc) %.0f\n",
              ill, kSeeds, min_ill, straddles, kSeeds, min_straddles, kc_se);
  EXPECT_GE(ill, min_ill);
  EXPECT_GE(straddles, min_straddles);
  EXPECT_GT(kc_se, kc);  // the plates cannot resolve kc: its se exceeds its value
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
