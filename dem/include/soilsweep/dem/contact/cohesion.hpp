#pragma once
// Cohesion slot: the EEPA adhesion parts (PHYSICS.md 3.2, 3.4). The constant pull-off force f0 is
// added to the normal force (PullOffForce; NoCohesion for Hertz-Mindlin); the surface-energy part is
// the adhesive branch's stiffness k_adh of the EEPA hysteresis (eepa_kadh, used by EepaNormal).
#include <algorithm>
#include <cmath>

#include "soilsweep/dem/contact/params.hpp"

namespace soilsweep::dem::contact {

// A cohesion model: total() adds its constant part to the normal model's force f.
struct NoCohesion {
  static double total(const PairParams& /*p*/, double f) { return f; }
};
struct PullOffForce {
  static double total(const PairParams& p, double f) { return p.f0 + f; }
};

// Adhesive-branch stiffness k_adh(Dp) from the surface energy (PHYSICS.md 3.4), for the EEPA
// hysteresis with Dp = delta_p^n. rj = 0 means a wall. 0 without surface energy.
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

}  // namespace soilsweep::dem::contact
