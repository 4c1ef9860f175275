// The batched force loop's contact-law kernels: phase (2) of World::pair_forces_batched as one loop
// over a ContactBatch per combination of contact slots, and the registry that picks one (kernels.hpp).
#include "kernels.hpp"

#include <algorithm>
#include <cmath>

namespace soilsweep::dem {
namespace {

// One kernel per law: Law is a contact::ContactModel (its history size and its force). The loop is
// compiled into each tier's function (contact_laws, contact_laws_wide) with that tier's instructions.
template <class Law>
[[gnu::always_inline]] inline void contact_laws_loop(ContactBatch& __restrict B, const PairParams& P0, int n, double dt) {
  constexpr int H = Law::history;
  static_assert(H == 3 || H == 5, "ContactBatch holds the tangential spring and EEPA's two slots");
  const PairParams P = P0;
  for (int c = 0; c < n; ++c) {
    const double dist = std::sqrt(B.d2[c]), inv = 1.0 / dist, rs = B.ri[c] + B.rj[c];
    ContactGeom g;
    g.n = {B.dx[c] * inv, B.dy[c] * inv, B.dz[c] * inv};
    g.delta = rs - dist;
    g.ri = B.ri[c];
    g.rj = B.rj[c];
    g.rstar = B.ri[c] * B.rj[c] / rs;
    g.mstar = B.mi[c] * B.mj[c] / (B.mi[c] + B.mj[c]);
    const double ai = B.ri[c] - 0.5 * g.delta, aj = B.rj[c] - 0.5 * g.delta;
    const V3 wsum{ai * B.wix[c] + aj * B.wjx[c], ai * B.wiy[c] + aj * B.wjy[c], ai * B.wiz[c] + aj * B.wjz[c]};
    g.vrel = V3{B.vx[c], B.vy[c], B.vz[c]} - cross(wsum, g.n);
    double h[5] = {B.h[0][c], B.h[1][c], B.h[2][c], 0, 0};
    if constexpr (H == 5) h[3] = B.h[3][c], h[4] = B.h[4][c];
    V3 F;
    B.fn[c] = Law::force(P, h, g, dt, F);
    B.h[0][c] = h[0]; B.h[1][c] = h[1]; B.h[2][c] = h[2];
    if constexpr (H == 5) B.h[3][c] = h[3], B.h[4][c] = h[4];
    B.fx[c] = F.x; B.fy[c] = F.y; B.fz[c] = F.z;
    B.nx[c] = g.n.x; B.ny[c] = g.n.y; B.nz[c] = g.n.z;
    B.ai[c] = ai; B.aj[c] = aj;
    B.ovf[c] = g.delta / std::min(B.ri[c], B.rj[c]);
  }
}
template <class Law>
SOILSWEEP_BATCH_TARGET void contact_laws(ContactBatch& __restrict B, const PairParams& P0, int n, double dt) {
  contact_laws_loop<Law>(B, P0, n, dt);
}
#if SOILSWEEP_HAVE_WIDE
template <class Law>
SOILSWEEP_WIDE_TARGET void contact_laws_wide(ContactBatch& __restrict B, const PairParams& P0, int n, double dt) {
  contact_laws_loop<Law>(B, P0, n, dt);
}
#endif
// The kernel of a law in a tier.
template <class Law>
constexpr ContactLawsFn kernel_of(bool wide) {
#if SOILSWEEP_HAVE_WIDE
  if (wide) return &contact_laws_wide<Law>;
#endif
  (void)wide;
  return &contact_laws<Law>;
}

// A registry row of the EEPA family: the settings its slots implement, and its kernel, both from the
// same three sub-model types.
struct KernelRow {
  NormalDamping d;
  TangentialStiffness t;
  CoulombLimit c;
  ContactLawsFn f, wide;
};
template <class D, class T, class C>
constexpr KernelRow kernel_row() {
  using Law = contact::Eepa15Law<D, T, C>;
  return {D::kind, T::kind, C::kind, kernel_of<Law>(false), kernel_of<Law>(true)};
}

}  // namespace

// The registry: the batched kernel for a law and its pair parameters, or nullptr where the law has
// none (EEPA with n != 1.5, surface energy or a user k1: the unbatched loop, which has every case).
ContactLawsFn batched_kernel(ContactLaw law, const PairParams& p, bool wide) {
  using namespace contact;
  wide = wide && batching_wide();
  if (law == ContactLaw::HertzMindlin) return kernel_of<HertzMindlinLaw>(wide);
  if (!eepa15_family(p)) return nullptr;
  using HmD = HmStiffnessDamping;
  using K1D = ConstantK1Damping;
  using Tan = ZetaTangentStiffness;
  using Sec = ZetaSecantStiffness;
  using Mdl = MindlinStiffness;
  using Tot = TotalNormalLimit;
  using Exc = ExcludingPullOffLimit;
  static const KernelRow rows[] = {
      kernel_row<HmD, Tan, Tot>(), kernel_row<HmD, Tan, Exc>(),
      kernel_row<HmD, Sec, Tot>(), kernel_row<HmD, Sec, Exc>(),
      kernel_row<HmD, Mdl, Tot>(), kernel_row<HmD, Mdl, Exc>(),
      kernel_row<K1D, Tan, Tot>(), kernel_row<K1D, Tan, Exc>(),
      kernel_row<K1D, Sec, Tot>(), kernel_row<K1D, Sec, Exc>(),
      kernel_row<K1D, Mdl, Tot>(), kernel_row<K1D, Mdl, Exc>(),
  };
  for (const KernelRow& r : rows)
    if (r.d == p.damping && r.t == p.tangential && r.c == p.coulomb) return wide ? r.wide : r.f;
  return nullptr;
}

// Whether the batched loop runs here: an AVX2 CPU (or a build for one).
bool batching_pays() {
#if defined(__AVX2__)
  return true;
#elif defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
#else
  return false;
#endif
}

// Whether the AVX-512 tier runs here.
bool batching_wide() {
#if SOILSWEEP_HAVE_WIDE
  static const bool w = batching_pays() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  return w;
#else
  return false;
#endif
}

}  // namespace soilsweep::dem
