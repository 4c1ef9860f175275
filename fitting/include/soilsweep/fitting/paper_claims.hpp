#pragma once
// The paper's stated results (shared/seed/bevameter-dem-paper.txt, section 6, Figure 14, Table 4) and
// the rules that decide, from a simulated soil grid, whether soilsweep agrees with each of them.
// Every verdict is computed from the numbers; the rule is returned with it so a reader can check it.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/trends.hpp"

namespace soilsweep::fitting {

// What the paper prints (SI units).
namespace paper {
inline constexpr double kPorosityMin = 0.24, kPorosityMax = 0.50;  // "Porosity values varied from 0.50 to 0.24"
inline constexpr double kKMinSi = 400e3, kKMaxSi = 3400e3;        // "~400 kN/m^(n+2) to ~3400 kN/m^(n+2)"
inline constexpr double kNMin = 0.45, kNMax = 1.05;               // "n varied from 0.45 to 1.05"
inline constexpr int kSoilsAboveOne = 2, kSoils = 288;            // "Two soil models ... n > 1"
inline constexpr double kFieldKSi = 1986e3, kFieldN = 0.69;       // Figure 14: Variable hill climb, dry
inline constexpr double kTable4Friction = 0.6, kTable4PullOffN = -60, kTable4PrecompressionM = 0.150;
inline constexpr double kTable4Porosity = 0.40, kTable4KSi = 1884e3, kTable4N = 0.67;
inline constexpr double kMatchDiameterM = 0.4;                    // "bevameter diameter 0.4m were used"
inline constexpr double kFigurePrecompressionM[2] = {0.100, 0.200};  // Figures 10-13
inline constexpr double kSmallPlateM = 0.2, kLargePlateM = 0.4;
inline constexpr double kPlateauPullOffN = -20.0;  // "stabilizes for f0 < -20.0 N"
// The grid of section 5 (sweeps/paper-coarse.textproto): static friction x pull-off force x
// pre-compression (0 included) x plate diameter.
inline constexpr int kFrictionLevels = 4, kPullOffLevels = 4, kPrecompressionLevels = 9, kPlateLevels = 2;
static_assert(kFrictionLevels * kPullOffLevels * kPrecompressionLevels * kPlateLevels == kSoils);
}  // namespace paper

// Verdict rules. A directional trend agrees when the mean step has the stated sign AND at least
// kSignConsistency of the paired steps share it (the paper says its trends hold "consistently").
inline constexpr double kSignConsistency = 2.0 / 3.0;
// A range end agrees within these (the paper prints two figures and "~" for k).
inline constexpr double kPorosityEndTolerance = 0.05;
inline constexpr double kKEndFactor = 1.5;
inline constexpr double kNEndTolerance = 0.10;
// "Two soil models [of 288] displayed responses with n > 1": agrees when at most this fraction does.
inline constexpr double kAboveOneFraction = 0.05;
// "match closely the Bernstein form": agrees when this fraction of the fits has R^2 >= kGoodR2.
inline constexpr double kGoodR2 = 0.95, kGoodR2Fraction = 0.90;
// The pull-off porosity step "stabilises": every later step (both levels <= -20 N) is at most this
// fraction of the step from f0 = 0 to the first non-zero level.
inline constexpr double kPlateauRatio = 0.5;

enum class Verdict { agrees, differs, untestable };
const char* verdict_name(Verdict v);  // "agrees", "differs", "not testable"

// Which group of likely reasons applies when a claim differs.
enum class ClaimKind { range, fit_quality, stiffness_trend, porosity_trend, plate_size, field_match };

struct Claim {
  std::string id;     // stable identifier, e.g. "trend.precompression_stiffens"
  ClaimKind kind = ClaimKind::range;
  std::string paper;  // the claim as the paper states it
  std::string found;  // the numbers found in the grid
  std::string rule;   // the statistic and the rule of the verdict
  Verdict verdict = Verdict::untestable;
};

// Ranges (porosity, k, n, n > 1) and fit quality over all results (replicates separate).
std::vector<Claim> range_claims(std::span<const GridSoil> results);

// The trends of section 6 over the grid (replicates averaged); stiffness is ln p(z_ref).
std::vector<Claim> trend_claims(std::span<const GridSoil> soils, double z_ref_m);

// The level of an axis nearest to `value` (NaN when the grid is empty).
double nearest_level(std::span<const GridSoil> soils, GridAxis a, double value);
// The soil at the grid point nearest to the given values, one nearest level per axis.
std::optional<GridSoil> soil_nearest(std::span<const GridSoil> soils, double friction, double pull_off_n,
                                     double precompression_m, double diameter_m);

// Figure 14 / Table 4: `selected` is the soil Eq. 6 picked among the soils at the diameter nearest
// 0.4 m. Returns two claims: the selection is Table 4's grid point, and the soil at Table 4's grid
// point has Table 4's k, n and porosity.
std::vector<Claim> field_match_claims(std::span<const GridSoil> soils, const std::optional<GridSoil>& selected);

}  // namespace soilsweep::fitting
