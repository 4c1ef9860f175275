#pragma once
// Two-segment power law with a breakpoint depth zb, continuous at zb:
//   p = k z^n1 for z <= zb,  p = k zb^n1 (z/zb)^n2 for z > zb,
// for curves that stiffen (n2 > n1) or soften (n2 < n1) at depth (layered bed, a knee).
#include <span>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/model_fit.hpp"

namespace soilsweep::fitting {

struct TwoSegmentOptions {
  int min_points_per_segment = 4;
  int breakpoint_candidates = 25;  // profile grid over the depth quantiles before the final fit
};

// model "two-segment": params "k" [N/m^(n1+2)], "n1", "n2", "zb" [m]. zb is located by
// profiling the 3-parameter fit over a grid of candidate depths, then all four are refined
// together; zb's interval is approximate (the model is not smooth in zb).
ModelFit fit_two_segment(std::span<const double> z_m, std::span<const double> p_pa,
                         const FitOptions& opt = {}, const TwoSegmentOptions& seg = {});

}  // namespace soilsweep::fitting
