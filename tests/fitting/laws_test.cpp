// Offset and two-segment power laws, AIC/BIC comparison, Reece and Janosi-Hanamoto fits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>

#include "../common/binomial.hpp"
#include "../common/draws.hpp"
#include "soilsweep/fitting/janosi.hpp"
#include "soilsweep/fitting/offset.hpp"
#include "soilsweep/fitting/reece.hpp"
#include "soilsweep/fitting/two_segment.hpp"
#include "support.hpp"

namespace soilsweep::fitting {
namespace {

// N points on [z_lo, z_hi] of law p(z) with relative Gaussian noise (fixed-algorithm draws).
template <class F>
test::Curve curve_of(F p_of, double z_lo, double z_hi, double noise, unsigned seed, int n = 120) {
  test::Curve c;
  std::mt19937_64 rng(seed);
  ::soilsweep::test::Normal g;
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

// Whether one noisy curve's 95% interval holds the truth is a matter of chance (about 1 in 20 do
// not), so every test below fits kSeeds curves (seeds 10 i + the test's offset, i < kSeeds) and
// counts, per parameter, the curves whose interval holds the truth. The count must reach what the
// rate measured over 4000 other seeds (10 i + offset + 100000, i < 4000, same draws and fits) allows
// but with probability 1e-3, from that rate's one-sided 95% lower bound (tests/common/binomial.hpp).
// What held on all 4000 seeds (fit ok, the model chosen by AIC/BIC, the knee within 2 mm, ...) is
// checked on every curve.
constexpr int kSeeds = 200;
constexpr int kMeasuredOf = 4000;
int at_least(int measured) {
  return soilsweep::test::min_successes(kSeeds, soilsweep::test::rate_lower_bound(measured, kMeasuredOf));
}
unsigned seed_of(int i, unsigned offset) { return 10u * static_cast<unsigned>(i) + offset; }

// Counts of intervals that hold the truth, by parameter name.
struct Tally {
  std::map<std::string, int> held;
  void operator()(const std::string& name, bool ok) { held[name] += ok; }
  // Measured of 4000: name -> count.
  void expect(const std::map<std::string, int>& measured) const {
    for (const auto& [name, m] : measured) {
      const int got = held.count(name) ? held.at(name) : 0;
      std::printf("  %s: %d/%d (at least %d; measured %d/%d)\n", name.c_str(), got, kSeeds,
                  at_least(m), m, kMeasuredOf);
      EXPECT_GE(got, at_least(m)) << name;
    }
  }
};

TEST(Offset, RecoversTheShiftAndWinsByAic) {
  const double k = 3e6, n = 0.7, z0 = -0.003;  // loaded before the recorded zero
  Tally t;
  for (int i = 0; i < kSeeds; ++i) {
    const auto c = curve_of([&](double z) { return k * std::pow(z - z0, n); }, 0.0005, 0.05, 0.01, seed_of(i, 0));
    const ModelFit off = fit_offset(c.z, c.p, relative());
    const ModelFit ber = fit_bernstein_model(c.z, c.p, relative());
    ASSERT_TRUE(off.ok) << off.message;
    ASSERT_TRUE(ber.ok);
    t("z0", off.find("z0")->contains(z0));
    t("n", off.find("n")->contains(n));
    t("k", off.find("k")->contains(k));
    const ModelComparison cmp = compare_models({ber, off});
    EXPECT_EQ(cmp.best_aic, "offset") << "seed " << seed_of(i, 0);
    EXPECT_EQ(cmp.best_bic, "offset") << "seed " << seed_of(i, 0);
    EXPECT_GT(cmp.ranks.back().delta_aic, 10);  // measured: at least 333 on 4000 seeds
  }
  t.expect({{"z0", 3798}, {"n", 3797}, {"k", 3803}});
}

TEST(Offset, PureBernsteinCurveGivesZeroOffsetAndBicPrefersBernstein) {
  Tally t;
  for (int i = 0; i < kSeeds; ++i) {
    const auto c = curve_of([](double z) { return 2e6 * std::pow(z, 0.9); }, 0.001, 0.05, 0.02, seed_of(i, 1));
    const ModelFit off = fit_offset(c.z, c.p, relative());
    const ModelFit ber = fit_bernstein_model(c.z, c.p, relative());
    ASSERT_TRUE(off.ok) << off.message;
    t("z0", off.find("z0")->contains(0.0));
    // BIC's choice of the true model is a rate too: 3972 of the 4000 measured seeds.
    t("bic prefers bernstein", compare_models({ber, off}).best_bic == "bernstein");
  }
  t.expect({{"z0", 3810}, {"bic prefers bernstein", 3972}});
}

TEST(TwoSegment, FindsTheKneeOfALayeredBed) {
  const double k = 1e6, n1 = 0.5, n2 = 1.3, zb = 0.02;
  auto law = [&](double z) { return z <= zb ? k * std::pow(z, n1) : k * std::pow(zb, n1) * std::pow(z / zb, n2); };
  Tally t;
  for (int i = 0; i < kSeeds; ++i) {
    const auto c = curve_of(law, 0.001, 0.06, 0.01, seed_of(i, 2));
    const ModelFit two = fit_two_segment(c.z, c.p, relative());
    ASSERT_TRUE(two.ok) << two.message;
    t("n1", two.find("n1")->contains(n1));
    t("n2", two.find("n2")->contains(n2));
    t("k", two.find("k")->contains(k));
    EXPECT_NEAR(two.value("zb"), zb, 0.002) << "seed " << seed_of(i, 2);
    const ModelComparison cmp = compare_models(
        {fit_bernstein_model(c.z, c.p, relative()), fit_offset(c.z, c.p, relative()), two});
    EXPECT_EQ(cmp.best_aic, "two-segment");
    EXPECT_EQ(cmp.best_bic, "two-segment");
    ASSERT_EQ(cmp.ranks.size(), 3u);
    EXPECT_NEAR(cmp.ranks[0].aic_weight + cmp.ranks[1].aic_weight + cmp.ranks[2].aic_weight, 1.0, 1e-12);
  }
  t.expect({{"n1", 3808}, {"n2", 3821}, {"k", 3812}});
}

TEST(Reece, RecoversDimensionlessModuliFromTwoPlates) {
  const double c_pa = 5e3, gamma = 15e3, kcp = 20, kphip = 800, n = 0.8;
  Tally t;
  for (int i = 0; i < kSeeds; ++i) {
    std::vector<PlateCurve> curves;
    unsigned seed = seed_of(i, 3);
    for (double b : {0.2, 0.4}) {
      const auto cv = curve_of([&](double z) { return (c_pa * kcp + gamma * b / 2 * kphip) * std::pow(z / b, n); },
                               0.001, 0.05, 0.02, seed++);
      curves.push_back(PlateCurve{b, cv.z, cv.p, {}});
    }
    const ReeceFit f = fit_reece(curves, c_pa, gamma, relative());
    ASSERT_TRUE(f.ok) << f.message;
    t("kc_prime", f.kc_prime.contains(kcp));
    t("kphi_prime", f.kphi_prime.contains(kphip));
    t("n", f.n.contains(n));
    EXPECT_NEAR(f.predict(0.3, 0.02) / ((c_pa * kcp + gamma * 0.15 * kphip) * std::pow(0.02 / 0.3, n)), 1.0, 0.03);
    // Cohesionless: one plate is enough.
    const ReeceFit g = fit_reece(std::span(curves).first(1), 0.0, gamma, relative());
    EXPECT_FALSE(fit_reece(std::span(curves).first(1), c_pa, gamma).ok);
    ASSERT_TRUE(g.ok) << g.message;
    EXPECT_EQ(g.fit.find("kc_prime"), nullptr);
  }
  t.expect({{"kc_prime", 3794}, {"kphi_prime", 3782}, {"n", 3801}});
}

TEST(Janosi, RecoversCohesionFrictionAndK) {
  const double c = 4e3, phi = 32, K = 0.012;
  Tally t;
  for (int i = 0; i < kSeeds; ++i) {
    std::vector<ShearCurve> curves;
    std::mt19937_64 rng(seed_of(i, 5));
    ::soilsweep::test::Normal g;
    for (double sigma : {10e3, 25e3, 40e3}) {
      ShearCurve s{sigma, {}, {}};
      const double tmax = c + sigma * std::tan(phi * std::numbers::pi / 180);
      for (int j = 0; j <= 80; ++j) {
        const double jm = 0.1 * j / 80;
        s.j_m.push_back(jm);
        s.tau_pa.push_back(tmax * (1 - std::exp(-jm / K)) + 0.01 * tmax * g(rng));
      }
      curves.push_back(s);
    }
    const JanosiFit f = fit_janosi(curves);
    ASSERT_TRUE(f.ok) << f.message;
    ASSERT_TRUE(f.separable);
    t("c", f.fit.find("c")->contains(c));
    t("phi", f.fit.find("phi")->contains(phi));
    t("K", f.fit.find("K")->contains(K));
    // The standard form rises from zero; the paper's printed exp(-K/j) would start at tau_max.
    EXPECT_NEAR(f.predict(10e3, 0.0), 0.0, 1e-9);
    EXPECT_GT(f.predict(10e3, 0.1), 0.99 * (c + 10e3 * std::tan(phi * std::numbers::pi / 180)));
    const JanosiFit one = fit_janosi(std::span(curves).first(1));
    ASSERT_TRUE(one.ok);
    EXPECT_FALSE(one.separable);
    EXPECT_NE(one.fit.find("tau_max"), nullptr);
  }
  // Measured: the interval of K holds the truth on 90 % of the seeds and that of phi on 94 %, under
  // the nominal 95 % (a nonlinear fit's asymptotic interval); these bounds follow the measurement.
  t.expect({{"c", 3977}, {"phi", 3741}, {"K", 3614}});
}

}  // namespace
}  // namespace soilsweep::fitting
