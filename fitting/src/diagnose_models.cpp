// Shape models of the diagnosis (diagnose_models.hpp): grid profile of the non-linear
// parameters (offset z0, knee depth zb) with linear least squares for the rest, then a
// Levenberg-Marquardt refinement through fitting's solve_least_squares for the intervals.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "soilsweep/fitting/diagnose_models.hpp"
#include "soilsweep/fitting/stats.hpp"

namespace soilsweep::fitting::diagnose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Data {
  std::vector<double> z, lp;  // sinkage (m) and ln p
  double z_min = 0, z_max = 0;
};

// Layout of the LM parameter vector for a spec.
struct Layout {
  int a = 0, n = 1, u = -1, dn = -1, v = -1, g = -1, size = 2;
  explicit Layout(const ShapeSpec& s) {
    int i = 2;
    if (s.offset) u = i++;
    if (s.knee) { dn = i++; v = i++; }
    if (s.gradient) g = i++;
    size = i;
  }
};

// Model evaluation shared by the grid and the LM residuals.
struct Eval {
  const ShapeSpec& spec;
  double x_ref, z0, zb;
  double ln_p(double z, double a, double n, double dn, double g) const {
    const double t = z - z0;
    if (!(t > 0)) return -std::numeric_limits<double>::infinity();
    const double lt = std::log(t);
    const double x = lt - x_ref;
    double y = a + n * x;
    if (spec.knee) y += dn * std::max(0.0, lt - std::log(zb));
    if (spec.gradient) y += 0.5 * g * x * x;
    return y;
  }
};

// Linear LSQ of ln p on the basis for fixed (z0, zb); returns SSE (inf when infeasible).
double profile_sse(const Data& d, const ShapeSpec& s, double z0, double zb, double& x_ref,
                   Eigen::VectorXd& coef) {
  const auto m = static_cast<Eigen::Index>(d.z.size());
  const int cols = 2 + (s.knee ? 1 : 0) + (s.gradient ? 1 : 0);
  Eigen::MatrixXd A(m, cols);
  Eigen::VectorXd y(m);
  x_ref = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double t = d.z[static_cast<size_t>(i)] - z0;
    if (!(t > 0)) return std::numeric_limits<double>::infinity();
    x_ref += std::log(t);
  }
  x_ref /= static_cast<double>(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double lt = std::log(d.z[static_cast<size_t>(i)] - z0);
    const double x = lt - x_ref;
    int c = 0;
    A(i, c++) = 1.0;
    A(i, c++) = x;
    if (s.knee) A(i, c++) = std::max(0.0, lt - std::log(zb));
    if (s.gradient) A(i, c++) = 0.5 * x * x;
    y[i] = d.lp[static_cast<size_t>(i)];
  }
  coef = A.colPivHouseholderQr().solve(y);
  return (A * coef - y).squaredNorm();
}

}  // namespace

std::string ShapeSpec::name() const {
  std::string s;
  if (offset) s = "offset";
  if (knee) s += s.empty() ? "knee" : "+knee";
  if (gradient) s += s.empty() ? "gradient" : "+gradient";
  return s.empty() ? "power" : s;
}

std::vector<ShapeSpec> candidate_shapes() {
  return {{false, false, false}, {true, false, false}, {false, true, false},
          {false, false, true},  {true, true, false},  {true, false, true}};
}

double ShapeFit::predict_ln(double z_m) const {
  Eval e{spec, x_ref, spec.offset ? z0 : 0.0, zb};
  return e.ln_p(z_m, a, n, dn, g);
}
double ShapeFit::predict(double z_m) const { return std::exp(predict_ln(z_m)); }

double ShapeFit::local_exponent(double z_m) const {
  const double t = z_m - (spec.offset ? z0 : 0.0);
  if (!(t > 0)) return kNaN;
  const double x = std::log(t) - x_ref;
  double e = n;
  if (spec.knee && t > zb) e += dn;
  if (spec.gradient) e += g * x;
  return e;
}

ShapeFit fit_shape(std::span<const double> z_m, std::span<const double> p_pa, const ShapeSpec& spec,
                   const ShapeOptions& opt) {
  ShapeFit f;
  f.spec = spec;
  Data d;
  for (size_t i = 0; i < z_m.size() && i < p_pa.size(); ++i) {
    if (std::isfinite(z_m[i]) && std::isfinite(p_pa[i]) && z_m[i] > 0 && p_pa[i] > 0) {
      d.z.push_back(z_m[i]);
      d.lp.push_back(std::log(p_pa[i]));
    }
  }
  const int m = static_cast<int>(d.z.size());
  const int k = spec.num_params();
  const int side = std::max(2, opt.min_side_points);
  if (m < k + 3 || (spec.knee && m < 2 * side + 1)) {
    f.message = "too few points (" + std::to_string(m) + ") for model " + spec.name();
    return f;
  }
  d.z_min = *std::min_element(d.z.begin(), d.z.end());
  d.z_max = *std::max_element(d.z.begin(), d.z.end());
  f.z_lo = d.z_min;
  f.z_hi = d.z_max;
  f.points = m;

  // Grid of z0 in [0, z_min): z_min - d with d log-spaced over [1e-3, 1] x z_min, plus 0.
  // The offset is a seating error, so the contact lies at or after the recorded zero (z0 >= 0).
  std::vector<double> z0s = {0.0};
  if (spec.offset) {
    const int J = spec.knee || spec.gradient ? 20 : 40;  // combined models: coarser grid
    for (int j = 0; j < J; ++j) z0s.push_back(d.z_min * (1.0 - std::pow(10.0, -3.0 + 3.0 * j / J)));
  }
  double best = std::numeric_limits<double>::infinity(), best_z0 = 0, best_zb = 0, best_xr = 0;
  Eigen::VectorXd best_coef, coef;
  std::vector<double> ts(d.z.size());
  for (double z0 : z0s) {
    if (!(d.z_min - z0 > 0)) continue;
    std::vector<double> zbs = {1.0};
    if (spec.knee) {
      for (size_t i = 0; i < d.z.size(); ++i) ts[i] = d.z[i] - z0;
      std::vector<double> s = ts;
      std::sort(s.begin(), s.end());
      zbs.clear();
      const int lo = side - 1, hi = m - side - 1;  // knee between s[i] and s[i+1]
      const int count = hi - lo + 1;
      const int stride = std::max(1, count / (spec.offset ? 16 : 32));
      for (int i = lo; i <= hi; i += stride)
        zbs.push_back(std::sqrt(s[static_cast<size_t>(i)] * s[static_cast<size_t>(i) + 1]));
    }
    for (double zb : zbs) {
      double xr = 0;
      const double sse = profile_sse(d, spec, z0, zb, xr, coef);
      if (sse < best) {
        best = sse;
        best_z0 = z0;
        best_zb = zb;
        best_xr = xr;
        best_coef = coef;
      }
    }
  }
  if (!std::isfinite(best)) {
    f.message = "no feasible start for model " + spec.name();
    return f;
  }

  // LM refinement in scaled parameters: u = ln((z_min - z0)/z_max), v = ln(zb / zb_start);
  // z0 is clamped at 0, so an optimum on that bound leaves the Jacobian rank-deficient, the
  // refinement fails and the grid optimum (z0 = 0, no intervals) is kept.
  const Layout L(spec);
  Eigen::VectorXd x0(L.size);
  {
    int c = 0;
    x0[L.a] = best_coef[c++];
    x0[L.n] = best_coef[c++];
    if (spec.knee) x0[L.dn] = best_coef[c++];
    if (spec.gradient) x0[L.g] = best_coef[c++];
    if (spec.offset) x0[L.u] = std::log((d.z_min - best_z0) / d.z_max);  // finite: best_z0 < z_min
    if (spec.knee) x0[L.v] = 0.0;
  }
  const double zb_start = best_zb;
  auto unpack = [&](const Eigen::VectorXd& x, double& z0, double& zb) {
    z0 = spec.offset ? std::max(0.0, d.z_min - d.z_max * std::exp(x[L.u])) : 0.0;
    zb = spec.knee ? zb_start * std::exp(x[L.v]) : 1.0;
  };
  LsqProblem prob;
  prob.num_params = L.size;
  prob.num_residuals = m;
  prob.residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    double z0 = 0, zb = 1;
    unpack(x, z0, zb);
    Eval e{spec, best_xr, z0, zb};
    const double dn = spec.knee ? x[L.dn] : 0.0, g = spec.gradient ? x[L.g] : 0.0;
    for (int i = 0; i < m; ++i) {
      const auto u = static_cast<size_t>(i);
      r[i] = d.lp[u] - e.ln_p(d.z[u], x[L.a], x[L.n], dn, g);
    }
  };
  LsqOptions lo;
  lo.robust = opt.robust;
  if (opt.robust == Robust::cauchy) lo.robust_c = 2.385;
  const LsqResult res = solve_least_squares(prob, x0, lo);
  Eigen::VectorXd x = x0;
  Eigen::VectorXd se = Eigen::VectorXd::Constant(L.size, kNaN);
  double sse = best;
  if (res.ok && (res.sse <= best * (1 + 1e-9) || opt.robust != Robust::none)) {
    x = res.x;
    se = res.se;
    sse = res.sse;
    if (opt.robust != Robust::none)
      f.weights.assign(res.weights.data(), res.weights.data() + res.weights.size());
  } else if (!res.ok) {
    f.message = "LM refinement failed (" + res.message + "); grid optimum kept, no intervals";
  }
  double z0 = 0, zb = 1;
  unpack(x, z0, zb);
  f.x_ref = best_xr;
  f.a = x[L.a];
  f.n = x[L.n];
  f.a_se = se[L.a];
  f.n_se = se[L.n];
  if (spec.offset) {
    f.z0 = z0;
    f.z0_se = d.z_max * std::exp(x[L.u]) * se[L.u];
  }
  if (spec.knee) {
    f.dn = x[L.dn];
    f.dn_se = se[L.dn];
    f.zb = zb;
    f.zb_se = zb * se[L.v];
  }
  if (spec.gradient) {
    f.g = x[L.g];
    f.g_se = se[L.g];
  }
  // Unweighted SSE for reporting; the criteria use the (weighted) objective of the fit.
  double raw = 0;
  for (int i = 0; i < m; ++i) {
    const auto u = static_cast<size_t>(i);
    const double r = d.lp[u] - f.predict_ln(d.z[u]);
    raw += r * r;
  }
  f.sse = opt.robust == Robust::none ? raw : sse;
  f.rmse_lnp = std::sqrt(raw / m);
  f.aic = aic_from_sse(f.sse, m, k);
  f.bic = bic_from_sse(f.sse, m, k);
  f.ok = std::isfinite(f.sse);
  return f;
}

}  // namespace soilsweep::fitting::diagnose
