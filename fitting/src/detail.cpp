#include "detail.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "soilsweep/fitting/stats.hpp"

namespace soilsweep::fitting::detail {

Points select_window(std::span<const double> z, std::span<const double> p, double z_lo, double z_hi,
                     std::span<const int> g) {
  Points out;
  const size_t n = std::min(z.size(), p.size());
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(z[i]) || !std::isfinite(p[i])) continue;
    if (!(z[i] > 0) || !(z[i] > z_lo)) continue;
    if (z_hi > 0 && z[i] > z_hi) continue;
    out.z.push_back(z[i]);
    out.p.push_back(p[i]);
    if (g.size() == n) out.g.push_back(g[i]);
  }
  if (!out.z.empty()) {
    out.z_min = *std::min_element(out.z.begin(), out.z.end());
    out.z_max = *std::max_element(out.z.begin(), out.z.end());
    for (double v : out.p) out.p_abs_max = std::max(out.p_abs_max, std::abs(v));
  }
  return out;
}

Points positive_only(const Points& pts) {
  Points out;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts.p[i] > 0) {
      out.z.push_back(pts.z[i]);
      out.p.push_back(pts.p[i]);
      if (!pts.g.empty()) out.g.push_back(pts.g[i]);
    }
  if (!out.z.empty()) {
    out.z_min = *std::min_element(out.z.begin(), out.z.end());
    out.z_max = *std::max_element(out.z.begin(), out.z.end());
    out.p_abs_max = *std::max_element(out.p.begin(), out.p.end());
  }
  return out;
}

LogLogFit loglog_start(std::span<const double> z, std::span<const double> p) {
  std::vector<double> lx, ly;
  for (size_t i = 0; i < std::min(z.size(), p.size()); ++i)
    if (z[i] > 0 && p[i] > 0) {
      lx.push_back(std::log(z[i]));
      ly.push_back(std::log(p[i]));
    }
  LogLogFit f;
  if (lx.size() < 2) return f;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(lx.size()), 2);
  Eigen::VectorXd b(static_cast<Eigen::Index>(lx.size()));
  for (size_t i = 0; i < lx.size(); ++i) {
    a(static_cast<Eigen::Index>(i), 0) = 1;
    a(static_cast<Eigen::Index>(i), 1) = lx[i];
    b[static_cast<Eigen::Index>(i)] = ly[i];
  }
  const Eigen::Vector2d s = a.colPivHouseholderQr().solve(b);
  if (!s.allFinite()) return f;
  f.ok = true;
  f.ln_k = s[0];
  f.n = s[1];
  return f;
}

void fill_goodness(ModelFit& f, const LsqResult& r, std::span<const double> y,
                   std::span<const double> yhat, int num_params) {
  f.points = static_cast<int>(y.size());
  f.dof = r.dof;
  f.residuals_pa.resize(y.size());
  double sse = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    f.residuals_pa[i] = y[i] - yhat[i];
    sse += f.residuals_pa[i] * f.residuals_pa[i];
  }
  f.sse = sse;
  f.rmse_pa = y.empty() ? 0 : std::sqrt(sse / static_cast<double>(y.size()));
  f.r2 = r_squared(y, yhat);
  f.aic = aic_from_sse(sse, f.points, num_params);
  f.bic = bic_from_sse(sse, f.points, num_params);
  f.condition_number = r.condition_number;
  f.weights.assign(r.weights.data(), r.weights.data() + r.weights.size());
}

std::vector<Param> map_params(const LsqResult& r, const Eigen::MatrixXd& map,
                              const std::vector<ParamSpec>& specs) {
  const Eigen::VectorXd v = map * r.x;
  const Eigen::MatrixXd cov = map * r.cov * map.transpose();
  std::vector<Param> out;
  for (size_t j = 0; j < specs.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const double se = std::sqrt(std::max(cov(i, i), 0.0));
    if (specs[j].log) {
      const double val = std::exp(v[i]);
      out.push_back(Param{specs[j].name, specs[j].unit, val, val * se, std::exp(v[i] - r.t_quantile * se),
                          std::exp(v[i] + r.t_quantile * se)});
    } else {
      out.push_back(sym_param(specs[j].name, specs[j].unit, v[i], se, r.t_quantile));
    }
  }
  return out;
}

LsqProblem curve_problem(const Points& pts, int num_params, bool relative,
                         std::function<double(const Eigen::VectorXd&, double)> model) {
  LsqProblem prob;
  prob.num_params = num_params;
  prob.num_residuals = static_cast<int>(pts.size());
  prob.clusters = pts.g;
  const double scale = pts.p_abs_max > 0 ? pts.p_abs_max : 1.0;
  prob.residuals = [&pts, relative, scale, model](const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    for (size_t i = 0; i < pts.size(); ++i) {
      const double m = model(x, pts.z[i]);
      r[static_cast<Eigen::Index>(i)] =
          relative ? (m > 0 ? std::log(pts.p[i]) - std::log(m) : NAN) : (pts.p[i] - m) / scale;
    }
  };
  return prob;
}

}  // namespace soilsweep::fitting::detail
