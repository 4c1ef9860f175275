// Generic weighted least squares on Eigen's LevenbergMarquardt (unsupported module).
#include "soilsweep/fitting/lsq.hpp"

#include <unsupported/Eigen/LevenbergMarquardt>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "soilsweep/fitting/stats.hpp"

namespace soilsweep::fitting {
namespace {

// Adapts an LsqProblem (plus fixed per-residual weights) to Eigen's functor interface.
struct Functor : Eigen::DenseFunctor<double> {
  const LsqProblem& p;
  const Eigen::VectorXd& sqrt_w;
  Functor(const LsqProblem& prob, const Eigen::VectorXd& sw)
      : Eigen::DenseFunctor<double>(prob.num_params, prob.num_residuals), p(prob), sqrt_w(sw) {}

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    f.resize(p.num_residuals);
    p.residuals(x, f);
    f.array() *= sqrt_w.array();
    return f.allFinite() ? 0 : -1;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac) const {
    jacobian_unweighted(p, x, jac);
    jac.array().colwise() *= sqrt_w.array();
    return jac.allFinite() ? 0 : -1;
  }

  // Analytic Jacobian when the problem has one, forward differences otherwise.
  static void jacobian_unweighted(const LsqProblem& p, const Eigen::VectorXd& x,
                                  Eigen::MatrixXd& jac) {
    jac.resize(p.num_residuals, p.num_params);
    if (p.jacobian) {
      p.jacobian(x, jac);
      return;
    }
    Eigen::VectorXd r0(p.num_residuals), r1(p.num_residuals);
    p.residuals(x, r0);
    Eigen::VectorXd xh = x;
    for (int j = 0; j < p.num_params; ++j) {
      const double h = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(x[j]));
      xh[j] = x[j] + h;
      p.residuals(xh, r1);
      jac.col(j) = (r1 - r0) / h;
      xh[j] = x[j];
    }
  }
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double hi = *mid;
  const double lo = *std::max_element(v.begin(), mid);
  return 0.5 * (lo + hi);
}

// Robust weights from residuals r: scale = 1.4826 MAD (consistent for Gaussian noise).
Eigen::VectorXd robust_weights(const Eigen::VectorXd& r, Robust kind, double c) {
  std::vector<double> a(static_cast<size_t>(r.size()));
  for (Eigen::Index i = 0; i < r.size(); ++i) a[static_cast<size_t>(i)] = std::abs(r[i]);
  const double scale = 1.4826 * median(a);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(r.size());
  if (!(scale > 0)) return w;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double u = std::abs(r[i]) / (c * scale);
    if (kind == Robust::huber) w[i] = u <= 1.0 ? 1.0 : 1.0 / u;
    if (kind == Robust::cauchy) w[i] = 1.0 / (1.0 + u * u);
  }
  return w;
}

bool run_lm(const LsqProblem& prob, const Eigen::VectorXd& sqrt_w, const LsqOptions& opt,
            Eigen::VectorXd& x, int& evaluations, std::string& why) {
  Functor f(prob, sqrt_w);
  Eigen::LevenbergMarquardt<Functor> lm(f);
  lm.setMaxfev(opt.max_evaluations);
  lm.setFtol(opt.tolerance);
  lm.setXtol(opt.tolerance);
  const auto status = lm.minimize(x);
  evaluations += static_cast<int>(lm.nfev());
  if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters ||
      lm.info() == Eigen::NumericalIssue || !x.allFinite()) {
    why = "Levenberg-Marquardt failed (improper input or non-finite model values)";
    return false;
  }
  if (status == Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation) {
    why = "Levenberg-Marquardt did not converge within " + std::to_string(opt.max_evaluations) +
          " evaluations";
    return false;
  }
  return true;
}

}  // namespace

LsqResult solve_least_squares(const LsqProblem& prob, const Eigen::VectorXd& x0,
                              const LsqOptions& opt) {
  LsqResult res;
  res.points = prob.num_residuals;
  res.dof = prob.num_residuals - prob.num_params;
  res.x = x0;
  if (prob.num_params <= 0 || x0.size() != prob.num_params || !prob.residuals) {
    res.message = "invalid problem definition";
    return res;
  }
  if (res.dof <= 0) {
    res.message = "too few points: " + std::to_string(prob.num_residuals) + " for " +
                  std::to_string(prob.num_params) + " parameters";
    return res;
  }
  Eigen::VectorXd w = Eigen::VectorXd::Ones(prob.num_residuals);
  Eigen::VectorXd x = x0;
  std::string why;
  if (!run_lm(prob, w.cwiseSqrt(), opt, x, res.evaluations, why)) {
    res.message = why;
    return res;
  }
  Eigen::VectorXd r(prob.num_residuals);
  prob.residuals(x, r);
  if (opt.robust != Robust::none) {
    for (int it = 0; it < opt.robust_iterations; ++it) {
      const Eigen::VectorXd w_new = robust_weights(r, opt.robust, opt.robust_c);
      const double change = (w_new - w).cwiseAbs().maxCoeff();
      w = w_new;
      if (!run_lm(prob, w.cwiseSqrt(), opt, x, res.evaluations, why)) {
        res.message = "robust pass: " + why;
        return res;
      }
      prob.residuals(x, r);
      if (change < 1e-6) break;
    }
  }
  res.x = x;
  res.residuals = r;
  res.weights = w;
  res.sse = (w.array() * r.array().square()).sum();
  // Effective dof: with robust weights, downweighted points carry less information.
  res.sigma2 = res.sse / res.dof;

  Eigen::MatrixXd jac;
  Functor::jacobian_unweighted(prob, x, jac);
  jac.array().colwise() *= w.cwiseSqrt().array();
  if (!jac.allFinite()) {
    res.message = "non-finite Jacobian at the optimum";
    return res;
  }
  // Column-normalised Jacobian for the condition number (invariant to parameter scaling).
  Eigen::VectorXd norms = jac.colwise().norm().transpose();
  if ((norms.array() <= 0).any()) {
    res.message = "a parameter has no effect on the residuals (zero Jacobian column)";
    return res;
  }
  Eigen::MatrixXd jn = jac * norms.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jn, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  res.condition_number = s[s.size() - 1] > 0 ? s[0] / s[s.size() - 1]
                                             : std::numeric_limits<double>::infinity();
  if (!(res.condition_number < 1e12)) {
    res.message = "Jacobian is rank-deficient at the optimum: parameters not identifiable";
    return res;
  }
  // cov = s^2 (J^T J)^-1 = s^2 D^-1 (Jn^T Jn)^-1 D^-1 with D = diag(norms).
  Eigen::MatrixXd v = svd.matrixV();
  Eigen::MatrixXd inv = v * s.array().square().inverse().matrix().asDiagonal() * v.transpose();
  const Eigen::VectorXd dinv = norms.cwiseInverse();
  const Eigen::MatrixXd bread = dinv.asDiagonal() * inv * dinv.asDiagonal();  // (J^T W J)^-1
  res.t_dof = res.dof;
  if (prob.clusters.empty()) {
    res.cov = res.sigma2 * bread;
  } else {
    if (static_cast<int>(prob.clusters.size()) != prob.num_residuals) {
      res.message = "cluster ids must be one per residual";
      return res;
    }
    // Cluster-robust sandwich: B (sum_g s_g s_g^T) B, s_g = J_g^T W r_g, with the CR1 factor.
    std::map<int, Eigen::VectorXd> score;
    const Eigen::VectorXd wr = w.cwiseSqrt().cwiseProduct(r);  // jac is already sqrt(w)-scaled
    for (int i = 0; i < prob.num_residuals; ++i) {
      auto it = score.try_emplace(prob.clusters[static_cast<size_t>(i)], Eigen::VectorXd::Zero(prob.num_params)).first;
      it->second += jac.row(i).transpose() * wr[i];
    }
    const int g = static_cast<int>(score.size());
    res.clusters = g;
    if (g <= prob.num_params) {
      res.message = "too few independent clusters (" + std::to_string(g) + ") for " +
                    std::to_string(prob.num_params) + " parameters";
      return res;
    }
    Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(prob.num_params, prob.num_params);
    for (const auto& [id, sg] : score) meat += sg * sg.transpose();
    const double n = prob.num_residuals, k = prob.num_params;
    const double cr1 = (g / (g - 1.0)) * ((n - 1) / (n - k));
    res.cov = cr1 * (bread * meat * bread);
    res.t_dof = g - 1;
  }
  res.se = res.cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  res.t_quantile = student_t_quantile(0.5 + 0.5 * opt.confidence, res.t_dof);
  res.ok = true;
  return res;
}

}  // namespace soilsweep::fitting
