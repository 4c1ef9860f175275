#pragma once
// Tangential slot (PHYSICS.md 4, 14#4): the stiffness k_t of the tangential spring, its damping c_t,
// and the spring itself with its Coulomb cap (the limit is the coulomb.hpp slot). History: the
// spring xi (3 doubles, the first of every contact's history).
#include <cmath>

#include "soilsweep/dem/contact/params.hpp"
#include "soilsweep/dem/contact/state.hpp"

namespace soilsweep::dem::contact {

inline constexpr int kTangentialHistory = 3;

// A tangential stiffness: `kind` (for the kernel registry) and kt() from the normal model N's state.
struct ZetaTangentStiffness {  // zeta S_n = zeta n k1 delta^(n-1)
  static constexpr TangentialStiffness kind = TangentialStiffness::ZetaTangent;
  template <class N>
  static double kt(const PairParams& p, const ContactGeom& /*g*/, const NormalState& s) { return p.zeta * s.sn; }
};
struct ZetaSecantStiffness {  // zeta k1 delta^(n-1)
  static constexpr TangentialStiffness kind = TangentialStiffness::ZetaSecant;
  template <class N>
  static double kt(const PairParams& p, const ContactGeom& /*g*/, const NormalState& s) {
    return p.zeta * s.k1 * s.dn1;
  }
};
struct MindlinStiffness {  // 8 G* sqrt(R* delta) (zeta ignored)
  static constexpr TangentialStiffness kind = TangentialStiffness::Mindlin;
  template <class N>
  static double kt(const PairParams& p, const ContactGeom& g, const NormalState& s) {
    return 8.0 * p.g_star * N::contact_radius(g, s);
  }
};
// The stiffness the pair parameters name, chosen per contact (EepaLaw, the unbatched loop only).
struct StiffnessOfParams {
  template <class N>
  static double kt(const PairParams& p, const ContactGeom& g, const NormalState& s) {
    switch (p.tangential) {
      case TangentialStiffness::ZetaTangent: return ZetaTangentStiffness::kt<N>(p, g, s);
      case TangentialStiffness::ZetaSecant: return ZetaSecantStiffness::kt<N>(p, g, s);
      default: return MindlinStiffness::kt<N>(p, g, s);
    }
  }
};

// A tangential damping: ct() from k_t and the normal damping coefficient c_n.
struct ScaledNormalDamping {  // Hertz-Mindlin: c_t = sqrt(S_t / S_n) c_n
  static double ct(const PairParams& p, const ContactGeom& /*g*/, double /*kt*/, double cn) { return p.ct_over_cn * cn; }
};
struct StiffnessDamping {  // EEPA: c_t = 2 sqrt(5/6) |beta| sqrt(k_t m*)
  static double ct(const PairParams& p, const ContactGeom& g, double kt, double /*cn*/) {
    return p.cn_coef * std::sqrt(kt * g.mstar);
  }
};

// The tangential spring with its Coulomb limit and the total force, shared by every law:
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

}  // namespace soilsweep::dem::contact
