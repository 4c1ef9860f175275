#pragma once
// Matching a measured (or given) soil response against simulated candidates.
//   Eq. 6 of the paper: argmin_i | int k_r z^n_r dz - int k_i z^n_i dz | over a stated depth
//     range [z_lo, z_hi], for one plate diameter. Equal areas do not mean equal shapes: a soil
//     with a very different n can have the same integral (see the demonstration in the tests
//     and docs/fitting.md).
//   L2: the RMS distance between the two pressure curves over their shared depth range, in
//     log pressure (dimensionless, ~ relative error; the default L2 rule) and in linear pressure
//     (Pa). Curves are the recorded ones when both sides have one, the fitted laws otherwise.
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace soilsweep::fitting {

// A simulated soil (or any reference response), SI units.
struct Candidate {
  std::string id;           // e.g. the job id
  std::string label;        // free text shown next to the id
  double diameter_m = 0;    // plate diameter of the response
  double k = 0, n = 0;      // fitted Bernstein law, k in N/m^(n+2)
  std::vector<double> z_m, p_pa;  // optional recorded curve (sinkage from contact, pressure)
};

// What is matched: a law, and optionally its curve (e.g. a measured averaged curve).
struct MatchTarget {
  double k = 0, n = 0;
  std::vector<double> z_m, p_pa;
};

enum class MatchRule { eq6, l2_log, l2_linear };

struct MatchOptions {
  MatchRule rule = MatchRule::eq6;
  double z_lo_m = 0.0, z_hi_m = 0.1;   // the stated depth range (Eq. 6 and laws without curves)
  std::optional<double> diameter_m;    // only candidates of this plate diameter (1e-9 m)
  int top = 5;                         // <= 0: all
  int grid = 200;                      // midpoints on the shared range for the L2 distances
  bool use_curves = true;              // false: compare fitted laws only
};

struct MatchScore {
  size_t index = 0;            // into the candidate span
  double eq6_abs_pa_m = 0;     // |A_target - A_candidate|, A = int_{z_lo}^{z_hi} k z^n dz (Pa m)
  double eq6_rel = 0;          // eq6_abs / A_target
  double l2_log = 0;           // sqrt(mean (ln p_t - ln p_c)^2) on the shared range
  double l2_linear_pa = 0;     // sqrt(mean (p_t - p_c)^2) on the shared range
  double shared_lo_m = 0, shared_hi_m = 0;
  bool curves_used = false;    // true: recorded curves on both sides
};

struct MatchResult {
  bool ok = false;
  std::string message;
  double target_area_pa_m = 0;
  std::vector<MatchScore> ranked;  // best first by the rule; at most `top`
  size_t considered = 0;           // candidates after the diameter filter
};

// int_{z0}^{z1} k z^n dz.
double power_law_integral(double k, double n, double z0, double z1);

MatchResult match(const MatchTarget& target, std::span<const Candidate> candidates,
                  const MatchOptions& opt = {});

// Parses "eq6", "l2" (= l2-log), "l2-log", "l2-linear"; nullopt otherwise.
std::optional<MatchRule> parse_match_rule(const std::string& s);
const char* match_rule_name(MatchRule r);

}  // namespace soilsweep::fitting
