// Bernstein fits: exact and noisy round trips on every published soil, interval coverage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/stats.hpp"
#include "support.hpp"

namespace soilsweep::fitting {
namespace {

using test::load_soils;
using test::power_curve;

constexpr double kPlates[2] = {0.2, 0.4};  // plate diameters, m (b = radius = 0.1, 0.2 m)

TEST(Stats, StudentTQuantileMatchesTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.2281, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 98), 1.9845, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 1e6), 1.95996, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.025, 5), -2.5706, 1e-4);
}

TEST(Bernstein, ExactCurveOfEveryPublishedSoil) {
  for (const auto& s : load_soils())
    for (double d : kPlates) {
      const double k = s.kc / (d / 2) + s.kphi;
      const auto c = power_curve(k, s.n, d, 0.0, 0);
      const PowerFit f = fit_bernstein(c.z, c.p);
      ASSERT_TRUE(f.ok) << s.name << ": " << f.message;
      EXPECT_NEAR(f.n, s.n, 1e-8) << s.name;
      EXPECT_NEAR(f.k / k, 1.0, 1e-8) << s.name;
      EXPECT_GT(f.r2, 0.999999);
      EXPECT_EQ(f.points, 100);
      EXPECT_DOUBLE_EQ(f.z_max_m, 0.05);
    }
}

TEST(Bernstein, NoisyRoundTripOfEveryPublishedSoil) {
  // 3% noise: n within 0.02 everywhere; k and n inside their 95% intervals. With ~60 curves
  // x 2 parameters, a correct 95% interval misses ~5% of the time, so the test counts the
  // misses and requires them to stay below the binomial 99.9% bound (not zero).
  // Noise is 3% of each reading (multiplicative), fitted with the matching error model.
  int cases = 0, misses = 0;
  FitOptions rel;
  rel.errors = ErrorModel::relative;
  for (const auto& s : load_soils())
    for (double d : kPlates) {
      const double k = s.kc / (d / 2) + s.kphi;
      const auto c = power_curve(k, s.n, d, 0.03, 1000u + static_cast<unsigned>(cases));
      const PowerFit f = fit_bernstein(c.z, c.p, rel);
      ASSERT_TRUE(f.ok) << s.name << ": " << f.message;
      EXPECT_NEAR(f.n, s.n, 0.02) << s.name << " d=" << d;
      misses += !(f.k_lo <= k && k <= f.k_hi);
      misses += !(f.n_lo <= s.n && s.n <= f.n_hi);
      EXPECT_LT(f.k_lo, f.k);
      EXPECT_GT(f.k_hi, f.k);
      cases += 2;
    }
  // Binomial(cases, 0.05): mean 0.05 cases; 99.9% bound ~ mean + 3.1 sd.
  const double mean = 0.05 * cases, sd = std::sqrt(cases * 0.05 * 0.95);
  EXPECT_LE(misses, mean + 3.1 * sd) << misses << " of " << cases << " intervals missed";
  RecordProperty("interval_misses", misses);
}

// For every published soil and both plates, 200 noisy seeds each (12,800 fits, drawn by the
// fixed-algorithm normal of tests/common/draws.hpp through power_curve, so the same fits with every
// standard library); the pooled coverage of the 95% interval of n must lie within 95 % +- band.
// The band: sampling, 3.3 binomial sd (sqrt(0.95 x 0.05 / 12800) = 0.19 %, so 0.64 %: a correct
// interval on fresh seeds fails 1 in 1000 times), plus the method's error, allowed up to 0.4 %: the
// interval is a t interval from the fit's own residuals, exact only for a linear model, and the
// coverages measured with these draws, 0.9502 (absolute noise) and 0.9496 (relative), put that error
// within |0.9502 - 0.95| + 1.96 sd = 0.40 % and 0.42 % at 95 % confidence (rounded to 0.4 %); so
// 95 +- 1.04 %. (It was 93-97 %, a 2 % method error, while the draws came from the library's
// normal_distribution; an interval 5 % too narrow covers 93.6 % / 93.8 % here, measured, and
// passed that band.)
struct Coverage {
  double rate = 0;
  int fits = 0;
};

Coverage coverage_of_n(test::Noise noise, ErrorModel errors) {
  // Independent noise for every soil, plate and seed (shared seeds would make the
  // multiplicative-noise fits of all soils identical in n error).
  int total = 0, covered = 0;
  FitOptions o;
  o.errors = errors;
  for (const auto& s : load_soils())
    for (double d : kPlates) {
      const double k = s.kc / (d / 2) + s.kphi;
      for (unsigned seed = 0; seed < 200; ++seed) {
        const auto c = power_curve(k, s.n, d, 0.03, static_cast<unsigned>(total) * 7919u + 17u, noise);
        const PowerFit f = fit_bernstein(c.z, c.p, o);
        if (!f.ok) ADD_FAILURE() << f.message;
        covered += (f.n_lo <= s.n && s.n <= f.n_hi);
        ++total;
      }
    }
  const double coverage = static_cast<double>(covered) / total;
  std::printf("coverage of the 95%% interval of n: %.4f over %d fits\n", coverage, total);
  return {coverage, total};
}

// 95 % +- (3.3 binomial sd + 0.4 % method error): see the comment above coverage_of_n.
double coverage_band(int fits) { return 3.3 * std::sqrt(0.95 * 0.05 / fits) + 0.004; }

TEST(Bernstein, IntervalOfNCovers95PercentOver200SeedsAbsoluteNoise) {
  const Coverage c = coverage_of_n(test::Noise::absolute, ErrorModel::absolute);
  EXPECT_EQ(c.fits, 12800);
  EXPECT_NEAR(c.rate, 0.95, coverage_band(c.fits));
}

TEST(Bernstein, IntervalOfNCovers95PercentOver200SeedsRelativeNoise) {
  const Coverage c = coverage_of_n(test::Noise::relative, ErrorModel::relative);
  EXPECT_EQ(c.fits, 12800);
  EXPECT_NEAR(c.rate, 0.95, coverage_band(c.fits));
}

TEST(Bernstein, DepthWindowAndTooFewPoints) {
  const auto c = power_curve(1e6, 0.7, 0.2, 0.0, 0);
  FitOptions o;
  o.z_max_m = 0.02;
  const PowerFit f = fit_bernstein(c.z, c.p, o);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.points, 40);
  EXPECT_LE(f.z_max_m, 0.02);
  const std::vector<double> z{0.0, 0.01}, p{0.0, 5.0};
  const PowerFit bad = fit_bernstein(z, p);
  EXPECT_FALSE(bad.ok);
  EXPECT_FALSE(bad.message.empty());
}

TEST(Bernstein, RobustOptionResistsSpikes) {
  auto c = power_curve(2e6, 0.6, 0.2, 0.01, 3, test::Noise::absolute);
  c.p[50] *= 5;  // isolated sensor spikes
  c.p[80] *= 0.1;
  FitOptions ols, rob;
  rob.robust = Robust::huber;
  const PowerFit a = fit_bernstein(c.z, c.p, ols);
  const PowerFit b = fit_bernstein(c.z, c.p, rob);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_LT(std::abs(b.n - 0.6), std::abs(a.n - 0.6));
  EXPECT_NEAR(b.n, 0.6, 0.02);
}

TEST(Preprocess, ZeroAtFirstContact) {
  const std::vector<double> travel{0.0, 0.001, 0.002, 0.003, 0.004};
  const std::vector<double> p{0.0, -1.0, 0.0, 10.0, 20.0};
  const Zeroed zr = zero_at_first_contact(travel, p);
  EXPECT_EQ(zr.first_contact, 3);
  EXPECT_NEAR(zr.z_m[3], 0.0, 1e-15);
  EXPECT_NEAR(zr.z_m[4], 0.001, 1e-15);
  EXPECT_LT(zr.z_m[0], 0.0);
  EXPECT_EQ(zero_at_first_contact(travel, std::vector<double>(5, 0.0)).first_contact, -1);
  EXPECT_EQ(zero_at_first_contact(travel, p, 15.0).first_contact, 4);
}

}  // namespace
}  // namespace soilsweep::fitting
