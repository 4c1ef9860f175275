// Matching: the paper's Figure 14 pair by Eq. 6, and a case where Eq. 6 picks a wrong shape.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "soilsweep/fitting/match.hpp"
#include "support.hpp"

namespace soilsweep::fitting {
namespace {

// A database of published responses at a 0.4 m plate (b = 0.2 m): every soil of soils.csv as
// k = kc/b + kphi, the paper's Table 2 soils, the paper's range corners and its Figure 14
// simulated soil (1884 kN/m^(n+2), n = 0.67).
std::vector<Candidate> published_database() {
  std::vector<Candidate> db;
  for (const auto& s : test::load_soils())
    db.push_back(Candidate{s.name, "soils.csv", 0.4, s.kc / 0.2 + s.kphi, s.n, {}, {}});
  std::ifstream in(std::string(SOILSWEEP_SHARED_DIR) + "/data/paper-cdt.csv");
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    const auto f = test::split_csv(line);
    const std::string kind = f.at(0), name = f.at(1);
    const double n = std::stod(f.at(2));
    if (kind == "table2")
      db.push_back(Candidate{name, kind, 0.4, (std::stod(f.at(3)) / 0.2 + std::stod(f.at(4))) * 1e3, n, {}, {}});
    else if (kind == "ranges" || (kind == "figure14" && name.find("simulated") != std::string::npos))
      db.push_back(Candidate{name, kind, 0.4, std::stod(f.at(5)) * 1e3, n, {}, {}});
  }
  // The same soils at another plate size must be ignored for a 0.4 m query.
  db.push_back(Candidate{"other plate", "", 0.2, 1986e3, 0.69, {}, {}});
  return db;
}

TEST(Match, Eq6PicksTheFigure14Pair) {
  const auto db = published_database();
  ASSERT_GT(db.size(), 35u);
  MatchOptions o;
  o.rule = MatchRule::eq6;
  o.diameter_m = 0.4;
  o.z_lo_m = 0;
  o.z_hi_m = 0.1;
  const MatchResult r = match(MatchTarget{1986e3, 0.69, {}, {}}, db, o);
  ASSERT_TRUE(r.ok) << r.message;
  // Candidates of other plates and with k <= 0 (the Table 2 fine-grain pits give negative
  // kc/b + kphi at b = 0.2 m) are not considered.
  size_t usable = 0;
  for (const auto& c : db) usable += (c.diameter_m == 0.4 && c.k > 0);
  EXPECT_EQ(r.considered, usable);
  EXPECT_EQ(usable, db.size() - 3);
  ASSERT_FALSE(r.ranked.empty());
  const Candidate& best = db[r.ranked[0].index];
  EXPECT_EQ(best.k, 1884e3);
  EXPECT_EQ(best.n, 0.67);
  EXPECT_LT(r.ranked[0].eq6_rel, 0.01);
  // The L2 rule agrees on this pair.
  o.rule = MatchRule::l2_log;
  EXPECT_EQ(db[match(MatchTarget{1986e3, 0.69, {}, {}}, db, o).ranked[0].index].k, 1884e3);
}

TEST(Match, Eq6PicksAWronglyShapedCurveWhereL2DoesNot) {
  // Target: the Figure 14 field response. Candidate A has the same integral over 0-0.1 m but
  // n = 0.30 (a curve that rises fast then flattens); candidate B is the paper's simulated soil.
  const double zhi = 0.1, nt = 0.69, kt = 1986e3;
  const double area = power_law_integral(kt, nt, 0, zhi);
  const double na = 0.30, ka = area * (na + 1) / std::pow(zhi, na + 1);
  const std::vector<Candidate> db{Candidate{"A", "equal area, n=0.30", 0.4, ka, na, {}, {}},
                                  Candidate{"B", "Figure 14 simulated", 0.4, 1884e3, 0.67, {}, {}}};
  MatchOptions o;
  o.z_hi_m = zhi;
  o.rule = MatchRule::eq6;
  const MatchResult e6 = match(MatchTarget{kt, nt, {}, {}}, db, o);
  ASSERT_TRUE(e6.ok);
  EXPECT_EQ(db[e6.ranked[0].index].id, "A");
  EXPECT_LT(e6.ranked[0].eq6_rel, 1e-12);
  o.rule = MatchRule::l2_log;
  const MatchResult l2 = match(MatchTarget{kt, nt, {}, {}}, db, o);
  EXPECT_EQ(db[l2.ranked[0].index].id, "B");
  o.rule = MatchRule::l2_linear;
  const MatchResult lin = match(MatchTarget{kt, nt, {}, {}}, db, o);
  EXPECT_EQ(db[lin.ranked[0].index].id, "B");
  // Both scores are reported whatever the rule: A is far in shape.
  const MatchScore& a = lin.ranked[1];
  EXPECT_GT(a.l2_log, 5 * lin.ranked[0].l2_log);
  EXPECT_GT(a.l2_linear_pa, 5 * lin.ranked[0].l2_linear_pa);
}

TEST(Match, RecordedCurvesAreComparedOverTheSharedRange) {
  const auto t = test::power_curve(2e6, 0.8, 0.2, 0.0, 0, test::Noise::relative, 50, 0.03);
  const auto c = test::power_curve(2e6, 0.8, 0.2, 0.0, 0, test::Noise::relative, 80, 0.05);
  const std::vector<Candidate> db{Candidate{"same", "", 0.2, 2.1e6, 0.8, c.z, c.p}};
  MatchOptions o;
  o.rule = MatchRule::l2_log;
  const MatchResult r = match(MatchTarget{2e6, 0.8, t.z, t.p}, db, o);
  ASSERT_EQ(r.ranked.size(), 1u);
  EXPECT_TRUE(r.ranked[0].curves_used);
  EXPECT_NEAR(r.ranked[0].shared_hi_m, 0.03, 1e-12);
  EXPECT_LT(r.ranked[0].l2_log, 2e-3);  // same law, only interpolation error
  EXPECT_GT(r.ranked[0].eq6_rel, 0.04);  // but its fitted k differs by 5%
  EXPECT_EQ(parse_match_rule("l2"), MatchRule::l2_log);
  EXPECT_FALSE(parse_match_rule("L2x").has_value());
}

}  // namespace
}  // namespace soilsweep::fitting
