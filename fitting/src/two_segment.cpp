// Two-segment power law with a breakpoint depth (continuous at the breakpoint).
#include "soilsweep/fitting/two_segment.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "detail.hpp"

namespace soilsweep::fitting {
namespace {

// ln p at depth z for x = (a, n1, n2) with p = exp(a) (z/zb)^n1 below zb, exp(a) (z/zb)^n2 above:
// a is ln p(zb), so the law is continuous at zb by construction.
double ln_model(double a, double n1, double n2, double ln_zb, double z) {
  const double l = std::log(z) - ln_zb;
  return a + (l <= 0 ? n1 : n2) * l;
}

}  // namespace

ModelFit fit_two_segment(std::span<const double> z_m, std::span<const double> p_pa,
                         const FitOptions& opt, const TwoSegmentOptions& seg) {
  ModelFit fit;
  fit.model = "two-segment";
  detail::Points pts = detail::select_window(z_m, p_pa, opt.z_min_m, opt.z_max_m, opt.clusters);
  const bool rel = opt.errors == ErrorModel::relative;
  if (rel) pts = detail::positive_only(pts);
  fit.z_min_m = pts.z_min;
  fit.z_max_m = pts.z_max;
  fit.points = static_cast<int>(pts.size());
  const int mseg = std::max(seg.min_points_per_segment, 2);
  if (static_cast<int>(pts.size()) < 2 * mseg + 1) {
    fit.message = "too few points for two segments: " + std::to_string(pts.size());
    return fit;
  }
  const ModelFit start = fit_bernstein_model(z_m, p_pa, opt);
  if (!start.ok) {
    fit.message = "Bernstein start failed: " + start.message;
    return fit;
  }
  std::vector<double> zs = pts.z;
  std::sort(zs.begin(), zs.end());
  LsqOptions lo;
  lo.robust = opt.robust;
  lo.confidence = opt.confidence;
  // Profile: for each candidate zb (between the mseg-th shallowest and deepest points), fit
  // (a, n1, n2) with zb fixed; keep the lowest SSE.
  double best_sse = INFINITY, best_lzb = 0;
  Eigen::Vector3d best_x = Eigen::Vector3d::Zero();
  const size_t lo_i = static_cast<size_t>(mseg - 1), hi_i = zs.size() - static_cast<size_t>(mseg);
  const int nc = std::max(seg.breakpoint_candidates, 2);
  const double k0 = start.value("k"), n0 = start.value("n");
  for (int c = 0; c < nc; ++c) {
    const double f = static_cast<double>(c) / (nc - 1);
    const double zb = std::exp(std::log(zs[lo_i]) + f * (std::log(zs[hi_i]) - std::log(zs[lo_i])));
    const double lzb = std::log(zb);
    LsqProblem prob = detail::curve_problem(pts, 3, rel, [=](const Eigen::VectorXd& x, double z) {
      return std::exp(ln_model(x[0], x[1], x[2], lzb, z));
    });
    const Eigen::Vector3d x0(std::log(k0) + n0 * lzb, n0, n0);
    LsqOptions quick = lo;
    quick.robust = Robust::none;
    const LsqResult r = solve_least_squares(prob, x0, quick);
    if (r.ok && r.sse < best_sse) {
      best_sse = r.sse;
      best_lzb = lzb;
      best_x = r.x;
    }
  }
  if (!std::isfinite(best_sse)) {
    fit.message = "no breakpoint candidate could be fitted";
    return fit;
  }
  // Final fit of all four, ln zb scaled by the log-depth span.
  const double lspan = std::max(std::log(zs.back()) - std::log(zs.front()), 1e-6);
  LsqProblem prob = detail::curve_problem(pts, 4, rel, [=](const Eigen::VectorXd& x, double z) {
    return std::exp(ln_model(x[0], x[1], x[2], best_lzb + lspan * x[3], z));
  });
  const Eigen::Vector4d x0(best_x[0], best_x[1], best_x[2], 0.0);
  const LsqResult r = solve_least_squares(prob, x0, lo);
  if (!r.ok) {
    fit.message = r.message;
    return fit;
  }
  // ln k = a - n1 ln zb = a - n1 (best_lzb + lspan u): linearise in n1 and u at the optimum.
  const double lzb = best_lzb + lspan * r.x[3];
  Eigen::MatrixXd map = Eigen::MatrixXd::Zero(4, 4);
  map(0, 0) = 1;
  map(0, 1) = -lzb;
  map(0, 3) = -r.x[1] * lspan;
  map(1, 1) = 1;
  map(2, 2) = 1;
  map(3, 3) = lspan;  // row 3 gives ln zb - best_lzb
  LsqResult lin = r;
  // Shift so that map * x reproduces the values: ln k and ln zb at the optimum.
  const Eigen::VectorXd v = map * r.x;
  Eigen::VectorXd want(4);
  want << r.x[0] - r.x[1] * lzb, r.x[1], r.x[2], lzb;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(map);
  lin.x = r.x + lu.solve(want - v);
  fit.params = detail::map_params(lin, map,
                                  {{"k", "N/m^(n1+2)", true}, {"n1", "1", false}, {"n2", "1", false}, {"zb", "m", true}});
  const double k = fit.params[0].value, n1 = fit.params[1].value, n2 = fit.params[2].value,
               zb = fit.params[3].value;
  auto p_of = [k, n1, n2, zb](double z) {
    if (!(z > 0)) return 0.0;
    return z <= zb ? k * std::pow(z, n1) : k * std::pow(zb, n1) * std::pow(z / zb, n2);
  };
  std::vector<double> yhat(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) yhat[i] = p_of(pts.z[i]);
  detail::fill_goodness(fit, r, pts.p, yhat, 4);
  fit.predict = p_of;
  fit.ok = true;
  return fit;
}

}  // namespace soilsweep::fitting
