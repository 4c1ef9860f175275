#pragma once
// Small statistics needed by the fits: Student t quantiles, goodness of fit, information criteria.
#include <span>

namespace soilsweep::fitting {

// Regularised incomplete beta function I_x(a, b).
double incomplete_beta(double a, double b, double x);
// CDF of Student's t with `dof` degrees of freedom.
double student_t_cdf(double t, double dof);
// Quantile q (0 < q < 1) of Student's t; two-sided 95% intervals use q = 0.975.
double student_t_quantile(double q, double dof);

// Coefficient of determination 1 - SSE/SST of observations y against predictions yhat.
double r_squared(std::span<const double> y, std::span<const double> yhat);

// Gaussian-likelihood information criteria from the residual sum of squares of n points and
// k fitted parameters (the noise variance counts as one more parameter):
//   AIC = n ln(SSE/n) + 2(k+1),  BIC = n ln(SSE/n) + (k+1) ln n.
double aic_from_sse(double sse, int n, int k);
double bic_from_sse(double sse, int n, int k);

}  // namespace soilsweep::fitting
