#pragma once
// The numerics of an adaptive sweep (analysis/calibrate.hpp): a Gaussian-process surrogate with an
// ARD Matern-5/2 kernel whose hyperparameters maximise the log marginal likelihood (NLopt, BOBYQA,
// from fixed starts: deterministic), expected improvement for minimisation, and a maximin Latin
// hypercube. Inputs are points of the unit cube [0,1]^d; outputs any real numbers (standardised
// inside). Pure numerics: no I/O, no randomness beyond the seeded generator below.
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

namespace soilsweep::fitting {

struct GpHyper {
  std::vector<double> length;  // per input dimension, in unit-cube units
  double signal_var = 1;       // of the standardised output
  double noise_var = 1e-4;     // of the standardised output
  double linear_var = 0;       // prior variance of a linear trend: + linear_var (1 + a.b) in the kernel
};

struct GpOptions {
  double length_min = 0.03, length_max = 20.0;
  double noise_var_min = 1e-8;  // lower bound of the noise variance, in output units squared
  int max_evals = 300;          // per start of the likelihood optimisation
  bool linear_trend = true;     // a linear kernel term (Bayesian linear trend, its variance fitted
                                // with the rest): with few points a smooth response is mostly its
                                // trend, which a constant-mean GP reverts from between points; the
                                // trend's own uncertainty stays in the predicted sd
};

class GaussianProcess {
 public:
  GaussianProcess() = default;
  // Fits the hyperparameters to (X, y): X is n x d (rows are points in [0,1]^d), n >= 2.
  static GaussianProcess fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GpOptions& o = {});
  // Several outputs on the same inputs with one set of hyperparameters (each output standardised on
  // its own), maximising the sum of their log marginal likelihoods: features of one response share
  // their length scales and noise, so a few points estimate them from all outputs at once.
  static std::vector<GaussianProcess> fit_shared(const Eigen::MatrixXd& X, const std::vector<Eigen::VectorXd>& ys,
                                                 const GpOptions& o = {});
  // The same hyperparameters and standardisation, conditioned on other data (e.g. a batch's
  // fantasised observations).
  GaussianProcess condition(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) const;

  struct Prediction {
    double mean = 0;  // of the latent function, output units
    double sd = 0;    // of the latent function (without the observation noise), output units
  };
  Prediction predict(const Eigen::VectorXd& x) const;

  const GpHyper& hyper() const { return hyper_; }
  double noise_sd() const;                   // observation noise sd, output units
  double log_marginal_likelihood() const { return lml_; }  // of the standardised data
  const Eigen::MatrixXd& inputs() const { return X_; }
  const Eigen::VectorXd& outputs() const { return y_; }

 private:
  void factor();  // Cholesky of K + noise I, alpha; sets lml_
  double kernel(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;

  Eigen::MatrixXd X_;
  Eigen::VectorXd y_;            // as given
  double mean_ = 0, scale_ = 1;  // standardisation of y
  GpHyper hyper_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;
  double lml_ = 0;
};

// Log marginal likelihood of standardised outputs ys under hyperparameters h (for tests and fit).
double gp_log_marginal_likelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& ys, const GpHyper& h);

// Matern-5/2 correlation at scaled distance r = |a - b|_l (sqrt of sum ((a_i - b_i) / l_i)^2).
double matern52(double r);

// Expected improvement below `best` of a normal with this mean and sd: E[max(best - f, 0)].
double expected_improvement(double mean, double sd, double best);

// A seeded 64-bit generator (splitmix64): the same numbers on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  double uniform();                     // [0, 1)
  std::uint64_t below(std::uint64_t n);  // [0, n)
 private:
  std::uint64_t s_;
};

// n points of [0,1]^d, one in each of the n strata of every dimension; of `tries` random designs the
// one with the largest smallest pairwise distance (maximin). Deterministic in seed.
Eigen::MatrixXd latin_hypercube(int n, int d, std::uint64_t seed, int tries = 64);

}  // namespace soilsweep::fitting
