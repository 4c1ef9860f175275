// The surrogate numerics of calibrate (fitting/surrogate.hpp) against analytic values: the Matern
// kernel and expected improvement in closed form, the log marginal likelihood against a direct
// evaluation, a GP that recovers a known smooth function and its noise level, ARD length scales that
// tell a relevant from an irrelevant input, and the Latin hypercube's one-point-per-stratum property.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "soilsweep/fitting/surrogate.hpp"

namespace soilsweep::fitting {
namespace {

TEST(Surrogate, Matern52ClosedForm) {
  EXPECT_DOUBLE_EQ(matern52(0.0), 1.0);
  const double r = 0.7, s = std::sqrt(5.0) * r;
  EXPECT_NEAR(matern52(r), (1 + s + s * s / 3) * std::exp(-s), 1e-15);
  EXPECT_NEAR(matern52(1.0), 0.5239941088318203, 1e-13);  // (1 + sqrt5 + 5/3) exp(-sqrt5)
  EXPECT_LT(matern52(3.0), 0.03);
}

TEST(Surrogate, ExpectedImprovementClosedForm) {
  // best = mean: EI = sd * phi(0) = sd / sqrt(2 pi)
  EXPECT_NEAR(expected_improvement(1.0, 0.5, 1.0), 0.5 / std::sqrt(2 * M_PI), 1e-12);
  // no uncertainty: the plain improvement
  EXPECT_DOUBLE_EQ(expected_improvement(0.3, 0.0, 1.0), 0.7);
  EXPECT_DOUBLE_EQ(expected_improvement(1.3, 0.0, 1.0), 0.0);
  // mean far above best: vanishing; far below: ~ best - mean
  EXPECT_LT(expected_improvement(5.0, 0.1, 1.0), 1e-12);
  EXPECT_NEAR(expected_improvement(-5.0, 0.1, 1.0), 6.0, 1e-9);
  // z = 1: d Phi(1) + sd phi(1)
  const double d = 0.2, sd = 0.2;
  const double want = d * 0.5 * std::erfc(-1 / std::sqrt(2.0)) + sd * std::exp(-0.5) / std::sqrt(2 * M_PI);
  EXPECT_NEAR(expected_improvement(1.0 - d, sd, 1.0), want, 1e-14);
}

TEST(Surrogate, LogMarginalLikelihoodMatchesDirectFormula) {
  Eigen::MatrixXd X(3, 1);
  X << 0.0, 0.5, 1.0;
  Eigen::VectorXd y(3);
  y << 0.3, -0.2, 0.9;
  GpHyper h{{0.4}, 1.3, 0.05};
  Eigen::MatrixXd K(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      K(i, j) = h.signal_var * matern52(std::abs(X(i, 0) - X(j, 0)) / 0.4) + (i == j ? h.noise_var : 0.0);
  const double direct = -0.5 * y.dot(K.inverse() * y) - 0.5 * std::log(K.determinant()) - 1.5 * std::log(2 * M_PI);
  EXPECT_NEAR(gp_log_marginal_likelihood(X, y, h), direct, 1e-12);
}

TEST(Surrogate, RecoversSmoothFunctionAndNoise) {
  // f(x) = sin(3 x0) + 0.5 x1^2 on 40 LHS points with noise sd 0.05 (seeded).
  const Eigen::MatrixXd X = latin_hypercube(40, 2, 7);
  SplitMix64 rng(11);
  Eigen::VectorXd y(40);
  auto f = [](double a, double b) { return std::sin(3 * a) + 0.5 * b * b; };
  for (int i = 0; i < 40; ++i) {
    const double u1 = std::max(rng.uniform(), 1e-12), u2 = rng.uniform();
    const double g = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);  // Box-Muller
    y[i] = f(X(i, 0), X(i, 1)) + 0.05 * g;
  }
  const GaussianProcess gp = GaussianProcess::fit(X, y);
  double worst = 0;
  for (double a = 0.05; a < 1; a += 0.1)
    for (double b = 0.05; b < 1; b += 0.1) {
      Eigen::VectorXd x(2);
      x << a, b;
      worst = std::max(worst, std::abs(gp.predict(x).mean - f(a, b)));
    }
  EXPECT_LT(worst, 0.08);
  EXPECT_GT(gp.noise_sd(), 0.02);
  EXPECT_LT(gp.noise_sd(), 0.1);
  // Far from data the latent sd grows; at a data point it is at most about the noise.
  Eigen::VectorXd at = X.row(0).transpose();
  EXPECT_LT(gp.predict(at).sd, 0.06);
}

TEST(Surrogate, LengthScalesTellRelevantFromIrrelevantInput) {
  // y depends on x0 only: the fitted length scale of x1 is long, that of x0 short.
  const Eigen::MatrixXd X = latin_hypercube(30, 2, 3);
  Eigen::VectorXd y(30);
  for (int i = 0; i < 30; ++i) y[i] = std::cos(4 * X(i, 0));
  const GaussianProcess gp = GaussianProcess::fit(X, y);
  EXPECT_LT(gp.hyper().length[0], 1.0);
  EXPECT_GT(gp.hyper().length[1], 3.0 * gp.hyper().length[0]);
}

TEST(Surrogate, ConditionKeepsHyperparametersAndInterpolates) {
  const Eigen::MatrixXd X = latin_hypercube(12, 1, 5);
  Eigen::VectorXd y(12);
  for (int i = 0; i < 12; ++i) y[i] = X(i, 0) * X(i, 0);
  const GaussianProcess gp = GaussianProcess::fit(X, y);
  Eigen::MatrixXd X2(13, 1);
  X2 << X, Eigen::MatrixXd::Constant(1, 1, 0.5);
  Eigen::VectorXd y2(13);
  y2 << y, 2.0;  // a fantasised value far off the function
  const GaussianProcess g2 = gp.condition(X2, y2);
  EXPECT_EQ(g2.hyper().length[0], gp.hyper().length[0]);
  Eigen::VectorXd x(1);
  x << 0.5;
  EXPECT_GT(g2.predict(x).mean, gp.predict(x).mean + 0.5);
  EXPECT_LT(g2.predict(x).sd, gp.predict(x).sd + 1e-12);
}

TEST(Surrogate, LatinHypercubeOnePointPerStratumAndDeterministic) {
  const int n = 9, d = 3;
  const Eigen::MatrixXd X = latin_hypercube(n, d, 42);
  for (int j = 0; j < d; ++j) {
    std::set<int> strata;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(X(i, j), 0.0);
      ASSERT_LT(X(i, j), 1.0);
      strata.insert(static_cast<int>(X(i, j) * n));
    }
    EXPECT_EQ(strata.size(), static_cast<size_t>(n)) << "dimension " << j;
  }
  EXPECT_EQ((latin_hypercube(n, d, 42) - X).norm(), 0.0);
  EXPECT_GT((latin_hypercube(n, d, 43) - X).norm(), 0.0);
  // maximin: more tries never give a worse smallest distance than one try
  auto mind = [](const Eigen::MatrixXd& A) {
    double m = 1e9;
    for (int a = 0; a < A.rows(); ++a)
      for (int b = 0; b < a; ++b) m = std::min(m, (A.row(a) - A.row(b)).norm());
    return m;
  };
  EXPECT_GE(mind(latin_hypercube(n, d, 42, 64)), mind(latin_hypercube(n, d, 42, 1)));
}

}  // namespace
}  // namespace soilsweep::fitting
