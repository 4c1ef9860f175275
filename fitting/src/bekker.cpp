// Bekker p = (kc/b + kphi) z^n: joint fit over plate sizes with a shared n, ill-posedness verdict.
#include "soilsweep/fitting/bekker.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "detail.hpp"

namespace soilsweep::fitting {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

struct Plate {
  double b = 0;  // radius, m
  detail::Points pts;
};

}  // namespace

double plate_system_condition_number(std::span<const double> radii_m) {
  if (radii_m.size() < 2) return INFINITY;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(radii_m.size()), 2);
  for (size_t i = 0; i < radii_m.size(); ++i) {
    a(static_cast<Eigen::Index>(i), 0) = 1.0 / radii_m[i];
    a(static_cast<Eigen::Index>(i), 1) = 1.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a);
  const auto& s = svd.singularValues();
  return s[1] > 0 ? s[0] / s[1] : INFINITY;
}

double BekkerFit::predict(double diameter_m, double z_m) const {
  if (!ok || !(z_m > 0)) return 0.0;
  return (kc.value / (diameter_m / 2) + kphi.value) * std::pow(z_m, n.value);
}

BekkerFit fit_bekker(std::span<const PlateCurve> curves, const FitOptions& opt) {
  BekkerFit out;
  out.fit.model = "bekker";
  // Pool curves by diameter.
  std::vector<Plate> plates;
  for (const auto& c : curves) {
    if (!(c.diameter_m > 0)) {
      out.message = "a curve has no plate diameter";
      return out;
    }
    if (!c.trial.empty() && c.trial.size() != c.z_m.size()) {
      out.message = "PlateCurve::trial must hold one id per point";
      return out;
    }
    detail::Points pts = detail::select_window(c.z_m, c.p_pa, opt.z_min_m, opt.z_max_m, c.trial);
    if (opt.errors == ErrorModel::relative) pts = detail::positive_only(pts);
    Plate* pl = nullptr;
    for (auto& p : plates)
      if (std::abs(2 * p.b - c.diameter_m) < 1e-9) pl = &p;
    if (!pl) {
      plates.push_back(Plate{c.diameter_m / 2, {}});
      pl = &plates.back();
    }
    pl->pts.z.insert(pl->pts.z.end(), pts.z.begin(), pts.z.end());
    pl->pts.p.insert(pl->pts.p.end(), pts.p.begin(), pts.p.end());
    pl->pts.g.insert(pl->pts.g.end(), pts.g.begin(), pts.g.end());
  }
  std::erase_if(plates, [](const Plate& p) { return p.pts.size() < 2; });
  if (plates.size() < 2) {
    out.message = "Bekker needs curves of at least two plate sizes (with >= 2 points each); found " +
                  std::to_string(plates.size());
    return out;
  }
  for (const auto& p : plates) out.plate_radii_m.push_back(p.b);
  out.condition_number = plate_system_condition_number(out.plate_radii_m);

  // Flatten: point i belongs to plate g[i].
  std::vector<double> z, p, inv_b;
  std::vector<int> groups;
  bool clustered = true;
  double ln_zr = 0, pmax = 0, bbar = 0;
  for (const auto& pl : plates) {
    bbar += pl.b / static_cast<double>(plates.size());
    for (size_t i = 0; i < pl.pts.size(); ++i) {
      z.push_back(pl.pts.z[i]);
      p.push_back(pl.pts.p[i]);
      inv_b.push_back(1.0 / pl.b);
      if (pl.pts.g.size() == pl.pts.size()) groups.push_back(pl.pts.g[i]);
      else clustered = false;
      ln_zr += std::log(pl.pts.z[i]);
      pmax = std::max(pmax, std::abs(pl.pts.p[i]));
    }
  }
  const int m = static_cast<int>(z.size());
  ln_zr /= m;
  const double zr = std::exp(ln_zr);
  // Start: log-log fit with one intercept per plate and a shared slope n, then kc, kphi from
  // the linear plate system k_i = kc/b_i + kphi.
  const int np = static_cast<int>(plates.size());
  std::vector<double> lx, ly;
  std::vector<int> gi;
  {
    int g = 0;
    for (const auto& pl : plates) {
      for (size_t i = 0; i < pl.pts.size(); ++i)
        if (pl.pts.p[i] > 0) {
          lx.push_back(std::log(pl.pts.z[i]) - ln_zr);
          ly.push_back(std::log(pl.pts.p[i]));
          gi.push_back(g);
        }
      ++g;
    }
  }
  if (static_cast<int>(lx.size()) < np + 1) {
    out.message = "too few points with positive pressure for the log-log start";
    return out;
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(lx.size()), np + 1);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(lx.size()));
  for (size_t i = 0; i < lx.size(); ++i) {
    a(static_cast<Eigen::Index>(i), gi[i]) = 1;
    a(static_cast<Eigen::Index>(i), np) = lx[i];
    rhs[static_cast<Eigen::Index>(i)] = ly[i];
  }
  const Eigen::VectorXd s0 = a.colPivHouseholderQr().solve(rhs);
  Eigen::MatrixXd pa(np, 2);
  Eigen::VectorXd pk(np);  // pressure at zr per plate
  for (int g = 0; g < np; ++g) {
    pa(g, 0) = 1.0 / plates[static_cast<size_t>(g)].b;
    pa(g, 1) = 1.0;
    pk[g] = std::exp(s0[g]);
  }
  const Eigen::Vector2d ck = pa.colPivHouseholderQr().solve(pk);  // kc zr^n, kphi zr^n
  const double P = pk.mean();
  // Scaled parameters: kc zr^n = x0 P bbar, kphi zr^n = x1 P, n = x2.
  Eigen::Vector3d x0(ck[0] / (P * bbar), ck[1] / P, s0[np]);
  const double scale = pmax > 0 ? pmax : 1.0;
  const bool rel = opt.errors == ErrorModel::relative;
  std::vector<double> lz(z.size());
  for (size_t i = 0; i < z.size(); ++i) lz[i] = std::log(z[i]) - ln_zr;

  LsqProblem prob;
  prob.num_params = 3;
  prob.num_residuals = m;
  if (clustered) prob.clusters = groups;
  prob.residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r) {
    for (int i = 0; i < m; ++i) {
      const auto u = static_cast<size_t>(i);
      const double fac = P * (x[0] * bbar * inv_b[u] + x[1]);
      r[i] = rel ? (fac > 0 ? std::log(p[u]) - std::log(fac) - x[2] * lz[u] : NAN)
                 : (p[u] - fac * std::exp(x[2] * lz[u])) / scale;
    }
  };
  prob.jacobian = [&](const Eigen::VectorXd& x, Eigen::MatrixXd& j) {
    for (int i = 0; i < m; ++i) {
      const auto u = static_cast<size_t>(i);
      const double fac = P * (x[0] * bbar * inv_b[u] + x[1]);
      if (rel) {
        j(i, 0) = -P * bbar * inv_b[u] / fac;
        j(i, 1) = -P / fac;
        j(i, 2) = -lz[u];
      } else {
        const double e = std::exp(x[2] * lz[u]) / scale;
        j(i, 0) = -P * bbar * inv_b[u] * e;
        j(i, 1) = -P * e;
        j(i, 2) = -fac * e * lz[u];
      }
    }
  };
  LsqOptions lo;
  lo.robust = opt.robust;
  lo.confidence = opt.confidence;
  const LsqResult r = solve_least_squares(prob, x0, lo);
  if (!r.ok) {
    out.message = r.message;
    return out;
  }
  const double n = r.x[2];
  const double zr_n = std::pow(zr, -n);
  const double kc = r.x[0] * P * bbar * zr_n, kphi = r.x[1] * P * zr_n;
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G(0, 0) = P * bbar * zr_n;
  G(0, 2) = -ln_zr * kc;
  G(1, 1) = P * zr_n;
  G(1, 2) = -ln_zr * kphi;
  G(2, 2) = 1;
  const Eigen::Matrix3d cov = G * r.cov * G.transpose();
  const double t = r.t_quantile;
  out.kc = detail::sym_param("kc", "N/m^(n+1)", kc, std::sqrt(cov(0, 0)), t);
  out.kphi = detail::sym_param("kphi", "N/m^(n+2)", kphi, std::sqrt(cov(1, 1)), t);
  out.n = detail::sym_param("n", "1", n, std::sqrt(cov(2, 2)), t);
  out.fit.params = {out.kc, out.kphi, out.n};
  std::vector<double> yhat(z.size());
  for (size_t i = 0; i < z.size(); ++i) yhat[i] = (kc * inv_b[i] + kphi) * std::pow(z[i], n);
  detail::fill_goodness(out.fit, r, p, yhat, 3);
  out.fit.z_min_m = *std::min_element(z.begin(), z.end());
  out.fit.z_max_m = *std::max_element(z.begin(), z.end());
  out.fit.ok = true;
  out.ok = true;

  set_bekker_verdict(out);
  return out;
}

void set_bekker_verdict(BekkerFit& out) {
  std::vector<std::string> why;
  if (out.kc.value < 0) why.push_back(fmt("kc < 0 (%.4g kN/m^(n+1))", out.kc.value / 1e3));
  if (out.kphi.value < 0) why.push_back(fmt("kphi < 0 (%.4g kN/m^(n+2))", out.kphi.value / 1e3));
  if (out.kc.straddles_zero())
    why.push_back(fmt("the 95%% interval of kc [%.4g, %.4g] kN/m^(n+1) straddles zero", out.kc.lo / 1e3, out.kc.hi / 1e3));
  if (out.kphi.straddles_zero())
    why.push_back(fmt("the 95%% interval of kphi [%.4g, %.4g] kN/m^(n+2) straddles zero", out.kphi.lo / 1e3, out.kphi.hi / 1e3));
  const double bmin = *std::min_element(out.plate_radii_m.begin(), out.plate_radii_m.end());
  const double bmax = *std::max_element(out.plate_radii_m.begin(), out.plate_radii_m.end());
  const std::string plates_txt = fmt("plate radii %.4g to %.4g m, plate-system condition number %.0f",
                                     bmin, bmax, out.condition_number);
  out.ill_posed = !why.empty();
  if (out.ill_posed) {
    out.reason = "ill-posed: ";
    for (size_t i = 0; i < why.size(); ++i) out.reason += (i ? "; " : "") + why[i];
    out.reason += " (" + plates_txt + "); kc and kphi are not meaningful as soil properties";
  } else {
    out.reason = "well-posed: kc and kphi positive with intervals clear of zero (" + plates_txt + ")";
  }
}

}  // namespace soilsweep::fitting
