#pragma once
// Bounds for rate tests: a test that runs a detector on n seeded data sets checks its count against
// what the rate measured over many more seeds (docs/diagnosis.md, 200 seeds per row) allows, not
// against "all of them". alpha is the probability that a detector as good as measured still fails
// the check (one in a thousand runs of a test on fresh seeds).
#include <algorithm>
#include <cmath>

namespace soilsweep::test {

// P(X <= k) for X ~ Binomial(n, p).
inline double binomial_cdf(int k, int n, double p) {
  if (k < 0) return 0;
  if (k >= n) return 1;
  if (p <= 0) return 1;
  if (p >= 1) return 0;
  double sum = 0;
  for (int i = 0; i <= k; ++i)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(p) +
                    (n - i) * std::log1p(-p));
  return std::min(1.0, sum);
}

// One-sided 95 % Clopper-Pearson bounds of a rate measured as k successes in n trials.
inline double rate_lower_bound(int k, int n, double conf = 0.95) {
  if (k <= 0) return 0;
  double lo = 0, hi = 1;  // P(X >= k; p) rises with p: find P(X >= k; p) = 1 - conf
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (1 - binomial_cdf(k - 1, n, mid) < 1 - conf ? lo : hi) = mid;
  }
  return lo;
}
inline double rate_upper_bound(int k, int n, double conf = 0.95) { return 1 - rate_lower_bound(n - k, n, conf); }

// The fewest successes in n trials that a detector with rate p reaches but with probability alpha.
inline int min_successes(int n, double p, double alpha = 1e-3) {
  int k = 0;
  while (k < n && binomial_cdf(k, n, p) <= alpha) ++k;
  return k;
}
// The most false alarms in n trials that a detector with false-alarm rate p exceeds but with
// probability alpha.
inline int max_false_alarms(int n, double p, double alpha = 1e-3) {
  int k = 0;
  while (k < n && 1 - binomial_cdf(k, n, p) > alpha) ++k;
  return k;
}

}  // namespace soilsweep::test
