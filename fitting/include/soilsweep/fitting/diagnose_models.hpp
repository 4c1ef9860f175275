#pragma once
// Building blocks of the diagnosis (diagnose.hpp): trace preprocessing for measured data
// (spikes, unload-reload excursions, the virgin-loading window) and the family of p-z shape
// models compared by BIC. All shape models are fitted to ln p (relative error model), so
// every model of one trial is compared on the same points and the same transformation.
//
//   ln p = a + n x + dn max(0, ln(t/zb)) + g x^2 / 2,   t = z - z0,  x = ln t - x_ref
//
// power: z0 = dn = g = 0; offset: z0 free; knee: zb, dn free (two-segment power law, the
// exponent is n above the knee and n + dn below it); gradient: g free (the local exponent
// d ln p / d ln t = n + g x drifts smoothly). offset+knee and offset+gradient combine them.
// Linear parameters (a, n, dn, g) are profiled on a grid of the non-linear ones (z0, zb)
// and everything is refined by fitting's Levenberg-Marquardt (lsq.hpp) for the intervals.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "soilsweep/fitting/lsq.hpp"

namespace soilsweep::fitting::diagnose {

struct ShapeSpec {
  bool offset = false, knee = false, gradient = false;  // knee and gradient exclusive
  std::string name() const;  // "power", "offset", "knee", "gradient", "offset+knee", ...
  int num_params() const { return 2 + (offset ? 1 : 0) + (knee ? 2 : 0) + (gradient ? 1 : 0); }
};
// The candidate set, in a fixed order.
std::vector<ShapeSpec> candidate_shapes();

struct ShapeFit {
  bool ok = false;
  std::string message;
  ShapeSpec spec;
  double a = 0, n = 0, z0 = 0, dn = 0, zb = 0, g = 0;  // see the header comment
  double a_se = 0, n_se = 0, z0_se = 0, dn_se = 0, zb_se = 0, g_se = 0;
  double x_ref = 0;          // ln of the reference depth (m) for a and g
  double sse = 0;            // sum of squared ln-residuals
  double rmse_lnp = 0;
  double aic = 0, bic = 0;
  int points = 0;
  double z_lo = 0, z_hi = 0;  // depth range of the points
  std::vector<double> weights;  // robust weights (empty without robust fitting)
  // ln p at recorded sinkage z; -inf at or above the offset (t <= 0).
  double predict_ln(double z_m) const;
  double predict(double z_m) const;
  // Bernstein-style k (N/m^(n+2)) for the power and offset forms: exp(a - n x_ref).
  double ln_k() const { return a - n * x_ref; }
  // Local exponent d ln p / d ln t at t = z - z0.
  double local_exponent(double z_m) const;
};

struct ShapeOptions {
  int min_side_points = 5;   // knee: at least this many points on each side
  Robust robust = Robust::none;
};

// Fits one shape model to the points (z, p) with z > 0 and p > 0 (others are ignored).
ShapeFit fit_shape(std::span<const double> z_m, std::span<const double> p_pa, const ShapeSpec& spec,
                   const ShapeOptions& opt = {});

// ---- preprocessing ------------------------------------------------------------------------

// Sinkage spikes: points whose sinkage departs from the longest non-decreasing subsequence of
// the trace (the soil's monotone response under loading) by more than
// max(sigmas x robust step scale, span_fraction x sinkage span). Returns their indices.
std::vector<size_t> find_spikes(std::span<const double> z_m, double sigmas, double span_fraction);

// An unload-reload excursion: from the running pressure maximum at index `start` through the
// pressure minimum (`bottom`) until the pressure regains the start value (`end`, exclusive).
struct UnloadBranch {
  size_t start = 0, bottom = 0, end = 0;
  double z_u = 0, p_u = 0;  // sinkage and pressure where unloading starts
  double slope_pa_per_m = 0, slope_se = 0;  // fitted unloading slope dp/dz (> 0)
  int points = 0;                           // unload points used for the slope
  bool ok = false;
};
// Excursions whose pressure falls below (1 - drop) x the running maximum, counted only once that
// maximum exceeds floor_fraction x the trace's peak (contact noise is no unloading); `skip` marks
// points to ignore (spikes). Slopes: linear regression of p on z over the unloading part.
std::vector<UnloadBranch> find_unloads(std::span<const double> z_m, std::span<const double> p_pa,
                                       const std::vector<bool>& skip, double drop,
                                       double floor_fraction);

// Simple linear regression y = c0 + c1 x with standard errors (residual based).
struct LinReg {
  bool ok = false;
  double c0 = 0, c1 = 0, se0 = 0, se1 = 0, sigma = 0;
  int n = 0, dof = 0;
};
LinReg linear_regression(std::span<const double> x, std::span<const double> y);

// Two-sided p-value of a t statistic with `dof` degrees of freedom.
double t_pvalue(double t, double dof);

// Mean, its standard error and the two-sided p-value of mean = 0 for trial-level estimates.
struct MeanTest {
  double mean = 0, sd = 0, se = 0, lo = 0, hi = 0, p_value = 1;
  int n = 0;
};
MeanTest mean_test(std::span<const double> v);

}  // namespace soilsweep::fitting::diagnose
