// Measured-curve fits on synthetic field files with known parameters (issue 19): the contact
// point from the data and trials combined over trials fit without bias, and the 95% intervals
// of n cover the truth (a 20-draw version of bench/fit_coverage.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "../common/binomial.hpp"
#include "../common/draws.hpp"
#include "field_synth.hpp"
#include "soilsweep/fitting/measured_csv.hpp"
#include "soilsweep/fitting/preprocess.hpp"
#include "soilsweep/fitting/trials.hpp"

namespace soilsweep::fitting {
namespace {

std::vector<PlateData> plates_of(const test::FieldDraw& d, ZeroRule zero = ZeroRule::estimate) {
  std::istringstream in(d.csv);
  PreprocessOptions pre;
  pre.zero = zero;
  return prepare_plates(parse_measured_csv(in, "synthetic.csv"), pre);
}

// Draw of soil s (0-31) with a given start and unit kind (the generator's cycle).
test::FieldDraw draw(const std::vector<test::Soil>& soils, unsigned s, test::Start start, bool newton_metre) {
  const unsigned i = s + static_cast<unsigned>(soils.size()) * (static_cast<unsigned>(start) + 3u * newton_metre);
  test::FieldDraw d = test::field_draw(soils, i);
  EXPECT_EQ(d.start, start);
  EXPECT_EQ(d.newton_metre, newton_metre);
  return d;
}

TEST(FieldCurves, EachKindFittedWithoutBias) {
  const auto soils = test::load_soils();
  for (int kind = 0; kind < 6; ++kind) {
    const auto start = static_cast<test::Start>(kind % 3);
    const bool nm = kind >= 3;
    double bias = 0, bias_paper = 0;
    int m = 0;
    for (unsigned s = 0; s < 16; ++s) {  // n 0.11-1.1, the common soils
      const test::FieldDraw d = draw(soils, s, start, nm);
      const auto plates = plates_of(d);
      const auto paper = plates_of(d, ZeroRule::paper);
      for (size_t p = 0; p < plates.size(); ++p) {
        const CombinedFit c = combine_trials(plates[p].trials);
        ASSERT_TRUE(c.ok) << c.message;
        bias += c.n.value - d.n;
        PooledCurve pool = paper[p].pooled;
        FitOptions o;
        o.clusters = pool.trial;
        bias_paper += fit_bernstein(pool.z_m, pool.p_pa, o).n - d.n;
        ++m;
      }
    }
    bias /= m;
    bias_paper /= m;
    std::printf("start %d, %s: mean n error %+.4f (paper zero and pooled points: %+.4f) over %d plates\n", kind % 3,
                nm ? "N/m" : "kPa/mm", bias, bias_paper, m);
    EXPECT_LT(std::abs(bias), 0.01) << "kind " << kind;
    // The rules replaced: the paper's zero on field sampling with pooled trials is biased low.
    EXPECT_LT(bias_paper, -0.03) << "kind " << kind;
  }
}

// A count over `runs` fresh draws against a rate measured as k of n on other draws: at least what
// the rate's one-sided 95% lower bound allows but with probability 1e-3 (tests/common/binomial.hpp).
int at_least(int runs, int k, int n) { return soilsweep::test::min_successes(runs, soilsweep::test::rate_lower_bound(k, n)); }

// One 0.2 m plate of 8 trials, p = 500 kPa/m^0.72 z^0.72, samples every 2 mm from 8.3 mm before
// contact (each trial offset by 0.25 mm), 3% noise; generator seed `seed`.
std::string free_travel_file(unsigned seed) {
  std::string csv = "trial,plate_diameter_m,sinkage_mm,pressure_kPa\n";
  std::mt19937_64 rng(seed);
  soilsweep::test::Normal N;
  char line[96];
  for (int t = 0; t < 8; ++t)
    for (int j = 0; j < 30; ++j) {
      const double x = 2e-3 * j + 0.25e-3 * t, z = x - 8.3e-3;
      const double p = z > 0 ? 500e3 * std::pow(z, 0.72) * (1 + 0.03 * N(rng)) : 0.0;
      std::snprintf(line, sizeof line, "T%d,0.2,%.4f,%.5f\n", t, x * 1e3, p * 1e-3);
      csv += line;
    }
  return csv;
}

TEST(FieldCurves, ContactOfEightMillimetresFreeTravelIsFound) {
  // On every file the contact lies between the last unloaded sample and the first loaded one
  // (held on all 32000 trials of the 4000 measured files). How close the estimate comes is a matter
  // of the noise, so it is counted over kFiles files (seeds 7 + i) against the rates measured on
  // 4000 other files (seeds 1000000 + i): a trial within 0.75 mm (a third of the spacing; the
  // paper's rule is off by up to 2 mm) 31896 of 32000 trials; the trials' mean within 0.25 mm
  // 3995 of 4000 files; combined n within 0.02 of the truth 3986 of 4000, its interval holding the
  // truth 3814 of 4000.
  constexpr int kFiles = 20;
  int trials = 0, within = 0, mean_within = 0, n_within = 0, n_covered = 0;
  for (int i = 0; i < kFiles; ++i) {
    std::istringstream in(free_travel_file(7u + static_cast<unsigned>(i)));
    const auto plates = prepare_plates(parse_measured_csv(in, "travel.csv"));
    ASSERT_EQ(plates.size(), 1u);
    ASSERT_EQ(plates[0].trials.size(), 8u);
    double mean = 0;
    for (const auto& tr : plates[0].trials) {
      EXPECT_EQ(tr.contact.how, "bracket");
      EXPECT_LE(tr.contact.bracket_lo_m, 8.3e-3);
      EXPECT_GE(tr.contact.bracket_hi_m, 8.3e-3);
      ++trials;
      within += std::abs(tr.contact.z0_m - 8.3e-3) <= 0.75e-3;
      mean += tr.contact.z0_m / static_cast<double>(plates[0].trials.size());
    }
    mean_within += std::abs(mean - 8.3e-3) <= 0.25e-3;
    const CombinedFit c = combine_trials(plates[0].trials);
    ASSERT_TRUE(c.ok) << c.message;
    EXPECT_EQ(c.intervals, "t over trials");
    n_within += std::abs(c.n.value - 0.72) <= 0.02;
    n_covered += c.n.contains(0.72);
  }
  std::printf("free travel: trial contact within 0.75 mm %d/%d, mean within 0.25 mm %d/%d, n within 0.02 %d/%d, "
              "n interval holds 0.72 %d/%d\n", within, trials, mean_within, kFiles, n_within, kFiles, n_covered, kFiles);
  EXPECT_GE(within, at_least(trials, 31896, 32000));
  EXPECT_GE(mean_within, at_least(kFiles, 3995, 4000));
  EXPECT_GE(n_within, at_least(kFiles, 3986, 4000));
  EXPECT_GE(n_covered, at_least(kFiles, 3814, 4000));
}

// The CI version of the coverage study: 20 draws spread over soils, starts and units (draw 11 j,
// j < 20); for each law, the count of draws whose 95% interval of n holds the truth is held to the
// coverage measured on 960 other draws (1000-1959, the same fits): Bernstein (one plate per draw)
// 2705 of 2880 plate fits (93.9 %), Bekker 896 of 960 (93.3 %), so at least 14 of 20 each. (The
// earlier bound, 17 of 20, fails 3-4 % of fresh sets of draws at those rates.)
TEST(FieldCurves, NIntervalCoverageOf20Draws) {
  const auto soils = test::load_soils();
  int bern = 0, bek = 0;
  for (unsigned j = 0; j < 20; ++j) {
    const test::FieldDraw d = test::field_draw(soils, 11 * j);
    const auto plates = plates_of(d);
    std::vector<CombinedFit> comb;
    for (const auto& p : plates) comb.push_back(combine_trials(p.trials));
    bern += comb[j % 3].n.contains(d.n);
    const BekkerFit b = combine_bekker(comb);
    ASSERT_TRUE(b.ok) << b.message;
    bek += b.n.contains(d.n);
  }
  std::printf("n covered: Bernstein %d/20 (at least %d), Bekker %d/20 (at least %d)\n", bern, at_least(20, 2705, 2880),
              bek, at_least(20, 896, 960));
  EXPECT_GE(bern, at_least(20, 2705, 2880));
  EXPECT_GE(bek, at_least(20, 896, 960));
}

TEST(FieldCurves, Lhs1CombinedNLiesWithinItsTrialsOwnFits) {
  const auto plates = prepare_plates(
      read_measured_csv(std::string(SOILSWEEP_SHARED_DIR) + "/data/bevameter-frankiezoo/lhs1.csv"));
  ASSERT_EQ(plates.size(), 2u);
  for (const auto& p : plates) {
    const CombinedFit c = combine_trials(p.trials);
    ASSERT_TRUE(c.ok) << c.message;
    EXPECT_GE(c.trials, 14);
    EXPECT_GE(c.n.value, c.n_min);
    EXPECT_LE(c.n.value, c.n_max);
    FitOptions o;
    o.clusters = p.pooled.trial;
    const PowerFit pooled = fit_bernstein(p.pooled.z_m, p.pooled.p_pa, o);
    std::printf("LHS-1 %.3f m: combined n %.3f [%.3f, %.3f], trials %.3f-%.3f (sd %.3f), k sd %.0f%%; pooled n %.3f\n",
                p.diameter_m, c.n.value, c.n.lo, c.n.hi, c.n_min, c.n_max, c.n_sd, 100 * c.ln_k_sd, pooled.n);
    EXPECT_GT(c.n_sd, 0.1);  // the trials scatter: what an engineer needs to know
    EXPECT_LT(pooled.n, c.n.value);
  }
}

}  // namespace
}  // namespace soilsweep::fitting
