// The trend statistics and claim rules of fitting/trends.hpp and fitting/paper_claims.hpp on small
// planted grids whose answers are known by construction.
#include <gtest/gtest.h>

#include <cmath>

#include "soilsweep/fitting/paper_claims.hpp"
#include "soilsweep/fitting/trends.hpp"

namespace soilsweep::fitting {
namespace {

// A 3 x 3 x 3 x 2 grid; ln p(z_ref) = a . indices and porosity = b . indices (bed axes only).
std::vector<GridSoil> grid(double a_sf, double a_f0, double a_pc, double a_small, double b_sf, double b_pc) {
  std::vector<GridSoil> out;
  const double sf[] = {0.2, 0.5, 0.8}, f0[] = {0, -30, -60}, pc[] = {0, 0.1, 0.2}, d[] = {0.2, 0.4};
  const double z_ref = 0.05, n = 0.7;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l)
        for (int m = 0; m < 2; ++m) {
          GridSoil s;
          s.at = {sf[i], f0[j], pc[l], d[m]};
          const double S = std::log(1e5) + a_sf * i + a_f0 * j + a_pc * l + (m == 0 ? a_small : 0.0);
          s.n = n;
          s.k_si = std::exp(S - n * std::log(z_ref));
          s.porosity = 0.4 + b_sf * i + b_pc * l;
          s.r2 = 0.99;
          s.fit_z_max_m = 0.1;
          out.push_back(s);
        }
  return out;
}

TEST(Trends, AdjacentStepsRecoverThePlantedSlope) {
  const auto g = grid(0.05, 0.3, -0.2, 0.1, 0.01, -0.02);
  const auto s = adjacent_steps(g, GridAxis::pull_off, Quantity::ln_p_ref, 0.05);
  // 2 steps x (3 sf x 3 pc x 2 d) pairs, every one +0.3.
  EXPECT_EQ(s.pairs, 36);
  EXPECT_NEAR(s.mean, 0.3, 1e-12);
  EXPECT_NEAR(s.sd, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.consistency(+1), 1.0);
  const auto p = adjacent_steps(g, GridAxis::precompression, Quantity::ln_p_ref, 0.05);
  EXPECT_NEAR(p.mean, -0.2, 1e-12);
  EXPECT_DOUBLE_EQ(p.consistency(-1), 1.0);
  // Plate: small minus large.
  const auto d = level_change(g, GridAxis::diameter, 0.4, 0.2, Quantity::ln_p_ref, 0.05);
  EXPECT_EQ(d.pairs, 27);
  EXPECT_NEAR(d.mean, 0.1, 1e-12);
  EXPECT_NEAR(main_effect_range(g, GridAxis::friction, Quantity::ln_p_ref, 0.05), 0.1, 1e-12);
  EXPECT_NEAR(main_effect_range(g, GridAxis::pull_off, Quantity::ln_p_ref, 0.05), 0.6, 1e-12);
}

TEST(Trends, LevelsRunByMagnitudeAndBedsCollapseThePlate) {
  const auto g = grid(0, 0, 0, 0, 0.01, -0.02);
  const auto lv = axis_levels(g, GridAxis::pull_off);
  ASSERT_EQ(lv.size(), 3u);
  EXPECT_EQ(lv[0], 0);
  EXPECT_EQ(lv[1], -30);
  EXPECT_EQ(lv[2], -60);
  const auto beds = beds_of(g);
  EXPECT_EQ(beds.size(), 27u);
  const auto s = adjacent_steps(beds, GridAxis::friction, Quantity::porosity, 0);
  EXPECT_EQ(s.pairs, 18);  // 2 steps x 9 beds, not doubled by the two plates
  EXPECT_NEAR(s.mean, 0.01, 1e-12);
}

TEST(Trends, ReplicatesAverageInLogK) {
  GridSoil a, b;
  a.at = b.at = {0.2, 0, 0.1, 0.4};
  a.k_si = 1e6, b.k_si = 4e6;
  a.n = 0.6, b.n = 0.8;
  a.porosity = 0.3, b.porosity = 0.4;
  a.fit_z_max_m = 0.2, b.fit_z_max_m = 0.1;
  const std::vector<GridSoil> v{a, b};
  const auto r = average_replicates(v, {{0, 1}});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].replicates, 2);
  EXPECT_NEAR(r[0].k_si, 2e6, 1e-6);
  EXPECT_NEAR(r[0].n, 0.7, 1e-12);
  EXPECT_NEAR(r[0].porosity, 0.35, 1e-12);
  EXPECT_DOUBLE_EQ(r[0].fit_z_max_m, 0.1);
}

const Claim& claim(const std::vector<Claim>& v, const std::string& id) {
  for (const auto& c : v)
    if (c.id == id) return c;
  throw std::runtime_error("no claim " + id);
}

TEST(PaperClaims, VerdictsFollowThePlantedSigns) {
  const auto agree = trend_claims(grid(0.02, 0.3, 0.2, 0.1, 0.01, -0.02), 0.05);
  for (const char* id : {"trend.precompression_stiffens", "trend.pull_off_stiffens", "trend.friction_matters_less",
                         "trend.precompression_lowers_porosity", "trend.friction_raises_porosity"})
    EXPECT_EQ(claim(agree, id).verdict, Verdict::agrees) << id << ": " << claim(agree, id).found;
  // The plate term is the same at f0 = 0: the exception does not hold.
  EXPECT_EQ(claim(agree, "trend.small_plate_stiffer").verdict, Verdict::agrees);
  EXPECT_EQ(claim(agree, "trend.plate_exception_at_zero_pull_off").verdict, Verdict::differs);
  const auto reversed = trend_claims(grid(0.5, -0.3, -0.2, -0.1, -0.01, 0.02), 0.05);
  for (const char* id : {"trend.precompression_stiffens", "trend.pull_off_stiffens", "trend.friction_matters_less",
                         "trend.precompression_lowers_porosity", "trend.friction_raises_porosity",
                         "trend.small_plate_stiffer"})
    EXPECT_EQ(claim(reversed, id).verdict, Verdict::differs) << id << ": " << claim(reversed, id).found;
  // No pull-off effect on porosity at all: no step, so the step claim differs.
  EXPECT_EQ(claim(reversed, "trend.pull_off_porosity_step").verdict, Verdict::differs);
}

TEST(PaperClaims, OnePlateOrNoZeroPullOffIsNotTestable) {
  std::vector<GridSoil> g;
  for (const auto& s : grid(0.02, 0.3, 0.2, 0.1, 0.01, -0.02))
    if (s.value(GridAxis::diameter) == 0.4 && s.value(GridAxis::pull_off) != 0) g.push_back(s);
  const auto c = trend_claims(g, 0.05);
  EXPECT_EQ(claim(c, "trend.small_plate_stiffer").verdict, Verdict::untestable);
  EXPECT_EQ(claim(c, "trend.plate_exception_at_zero_pull_off").verdict, Verdict::untestable);
  EXPECT_EQ(claim(c, "trend.pull_off_porosity_step").verdict, Verdict::untestable);
  EXPECT_EQ(claim(c, "trend.pull_off_stiffens").verdict, Verdict::agrees);  // -30 -> -60 N still steps
  EXPECT_EQ(claim(field_match_claims(g, std::nullopt), "match.eq6_selects_table4").verdict, Verdict::untestable);
}

TEST(PaperClaims, RangesAndTheNearestGridPoint) {
  auto g = grid(0, 0, 0, 0, 0.01, -0.02);
  g[5].n = 1.2;
  const auto r = range_claims(g);
  EXPECT_EQ(claim(r, "range.n_above_one").verdict, Verdict::agrees);  // 1 of 54
  EXPECT_NE(claim(r, "range.n").found.find("n from 0.700 to 1.200"), std::string::npos) << claim(r, "range.n").found;
  EXPECT_NE(claim(r, "range.porosity").found.find("porosity from 0.360 to 0.420"), std::string::npos);
  const auto s = soil_nearest(g, 0.6, -60, 0.15, 0.4);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->value(GridAxis::friction), 0.5);  // 0.5 is nearer to 0.6 than 0.8
  EXPECT_EQ(s->value(GridAxis::pull_off), -60);
  EXPECT_EQ(s->value(GridAxis::diameter), 0.4);
}

}  // namespace
}  // namespace soilsweep::fitting
