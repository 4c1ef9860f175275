#pragma once
// Bekker p = (kc/b + kphi) z^n (paper Eq. 2), fitted jointly over curves of two or more
// plate sizes with one shared n. b is the plate RADIUS (Bekker-Wong convention for circular
// plates, as in shared/data/soils.csv). SI units: kc in N/m^(n+1), kphi in N/m^(n+2).
#include <span>
#include <string>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/model_fit.hpp"
#include "soilsweep/fitting/plate_curve.hpp"

namespace soilsweep::fitting {

struct BekkerFit {
  bool ok = false;         // false: fewer than two plate sizes or the fit failed; see message
  std::string message;
  ModelFit fit;            // model "bekker", params "kc", "kphi", "n"; predict() unused
  Param kc, kphi, n;       // copies of fit.params, for convenience
  // Condition number of the plate system k_i = kc/b_i + kphi, i.e. of the matrix with rows
  // [1/b_i, 1] (b in m): how close the plates are to each other. In the hundreds for 0.040 vs
  // 0.045 m plates. fit.condition_number is the unit-free one of the scaled Jacobian.
  double condition_number = 0;
  // The decomposition is called ill-posed (numbers not meaningful as soil properties) when kc
  // or kphi is negative, or the 95% interval of kc or kphi straddles zero; `reason` lists every
  // criterion met, or says why it is well-posed.
  bool ill_posed = false;
  std::string reason;
  std::vector<double> plate_radii_m;  // b of each plate used
  // Pressure predicted for a plate of diameter d (m) at sinkage z (m), in Pa.
  double predict(double diameter_m, double z_m) const;
};

// Curves of the same diameter are pooled. Options: depth window, robust weights (FitOptions).
BekkerFit fit_bekker(std::span<const PlateCurve> curves, const FitOptions& opt = {});

// Sets ill_posed and reason from kc, kphi, their intervals, plate_radii_m and condition_number.
void set_bekker_verdict(BekkerFit& f);

// Condition number (2-norm) of the plate system with rows [1/b_i, 1] for radii b_i (m).
double plate_system_condition_number(std::span<const double> radii_m);

}  // namespace soilsweep::fitting
