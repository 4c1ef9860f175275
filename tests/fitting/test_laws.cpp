// Offset and two-segment power laws, AIC/BIC comparison, Reece and Janosi-Hanamoto fits.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "soilsweep/fitting/janosi.hpp"
#include "soilsweep/fitting/offset.hpp"
#include "soilsweep/fitting/reece.hpp"
#include "soilsweep/fitting/two_segment.hpp"
#include "support.hpp"

namespace soilsweep::fitting {
namespace {

// N points on [z_lo, z_hi] of law p(z) with relative Gaussian noise.
template <class F>
test::Curve curve_of(F p_of, double z_lo, double z_hi, double noise, unsigned seed, int n = 120) {
  test::Curve c;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < n; ++i) {
    const double z = z_lo + (z_hi - z_lo) * i / (n - 1);
    c.z.push_back(z);
    c.p.push_back(p_of(z) * (1 + noise * g(rng)));
  }
  return c;
}

FitOptions relative() {
  FitOptions o;
  o.errors = ErrorModel::relative;
  return o;
}

TEST(Offset, RecoversTheShiftAndWinsByAic) {
  const double k = 3e6, n = 0.7, z0 = -0.003;  // loaded before the recorded zero
  const auto c = curve_of([&](double z) { return k * std::pow(z - z0, n); }, 0.0005, 0.05, 0.01, 4);
  const ModelFit off = fit_offset(c.z, c.p, relative());
  const ModelFit ber = fit_bernstein_model(c.z, c.p, relative());
  ASSERT_TRUE(off.ok) << off.message;
  ASSERT_TRUE(ber.ok);
  EXPECT_TRUE(off.find("z0")->contains(z0)) << off.value("z0");
  EXPECT_TRUE(off.find("n")->contains(n)) << off.value("n");
  EXPECT_TRUE(off.find("k")->contains(k)) << off.value("k");
  const ModelComparison cmp = compare_models({ber, off});
  EXPECT_EQ(cmp.best_aic, "offset");
  EXPECT_EQ(cmp.best_bic, "offset");
  EXPECT_GT(cmp.ranks.back().delta_aic, 10);
}

TEST(Offset, PureBernsteinCurveGivesZeroOffsetAndBicPrefersBernstein) {
  const auto c = curve_of([](double z) { return 2e6 * std::pow(z, 0.9); }, 0.001, 0.05, 0.02, 5);
  const ModelFit off = fit_offset(c.z, c.p, relative());
  const ModelFit ber = fit_bernstein_model(c.z, c.p, relative());
  ASSERT_TRUE(off.ok) << off.message;
  EXPECT_TRUE(off.find("z0")->contains(0.0)) << off.value("z0");
  const ModelComparison cmp = compare_models({ber, off});
  EXPECT_EQ(cmp.best_bic, "bernstein");
}

TEST(TwoSegment, FindsTheKneeOfALayeredBed) {
  const double k = 1e6, n1 = 0.5, n2 = 1.3, zb = 0.02;
  auto law = [&](double z) { return z <= zb ? k * std::pow(z, n1) : k * std::pow(zb, n1) * std::pow(z / zb, n2); };
  const auto c = curve_of(law, 0.001, 0.06, 0.01, 6);
  const ModelFit two = fit_two_segment(c.z, c.p, relative());
  ASSERT_TRUE(two.ok) << two.message;
  EXPECT_TRUE(two.find("n1")->contains(n1)) << two.value("n1");
  EXPECT_TRUE(two.find("n2")->contains(n2)) << two.value("n2");
  EXPECT_NEAR(two.value("zb"), zb, 0.002);
  EXPECT_TRUE(two.find("k")->contains(k)) << two.value("k");
  const ModelComparison cmp = compare_models(
      {fit_bernstein_model(c.z, c.p, relative()), fit_offset(c.z, c.p, relative()), two});
  EXPECT_EQ(cmp.best_aic, "two-segment");
  EXPECT_EQ(cmp.best_bic, "two-segment");
  ASSERT_EQ(cmp.ranks.size(), 3u);
  EXPECT_NEAR(cmp.ranks[0].aic_weight + cmp.ranks[1].aic_weight + cmp.ranks[2].aic_weight, 1.0, 1e-12);
}

TEST(Reece, RecoversDimensionlessModuliFromTwoPlates) {
  const double c_pa = 5e3, gamma = 15e3, kcp = 20, kphip = 800, n = 0.8;
  std::vector<PlateCurve> curves;
  unsigned seed = 20;
  for (double b : {0.2, 0.4}) {
    const auto cv = curve_of([&](double z) { return (c_pa * kcp + gamma * b / 2 * kphip) * std::pow(z / b, n); },
                             0.001, 0.05, 0.02, seed++);
    curves.push_back(PlateCurve{b, cv.z, cv.p, {}});
  }
  const ReeceFit f = fit_reece(curves, c_pa, gamma, relative());
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_TRUE(f.kc_prime.contains(kcp)) << f.kc_prime.value << " [" << f.kc_prime.lo << ", " << f.kc_prime.hi << "]";
  EXPECT_TRUE(f.kphi_prime.contains(kphip)) << f.kphi_prime.value;
  EXPECT_TRUE(f.n.contains(n)) << f.n.value;
  EXPECT_NEAR(f.predict(0.3, 0.02) / ((c_pa * kcp + gamma * 0.15 * kphip) * std::pow(0.02 / 0.3, n)), 1.0, 0.03);
  // Cohesionless: one plate is enough.
  const ReeceFit g = fit_reece(std::span(curves).first(1), 0.0, gamma, relative());
  EXPECT_FALSE(fit_reece(std::span(curves).first(1), c_pa, gamma).ok);
  ASSERT_TRUE(g.ok) << g.message;
  EXPECT_EQ(g.fit.find("kc_prime"), nullptr);
}

TEST(Janosi, RecoversCohesionFrictionAndK) {
  const double c = 4e3, phi = 32, K = 0.012;
  std::vector<ShearCurve> curves;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, 1);
  for (double sigma : {10e3, 25e3, 40e3}) {
    ShearCurve s{sigma, {}, {}};
    const double tmax = c + sigma * std::tan(phi * std::numbers::pi / 180);
    for (int i = 0; i <= 80; ++i) {
      const double j = 0.1 * i / 80;
      s.j_m.push_back(j);
      s.tau_pa.push_back(tmax * (1 - std::exp(-j / K)) + 0.01 * tmax * g(rng));
    }
    curves.push_back(s);
  }
  const JanosiFit f = fit_janosi(curves);
  ASSERT_TRUE(f.ok) << f.message;
  ASSERT_TRUE(f.separable);
  EXPECT_TRUE(f.fit.find("c")->contains(c)) << f.fit.value("c");
  EXPECT_TRUE(f.fit.find("phi")->contains(phi)) << f.fit.value("phi");
  EXPECT_TRUE(f.fit.find("K")->contains(K)) << f.fit.value("K");
  // The standard form rises from zero; the paper's printed exp(-K/j) would start at tau_max.
  EXPECT_NEAR(f.predict(10e3, 0.0), 0.0, 1e-9);
  EXPECT_GT(f.predict(10e3, 0.1), 0.99 * (c + 10e3 * std::tan(phi * std::numbers::pi / 180)));
  const JanosiFit one = fit_janosi(std::span(curves).first(1));
  ASSERT_TRUE(one.ok);
  EXPECT_FALSE(one.separable);
  EXPECT_NE(one.fit.find("tau_max"), nullptr);
}

}  // namespace
}  // namespace soilsweep::fitting
