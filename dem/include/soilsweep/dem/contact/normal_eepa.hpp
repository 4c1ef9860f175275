#pragma once
// Normal slot: the EEPA hysteretic normal force, every case (PHYSICS.md 3.3-3.5: any slope exponent
// n, a user k1, surface energy). The paper's family has a branch-free form: normal_eepa15.hpp.
#include <cmath>

#include "soilsweep/dem/contact/cohesion.hpp"
#include "soilsweep/dem/contact/params.hpp"
#include "soilsweep/dem/contact/state.hpp"

namespace soilsweep::dem::contact {

// EEPA virgin loading stiffness k1 (N/m^n) for effective radius R*.
inline double eepa_k1(const PairParams& p, double rstar) {
  if (p.k1_rule == K1Rule::User) return p.k1_user;
  if (p.n_is_15) return (4.0 / 3.0) * p.e_star * std::sqrt(rstar);
  if (p.n == 1.0) return 2.0 * p.e_star * rstar;
  return (4.0 / 3.0) * p.e_star * std::pow(rstar, 2.0 - p.n);
}
inline double eepa_pow_n(const PairParams& p, double d) { return p.n_is_15 ? d * std::sqrt(d) : std::pow(d, p.n); }

// EEPA hysteretic part f_hys (without f0 and damping) for overlap delta > 0, updating the
// history Dp and delta_prev (PHYSICS.md 3.3 and 3.5).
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

// History: Dp (= delta_p^n) and delta_prev after the tangential spring's three.
struct EepaNormal {
  static constexpr int history = 2;
  static NormalState force(const PairParams& p, double* h, const ContactGeom& g) {
    NormalState s;
    s.k1 = eepa_k1(p, g.rstar);
    s.f = eepa_hysteretic(p, g.delta, s.k1, g.ri, g.rj, h[3], h[4]);
    s.dn1 = p.n_is_15 ? std::sqrt(g.delta) : std::pow(g.delta, p.n - 1.0);  // delta^(n-1)
    s.sn = p.n * s.k1 * s.dn1;
    return s;
  }
  static double contact_radius(const ContactGeom& g, const NormalState& /*s*/) { return std::sqrt(g.rstar * g.delta); }
};

}  // namespace soilsweep::dem::contact
