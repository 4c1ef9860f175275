#pragma once
// Normal slot: the paper's EEPA family (slope exponent 1.5, no surface energy, k1 from E*) without a
// branch per contact: the hysteresis is written with selects, so that a loop over contacts
// vectorises (the batched kernels). The values are those of EepaNormal for the family, bit for bit
// (kadh = 0: fA = -kadh * 0 = -0.0; a reload line through delta_prev: Dp = delta_prev^1.5 + 0).
#include <cmath>

#include "soilsweep/dem/contact/params.hpp"
#include "soilsweep/dem/contact/state.hpp"

namespace soilsweep::dem::contact {

// Whether the pair parameters belong to the family (the batched registry has kernels for it).
inline bool eepa15_family(const PairParams& p) {
  return p.n_is_15 && !(p.dgamma > 0) && p.k1_rule == K1Rule::Elastic;
}

struct Eepa15Normal {
  static constexpr int history = 2;  // Dp and delta_prev, as EepaNormal
  static NormalState force(const PairParams& p, double* h, const ContactGeom& g) {
    NormalState s;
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
    s.f = virgin ? k1 * D : (unload ? fU : (approach ? fr : fA));
    h[3] = virgin ? lD : (!unload && approach ? Dr : Dp);
    h[4] = delta;
    s.k1 = k1;
    s.dn1 = std::sqrt(delta);  // delta^(n-1)
    s.sn = p.n * k1 * s.dn1;
    return s;
  }
  static double contact_radius(const ContactGeom& g, const NormalState& /*s*/) { return std::sqrt(g.rstar * g.delta); }
};

}  // namespace soilsweep::dem::contact
