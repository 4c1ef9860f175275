#pragma once
// Trend statistics over the paper's four-axis soil grid (static friction x constant pull-off force x
// pre-compression height x plate diameter, paper section 5), the way the paper states its trends
// (section 6): the change of a quantity from one level of an axis to the next with the other three
// axis values held, the main-effect range of an axis, and the comparison of two plate sizes.
// Pure numerics on plain values (no database); SI units (k in N/m^(n+2)).
#include <array>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace soilsweep::fitting {

enum class GridAxis { friction = 0, pull_off = 1, precompression = 2, diameter = 3 };
inline constexpr std::size_t kGridAxes = 4;
const char* grid_axis_name(GridAxis a);  // "static friction", "pull-off force", ...
const char* grid_axis_unit(GridAxis a);  // "", "N", "m", "m"

// One simulated soil of the grid (replicate seeds of one grid point averaged by the caller).
struct GridSoil {
  std::array<double, kGridAxes> at{};  // friction, pull-off force (N, <= 0), pre-compression (m), diameter (m)
  double k_si = 0, n = 0;              // fitted Bernstein law
  double porosity = 0;
  double r2 = 0;
  double fit_z_max_m = 0;              // deepest sinkage the fit used
  int replicates = 1;
  long job_id = 0;                     // of the (first) stored result, for figures and tables
  double value(GridAxis a) const { return at[static_cast<std::size_t>(a)]; }
};

// Replicates become one soil: per group of indices into `soils` (which soils are one is the
// caller's rule: analysis::replicate_groups of their specs without the seed), mean ln k, n, porosity
// and R^2, the shallowest fit depth, the count in `replicates`, the group's first job id.
std::vector<GridSoil> average_replicates(std::span<const GridSoil> soils,
                                         const std::vector<std::vector<std::size_t>>& groups);

// What a trend is measured on.
enum class Quantity {
  ln_k,      // ln(k / (N/m^(n+2)))
  n,         // the exponent
  porosity,  // at first plate contact
  ln_p_ref,  // ln of the fitted pressure at the reference sinkage: ln k + n ln z_ref (stiffness)
};
const char* quantity_name(Quantity q);
double quantity_of(const GridSoil& s, Quantity q, double z_ref_m);

// Distinct values of an axis in the paper's "increasing" order: by magnitude (friction 0.2 -> 0.8,
// pull-off 0 -> -60 N, pre-compression 0 -> 0.2 m, diameter 0.2 -> 0.4 m).
std::vector<double> axis_levels(std::span<const GridSoil> soils, GridAxis a);

// Paired changes of a quantity between two levels of one axis.
struct StepStats {
  int pairs = 0;
  double mean = 0, sd = 0;  // of the changes (to - from); sd over pairs (0 for one pair)
  int positive = 0, negative = 0;
  double min = 0, max = 0;
  // Fraction of the pairs whose change has the sign of `sign` (+1 or -1); 0 when there are none.
  double consistency(int sign) const;
  double standard_error() const;  // sd / sqrt(pairs) (pairs share soils: indicative only)
};

using SoilFilter = std::function<bool(const GridSoil&)>;

// Changes q(to) - q(from) over every pair of soils at levels `from` and `to` of `axis` whose other
// three axis values are equal (relative 1e-9). `keep`, when given, must hold for both soils.
StepStats level_change(std::span<const GridSoil> soils, GridAxis axis, double from, double to, Quantity q,
                       double z_ref_m, const SoilFilter& keep = {});

// All changes between adjacent levels (in axis_levels order), pooled: "per axis step".
StepStats adjacent_steps(std::span<const GridSoil> soils, GridAxis axis, Quantity q, double z_ref_m,
                         const SoilFilter& keep = {});

// Mean of q at each level of the axis over all other grid points (marginal means), level order.
struct LevelMean {
  double level = 0, mean = 0;
  int soils = 0;
};
std::vector<LevelMean> marginal_means(std::span<const GridSoil> soils, GridAxis axis, Quantity q, double z_ref_m);
// Largest minus smallest marginal mean: the size of the axis's main effect.
double main_effect_range(std::span<const GridSoil> soils, GridAxis axis, Quantity q, double z_ref_m);

// One soil per bed: soils that differ only in plate diameter share their bed; their porosities are
// averaged and the diameter set to 0 (porosity trends are over beds, not plates).
std::vector<GridSoil> beds_of(std::span<const GridSoil> soils);

// Range of a quantity over the soils (min, max), finite values only. For Quantity::ln_k the range
// is of k itself (N/m^(n+2)), not of its logarithm.
struct Range {
  double min = 0, max = 0;
  int count = 0;
};
Range range_of(std::span<const GridSoil> soils, Quantity q, double z_ref_m);

}  // namespace soilsweep::fitting
