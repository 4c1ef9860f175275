#pragma once
// Reece p = (c kc' + gamma (b/2) kphi') (z/b)^n, the paper's Eq. 3 AS PRINTED. Here b is the
// plate DIAMETER, so gamma (b/2) is gamma times the plate radius; the textbook (Reece 1964,
// Wong) writes gamma b with b the smaller plate dimension. The two differ by where the factor
// 2 sits: kphi' here equals the textbook kphi' only if the textbook b is the radius, and the
// (z/b)^n term uses the diameter. kc' and kphi' are dimensionless.
#include <span>
#include <string>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/fitting/model_fit.hpp"
#include "soilsweep/fitting/plate_curve.hpp"

namespace soilsweep::fitting {

struct ReeceFit {
  bool ok = false;
  std::string message;
  ModelFit fit;       // model "reece", params "kc_prime", "kphi_prime", "n" (kc_prime absent if c = 0)
  Param kc_prime, kphi_prime, n;
  double predict(double diameter_m, double z_m) const;
  double c_pa = 0, gamma_n_per_m3 = 0;
};

// A result holding the inputs (model "reece"); `message` set when they are invalid (gamma <= 0
// or c < 0). Shared by fit_reece and combine_reece (trials.hpp).
ReeceFit reece_inputs(double c_pa, double gamma_n_per_m3);

// Joint fit over curves of >= 2 plate sizes (one plate suffices when c = 0), with the soil's
// cohesion c (Pa) and unit weight gamma (N/m^3) known.
ReeceFit fit_reece(std::span<const PlateCurve> curves, double c_pa, double gamma_n_per_m3,
                   const FitOptions& opt = {});

}  // namespace soilsweep::fitting
