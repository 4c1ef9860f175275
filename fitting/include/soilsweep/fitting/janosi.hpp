#pragma once
// Janosi-Hanamoto shear law tau = (c + sigma tan(phi)) (1 - e^(-j/K)) (paper Eq. 4).
// NOTE: the paper prints e^(-K/j), a typo: that form gives tau = tau_max as j -> 0 and tau -> 0
// as j grows, the opposite of a shear curve. This is the standard form (Janosi & Hanamoto 1961).
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/model_fit.hpp"

namespace soilsweep::fitting {

// One shear test at a constant normal stress.
struct ShearCurve {
  double sigma_pa = 0;          // normal stress
  std::vector<double> j_m;      // shear displacement
  std::vector<double> tau_pa;   // shear stress
};

struct JanosiFit {
  bool ok = false;
  std::string message;
  // model "janosi"; params "c" [Pa], "phi" [deg], "K" [m] with >= 2 distinct normal stresses,
  // else "tau_max" [Pa] and "K" [m] (c and phi are not separable from one normal stress).
  ModelFit fit;
  bool separable = false;
  double predict(double sigma_pa, double j_m) const;
};

JanosiFit fit_janosi(std::span<const ShearCurve> curves, double confidence = 0.95);

}  // namespace soilsweep::fitting
