#pragma once
// Contact laws as inline kernels, picked once per force loop by a template parameter (no virtual
// call per contact). Slots (STYLE.md habit 3): normal elastic/plastic part, normal damping,
// tangential spring with Coulomb limit, rolling (returned |F_n| feeds the rolling torque).
// Formulas: PHYSICS.md 3 (EEPA), 4 (tangential), 5 (rolling), 6 (Hertz-Mindlin).
#include <cmath>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/vecmath.hpp"

namespace soilsweep::dem {

// Interaction parameters of one material pair (particle-particle or particle-wall), computed
// once before the first step.
struct PairParams {
  double e_star = 0;       // Pa, 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double g_star = 0;       // Pa, 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j
  double beta_abs = 0;     // |ln e| / sqrt(ln^2 e + pi^2)
  double mu_s = 0, mu_r = 0;
  // derived for Hertz-Mindlin: c_n = cn_coef sqrt(S_n m*), c_t = ct_over_cn c_n
  double cn_coef = 0;      // 2 sqrt(5/6) |beta|
  double ct_over_cn = 0;   // sqrt(S_t / S_n) = sqrt(4 G*/E*)
  // EEPA
  double f0 = 0, lambda_p = 0, k2_over_k1 = 1, n = 1.5, chi = 1.5, zeta = 2.0 / 3.0, dgamma = 0;
  bool n_is_15 = true;
  K1Rule k1_rule = K1Rule::Elastic;
  double k1_user = 0;
  NormalDamping damping = NormalDamping::HmStiffness;
  TangentialStiffness tangential = TangentialStiffness::ZetaTangent;
  CoulombLimit coulomb = CoulombLimit::TotalNormal;
  DeltaMinCap cap = DeltaMinCap::SelfConsistent;
};

// Particle-particle parameters. Different materials: restitution, frictions and the EEPA
// numbers are averaged, the choices (enums) come from `a`.
PairParams make_pair_params(const Material& a, const Material& b);
// Particle-wall parameters: elastic constants of the wall material, interaction values from the
// wall material or (same_as_particles) from the particle material.
PairParams make_wall_params(const Material& p, const WallMaterial& w);

// History slots per contact: tangential spring xi[3]; EEPA adds Dp (= delta_p^n) and delta_prev.
template <ContactLaw L>
constexpr int history_size() {
  return L == ContactLaw::Eepa ? 5 : 3;
}

// EEPA virgin loading stiffness k1 (N/m^n) for effective radius R*.
inline double eepa_k1(const PairParams& p, double rstar) {
  if (p.k1_rule == K1Rule::User) return p.k1_user;
  if (p.n_is_15) return (4.0 / 3.0) * p.e_star * std::sqrt(rstar);
  if (p.n == 1.0) return 2.0 * p.e_star * rstar;
  return (4.0 / 3.0) * p.e_star * std::pow(rstar, 2.0 - p.n);
}
inline double eepa_pow_n(const PairParams& p, double d) { return p.n_is_15 ? d * std::sqrt(d) : std::pow(d, p.n); }

// Adhesive-branch stiffness k_adh(Dp) (PHYSICS.md 3.4). rj = 0 means a wall.
inline double eepa_kadh(const PairParams& p, double k2, double Dp, double ri, double rj) {
  if (p.dgamma <= 0 || Dp <= 0) return 0;
  const double dp = std::pow(Dp, 1.0 / p.n);
  double a;
  if (rj > 0) {
    const double d = ri + rj - dp;
    const double t = 4 * d * d * ri * ri - (d * d - rj * rj + ri * ri) * (d * d - rj * rj + ri * ri);
    a = t > 0 ? std::sqrt(t) / (2 * d) : 0;
  } else {
    a = std::sqrt(std::max(0.0, 2 * ri * dp - dp * dp));
  }
  double dF = 1.5 * M_PI * p.dgamma * a, dmin;
  if (dF > 0.5 * k2 * Dp) {
    dF = 0.5 * k2 * Dp;
    dmin = p.cap == DeltaMinCap::SelfConsistent ? std::pow(0.5, 1.0 / p.n) * dp : 0.5 * dp;
  } else {
    dmin = std::pow(Dp - dF / k2, 1.0 / p.n);
  }
  return dmin > 0 ? dF / std::pow(dmin, p.chi) : 0;
}

// EEPA hysteretic part f_hys (without f0 and damping) for overlap delta > 0, updating the
// history Dp and delta_prev (PHYSICS.md 3.3 and 3.5). Exposed for the prescribed-overlap test.
inline double eepa_hysteretic(const PairParams& p, double delta, double k1, double ri, double rj, double& Dp,
                              double& dprev) {
  const double D = eepa_pow_n(p, delta);
  double f;
  if (p.lambda_p * D >= Dp) {  // virgin loading (delta >= delta_max)
    Dp = p.lambda_p * D;
    f = k1 * D;
  } else {
    const double k2 = k1 * p.k2_over_k1;
    double kadh = eepa_kadh(p, k2, Dp, ri, rj);
    const double dchi = kadh > 0 ? std::pow(delta, p.chi) : 0.0;
    double fU = k2 * (D - Dp), fA = -kadh * dchi;
    if (fU > fA) {
      f = fU;
    } else if (delta > dprev) {  // re-approach on the adhesive branch: new reload line through delta_prev
      Dp = eepa_pow_n(p, dprev) + (kadh > 0 ? kadh / k2 * std::pow(dprev, p.chi) : 0.0);
      kadh = eepa_kadh(p, k2, Dp, ri, rj);
      fU = k2 * (D - Dp);
      fA = -kadh * (kadh > 0 ? std::pow(delta, p.chi) : 0.0);
      f = fU > fA ? fU : fA;
    } else {
      f = fA;
    }
  }
  dprev = delta;
  return f;
}

// Geometry of one contact: unit normal n pointing from j (or the wall) to i, overlap delta > 0,
// effective radius and mass, relative velocity of i with respect to j at the contact point.
struct ContactGeom {
  V3 n;
  double delta, rstar, mstar, ri, rj;  // rj = 0 for a wall
  V3 vrel;
};

// The tangential spring with its Coulomb limit and the total force, shared by every normal law:
// integrate, project into the current tangent plane, cap on the cone (PHYSICS.md 4). Written with
// selects (each value that of the if/else it replaced) so that a loop over contacts vectorises.
inline void tangential_and_total(const PairParams& p, double* h, const ContactGeom& g, V3 vt, double kt, double ct,
                                 double fn, double fn_limit, double dt, V3& F) {
  V3 xi{h[0] + vt.x * dt, h[1] + vt.y * dt, h[2] + vt.z * dt};
  xi -= dot(xi, g.n) * g.n;
  V3 ft = -kt * xi;
  const double ft2 = dot(ft, ft), lim = p.mu_s * fn_limit;
  // sliding: on the Coulomb cone, no damping, spring kept on the cone
  const bool slide = ft2 > lim * lim;
  const double s = slide ? lim / std::sqrt(ft2) : 1.0;
  const V3 fs = s * ft, fd = ft - ct * vt;
  ft = {slide ? fs.x : fd.x, slide ? fs.y : fd.y, slide ? fs.z : fd.z};
  h[0] = slide ? s * xi.x : xi.x;
  h[1] = slide ? s * xi.y : xi.y;
  h[2] = slide ? s * xi.z : xi.z;
  F = fn * g.n + ft;
}

// The paper's EEPA family (slope exponent 1.5, no surface energy, k1 from E*): the sub-models are
// compile-time slots (damping Dm, tangential stiffness Tg, Coulomb limit Cl) and the hysteresis is
// written with selects, so there is no branch per contact and a loop over contacts vectorises. The
// values are those of eepa_hysteretic + contact_force<Eepa> for the family, bit for bit (kadh = 0:
// fA = -kadh * 0 = -0.0; a reload line through delta_prev: Dp = delta_prev^1.5 + 0).
inline bool eepa15_family(const PairParams& p) {
  return p.n_is_15 && !(p.dgamma > 0) && p.k1_rule == K1Rule::Elastic;
}
template <NormalDamping Dm, TangentialStiffness Tg, CoulombLimit Cl>
inline double contact_force_eepa15(const PairParams& p, double* h, const ContactGeom& g, double dt, V3& F) {
  const double vn = dot(g.vrel, g.n);
  const V3 vt = g.vrel - vn * g.n;
  const double k1 = (4.0 / 3.0) * p.e_star * std::sqrt(g.rstar);
  const double delta = g.delta, Dp = h[3], dprev = h[4];
  const double D = delta * std::sqrt(delta), lD = p.lambda_p * D;
  const bool virgin = lD >= Dp;                 // virgin loading (delta >= delta_max)
  const double k2 = k1 * p.k2_over_k1, fA = -0.0;
  const double fU = k2 * (D - Dp);
  const bool unload = fU > fA, approach = delta > dprev;
  const double Dr = dprev * std::sqrt(dprev) + 0.0;  // re-approach: a new reload line through delta_prev
  const double fUr = k2 * (D - Dr);
  const double fr = fUr > fA ? fUr : fA;
  const double fh = virgin ? k1 * D : (unload ? fU : (approach ? fr : fA));
  h[3] = virgin ? lD : (!unload && approach ? Dr : Dp);
  h[4] = delta;
  const double dn1 = std::sqrt(delta);  // delta^(n-1)
  const double sn = p.n * k1 * dn1;
  double cn;
  if constexpr (Dm == NormalDamping::HmStiffness) cn = p.cn_coef * std::sqrt(sn * g.mstar);
  else cn = 2.0 * p.beta_abs * std::sqrt(g.mstar * k1);
  const double fn = p.f0 + fh - cn * vn;
  double kt;
  if constexpr (Tg == TangentialStiffness::ZetaTangent) kt = p.zeta * sn;
  else if constexpr (Tg == TangentialStiffness::ZetaSecant) kt = p.zeta * k1 * dn1;
  else kt = 8.0 * p.g_star * std::sqrt(g.rstar * g.delta);
  const double ct = p.cn_coef * std::sqrt(kt * g.mstar);
  double fn_limit;
  if constexpr (Cl == CoulombLimit::TotalNormal) fn_limit = std::abs(fn);
  else fn_limit = std::max(0.0, fn - p.f0);
  tangential_and_total(p, h, g, vt, kt, ct, fn, fn_limit, dt, F);
  return std::abs(fn);
}

// Force on i (F on j is -F). Updates the history h (history_size<L>() doubles). Returns |F_n|
// (elastic/plastic + damping, including f0) for the rolling torque.
template <ContactLaw L>
inline double contact_force(const PairParams& p, double* h, const ContactGeom& g, double dt, V3& F) {
  const double vn = dot(g.vrel, g.n);
  const V3 vt = g.vrel - vn * g.n;
  double fn, kt, ct, fn_limit;
  if constexpr (L == ContactLaw::HertzMindlin) {
    const double srd = std::sqrt(g.rstar * g.delta);
    const double sn = 2.0 * p.e_star * srd;  // S_n
    const double cn = p.cn_coef * std::sqrt(sn * g.mstar);
    fn = (2.0 / 3.0) * sn * g.delta - cn * vn;  // (4/3) E* sqrt(R* d) d
    kt = 8.0 * p.g_star * srd;
    ct = p.ct_over_cn * cn;
    fn_limit = std::abs(fn);
  } else {
    const double k1 = eepa_k1(p, g.rstar);
    const double fh = eepa_hysteretic(p, g.delta, k1, g.ri, g.rj, h[3], h[4]);
    const double dn1 = p.n_is_15 ? std::sqrt(g.delta) : std::pow(g.delta, p.n - 1.0);  // delta^(n-1)
    const double sn = p.n * k1 * dn1;
    const double cn = p.damping == NormalDamping::HmStiffness ? p.cn_coef * std::sqrt(sn * g.mstar)
                                                              : 2.0 * p.beta_abs * std::sqrt(g.mstar * k1);
    fn = p.f0 + fh - cn * vn;
    switch (p.tangential) {
      case TangentialStiffness::ZetaTangent: kt = p.zeta * sn; break;
      case TangentialStiffness::ZetaSecant: kt = p.zeta * k1 * dn1; break;
      default: kt = 8.0 * p.g_star * std::sqrt(g.rstar * g.delta); break;
    }
    ct = p.cn_coef * std::sqrt(kt * g.mstar);
    fn_limit = p.coulomb == CoulombLimit::TotalNormal ? std::abs(fn) : std::max(0.0, fn - p.f0);
  }
  tangential_and_total(p, h, g, vt, kt, ct, fn, fn_limit, dt, F);
  return std::abs(fn);
}

}  // namespace soilsweep::dem
