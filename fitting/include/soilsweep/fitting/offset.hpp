#pragma once
// Offset power law p = k (z - z0)^n for z > z0 (0 below): for curves whose zero is uncertain
// (plate seating, a late or early first-contact sample). z0 > 0: the load picked up after the
// recorded zero.
#include <span>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/model_fit.hpp"

namespace soilsweep::fitting {

// model "offset": params "k" [N/m^(n+2)], "n" [1], "z0" [m]. Started from the Bernstein fit.
// z0 is kept below the shallowest point used (so every point is on the power-law branch).
ModelFit fit_offset(std::span<const double> z_m, std::span<const double> p_pa, const FitOptions& opt = {});

}  // namespace soilsweep::fitting
