// Student t quantiles (via the regularised incomplete beta function), R^2, AIC/BIC.
#include "soilsweep/fitting/stats.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace soilsweep::fitting {
namespace {

// Continued fraction for I_x(a,b) (modified Lentz), valid for x < (a+1)/(a+b+2).
double beta_cf(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::abs(d) < tiny) d = tiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return h;
}

}  // namespace

double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double lbt = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                     b * std::log1p(-x);
  const double bt = std::exp(lbt);
  if (x < (a + 1) / (a + b + 2)) return bt * beta_cf(a, b, x) / a;
  return 1 - bt * beta_cf(b, a, 1 - x) / b;
}

double student_t_cdf(double t, double dof) {
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, x);
  return t >= 0 ? 1 - tail : tail;
}

double student_t_quantile(double q, double dof) {
  if (!(q > 0 && q < 1) || !(dof > 0)) throw std::invalid_argument("student_t_quantile: bad q or dof");
  if (q == 0.5) return 0;
  if (q < 0.5) return -student_t_quantile(1 - q, dof);
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, dof) < q) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double r_squared(std::span<const double> y, std::span<const double> yhat) {
  if (y.empty() || y.size() != yhat.size()) return 0;
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double sse = 0, sst = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    sse += (y[i] - yhat[i]) * (y[i] - yhat[i]);
    sst += (y[i] - mean) * (y[i] - mean);
  }
  return sst > 0 ? 1 - sse / sst : 0;
}

double aic_from_sse(double sse, int n, int k) {
  const double ll = n * std::log(std::max(sse, std::numeric_limits<double>::min()) / n);
  return ll + 2.0 * (k + 1);
}
double bic_from_sse(double sse, int n, int k) {
  const double ll = n * std::log(std::max(sse, std::numeric_limits<double>::min()) / n);
  return ll + (k + 1) * std::log(static_cast<double>(n));
}

}  // namespace soilsweep::fitting
