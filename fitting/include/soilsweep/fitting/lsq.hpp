#pragma once
// Generic non-linear least squares on Eigen's unsupported LevenbergMarquardt, with the
// statistics every law in this module reports: covariance from the Jacobian at the optimum,
// standard errors, t-based 95% intervals, condition number, optional robust (IRLS) weights.
// Laws (bernstein.hpp, bekker.hpp, ...) are thin problem definitions on top of this.
#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace soilsweep::fitting {

// A problem in the solver's own (scaled) parameters x; callers choose x so that every
// component is O(1) near the optimum (conditioning), and map back to physical units.
struct LsqProblem {
  int num_params = 0;
  int num_residuals = 0;
  // r(x): residuals, size num_residuals (unweighted; the solver applies robust weights).
  std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& r)> residuals;
  // J(x) = dr/dx, num_residuals x num_params. Empty: forward differences are used.
  std::function<void(const Eigen::VectorXd& x, Eigen::MatrixXd& jac)> jacobian;
  // Optional cluster id per residual (e.g. the trial a measured point belongs to). When given,
  // residuals are taken as independent only between clusters: the covariance is the
  // cluster-robust sandwich (CR1) and intervals use t with (clusters - 1) dof.
  std::vector<int> clusters;
};

enum class Robust {
  none,   // ordinary least squares
  huber,  // Huber weights, tuning constant `robust_c` x robust scale (MAD), by IRLS
  cauchy  // Cauchy (Lorentzian) weights, same scale; rejects gross outliers harder
};

struct LsqOptions {
  int max_evaluations = 2000;   // function evaluations per LM run
  double tolerance = 1e-12;     // LM ftol and xtol
  Robust robust = Robust::none;
  double robust_c = 1.345;      // Huber 95% efficiency; for Cauchy 2.385
  int robust_iterations = 20;   // IRLS passes (each one LM run), stops earlier when weights settle
  double confidence = 0.95;     // level of the reported intervals
};

struct LsqResult {
  bool ok = false;
  std::string message;
  Eigen::VectorXd x;            // optimum (scaled parameters)
  Eigen::MatrixXd cov;          // covariance of x: s^2 (J^T W J)^-1, s^2 = SSE_w / dof
  Eigen::VectorXd se;           // sqrt(diag(cov))
  double t_quantile = 0;        // two-sided quantile of Student t with t_dof degrees of freedom
  double t_dof = 0;             // dof (independent residuals) or clusters - 1
  int clusters = 0;             // distinct clusters (0 without clustering)
  double sse = 0;               // sum of (weighted) squared residuals at the optimum
  double sigma2 = 0;            // residual variance estimate s^2
  int points = 0, dof = 0;
  double condition_number = 0;  // of the column-normalised Jacobian at the optimum
  int evaluations = 0;
  Eigen::VectorXd residuals;    // unweighted residuals at the optimum
  Eigen::VectorXd weights;      // robust weights (all 1 without robust fitting)
};

// Minimises sum w_i r_i(x)^2 from x0. ok=false (with message) when the data are too few
// (points <= params), the solver fails, or the Jacobian is rank-deficient at the optimum.
LsqResult solve_least_squares(const LsqProblem& problem, const Eigen::VectorXd& x0,
                              const LsqOptions& opt = {});

}  // namespace soilsweep::fitting
