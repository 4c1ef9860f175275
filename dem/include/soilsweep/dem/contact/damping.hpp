#pragma once
// Damping slot: the normal damping coefficient c_n (PHYSICS.md 3.6), F_n,damp = -c_n v_n.
// (B) HmStiffnessDamping: the Hertz-Mindlin form 2 sqrt(5/6) |beta| sqrt(S_n m*), on the normal
// model's stiffness S_n; (A) ConstantK1Damping: 2 |beta| sqrt(m* k1) (EEPA normal models only).
#include <cmath>

#include "soilsweep/dem/contact/params.hpp"
#include "soilsweep/dem/contact/state.hpp"

namespace soilsweep::dem::contact {

// A damping model: `kind` (the setting it implements, for the kernel registry) and cn().
struct HmStiffnessDamping {
  static constexpr NormalDamping kind = NormalDamping::HmStiffness;
  static double cn(const PairParams& p, const ContactGeom& g, const NormalState& s) {
    return p.cn_coef * std::sqrt(s.sn * g.mstar);
  }
};
struct ConstantK1Damping {
  static constexpr NormalDamping kind = NormalDamping::ConstantK1;
  static double cn(const PairParams& p, const ContactGeom& g, const NormalState& s) {
    return 2.0 * p.beta_abs * std::sqrt(g.mstar * s.k1);
  }
};

// The form the pair parameters name, chosen per contact: only in the law that takes every case
// (EepaLaw, the unbatched loop); the batched kernels name their form.
struct DampingOfParams {
  static double cn(const PairParams& p, const ContactGeom& g, const NormalState& s) {
    return p.damping == NormalDamping::HmStiffness ? HmStiffnessDamping::cn(p, g, s) : ConstantK1Damping::cn(p, g, s);
  }
};

}  // namespace soilsweep::dem::contact
