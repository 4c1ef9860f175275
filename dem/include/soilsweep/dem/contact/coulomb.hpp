#pragma once
// Coulomb-limit slot of the tangential model (PHYSICS.md 14#5): the normal force the friction cone
// scales with, |F_t| <= mu_s limit(F_n).
#include <algorithm>
#include <cmath>

#include "soilsweep/dem/contact/params.hpp"

namespace soilsweep::dem::contact {

// A Coulomb limit: `kind` (for the kernel registry) and limit() of the total normal force fn.
struct TotalNormalLimit {  // |F_t| <= mu |F_n|
  static constexpr CoulombLimit kind = CoulombLimit::TotalNormal;
  static double limit(const PairParams& /*p*/, double fn) { return std::abs(fn); }
};
struct ExcludingPullOffLimit {  // |F_t| <= mu max(0, F_n - f0)
  static constexpr CoulombLimit kind = CoulombLimit::ExcludingPullOff;
  static double limit(const PairParams& p, double fn) { return std::max(0.0, fn - p.f0); }
};

// The limit the pair parameters name, chosen per contact (EepaLaw, the unbatched loop only).
struct CoulombOfParams {
  static double limit(const PairParams& p, double fn) {
    return p.coulomb == CoulombLimit::TotalNormal ? TotalNormalLimit::limit(p, fn) : ExcludingPullOffLimit::limit(p, fn);
  }
};

}  // namespace soilsweep::dem::contact
