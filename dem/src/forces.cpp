// The force loops. With one material and a law of the batched registry (Hertz-Mindlin; EEPA at
// n = 1.5 without surface energy: every preset) on an AVX2 CPU, pair_forces_batched runs the contact
// laws as one vectorised loop per block of rows, with the same results bit for bit (on an AVX-512 CPU
// its distance tests, 8 entries per operation, and its kernels in the wide tier: kernels.hpp); otherwise
// pair_forces. One instantiation per (law, periodic, rolling) is chosen once per step; the
// loops run over a fixed partition of the spheres per thread (contiguous rows, balanced by
// entries); a thread writes only its own spheres' accumulators and buffers what it owes a later
// thread's sphere, applied by the owner in thread and entry order: results are bit-identical for
// a fixed thread count (no atomics on floats). The distance test reads the 32-byte SpherePos of
// both sides; only a touching pair reads the SphereKin records and the materials.
#include <omp.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <type_traits>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "batch_wide.hpp"
#include "contact/kernels.hpp"

namespace soilsweep::dem {
namespace {

// A sphere's kinematic record for the arithmetic: the record itself in double, a widened copy of a float
// one (mixed precision: all arithmetic in double, none in float).
template <class S>
inline decltype(auto) widened(const SphereKinT<S>& k) {
  if constexpr (std::is_same_v<S, double>) return (k);
  else return SphereKin::from(k);
}

// Contact of a sphere (centre x, radius r) with a geometry: overlap (> 0 when touching), unit
// normal n towards the sphere, contact point c.
inline double wall_contact(const Geometry& G, V3 x, double r, V3& n, V3& c) {
  double delta;
  if (G.kind == Geometry::Kind::Plane) {
    const double hgt = dot(x - G.point, G.normal);
    delta = r - hgt;
    n = G.normal;
    c = x - hgt * n;
  } else {
    const V3 d = x - G.point;
    const double z = dot(d, G.normal);
    const V3 rho = d - z * G.normal;
    const double rr = norm(rho), ht = 0.5 * G.thickness;
    const V3 rhat = rr > 0 ? rho * (1.0 / rr) : V3{};
    const double zc = std::clamp(z, -ht, ht), rc = std::min(rr, G.radius);
    c = G.point + zc * G.normal + rc * rhat;
    const V3 e = x - c;
    const double dd = norm(e);
    if (dd > 0) {
      n = e * (1.0 / dd);
      delta = r - dd;
    } else {  // centre inside the solid: push out through the nearest face
      const double dface = ht - std::abs(z), dside = G.radius - rr;
      if (dface <= dside) {
        n = (z >= 0 ? 1.0 : -1.0) * G.normal;
        c = x + dface * n;
        delta = r + dface;
      } else {
        n = rhat;
        c = x + dside * n;
        delta = r + dside;
      }
    }
  }
  return delta;
}

}  // namespace


// The distance test of pair-list entry k (spheres a and b, periodic image shifts shx/shy): the
// separation vector a - b, its square, and whether they touch. The list arrays come as local
// pointers: a flag store through World's vector would be a char store that may alias anything, and
// make the compiler reload every vector's data pointer after it.
template <bool Periodic>
[[gnu::always_inline]] inline bool separation(const SpherePos& a, const SpherePos& b, int k, const double* shx,
                                              const double* shy, const std::uint8_t* __restrict img, double& dx,
                                              double& dy, double& dz, double& d2) {
  dx = a.x - b.x;
  dy = a.y - b.y;
  dz = a.z - b.z;
  if constexpr (Periodic) {
    const int c = img[k];
    dx -= shx[c];
    dy -= shy[c];
  }
  d2 = dx * dx + dy * dy + dz * dz;
  const double rs = a.r + b.r;
  return !(d2 >= rs * rs);
}
// Entry k's contact flag set to `touch`; a contact that was active and ends, ends with its history
// (PHYSICS.md 3.5, 14#9). No branch on `touch` itself (the batched loop's distance phase relies on it).
template <int H, class HT>
[[gnu::always_inline]] inline void set_contact(std::uint8_t* __restrict act, HT* __restrict ph, std::size_t k, bool touch) {
  if (act[k] && !touch) {
    HT* h = ph + k * H;
    for (int q = 0; q < H; ++q) h[q] = 0;
  }
  act[k] = touch;
}

inline void World::RemoteBuffer::push(std::int64_t j, double fx, double fy, double fz, double tx, double ty, double tz,
                                      double mroll) {
  if (n_ == store_.size()) store_.resize(std::max<std::size_t>(1024, 2 * store_.size()));
  Remote* r = store_.data() + n_++;
#if defined(__SSE2__)
  // four 16-byte streaming stores fill the record's line (the values as a plain store would leave them)
  double* d = &r->fx;
  _mm_stream_si128(reinterpret_cast<__m128i*>(r), _mm_set_epi64x(std::bit_cast<std::int64_t>(fx), j));
  _mm_stream_pd(d + 1, _mm_set_pd(fz, fy));
  _mm_stream_pd(d + 3, _mm_set_pd(ty, tx));
  _mm_stream_pd(d + 5, _mm_set_pd(mroll, tz));
#else
  *r = {j, fx, fy, fz, tx, ty, tz, mroll};
#endif
}

// One contact's force and torques added to its row's sums and to sphere j (this thread's) or to the
// thread's buffer (a later thread's j): the additions of both force loops, in this order.
// The rolling slot (contact/rolling.hpp): |tau| = mu_r |F_n| |c - X| on each body (direction in the
// gather); the levers c - X of sphere i (centre i1 side) and j.
inline void rolling_torques(const V3& oa, const V3& ob, const V3& n, double ai, double aj, double mu_r, double fn,
                            double& mri, double& mrj) {
  using contact::StandardRolling;
  mri = StandardRolling::torque(mu_r, fn, V3{oa.x - ai * n.x, oa.y - ai * n.y, oa.z - ai * n.z});
  mrj = StandardRolling::torque(mu_r, fn, V3{ob.x + aj * n.x, ob.y + aj * n.y, ob.z + aj * n.z});
}

template <bool Rolling, class S>
inline void World::add_pair(RowSums& r, int j, int i1, const V3& n, const V3& F, double ai, double aj, double mri,
                            double mrj, RemoteBuffer& remote) {
  const V3 nxF = cross(n, F);
  r.fx += F.x; r.fy += F.y; r.fz += F.z;
  r.tx -= ai * nxF.x; r.ty -= ai * nxF.y; r.tz -= ai * nxF.z;
  if constexpr (Rolling) r.mr += mri;
  else mrj = 0;
  if (j < i1) {  // j is this thread's
    SphereAccT<S>& B = acc_.data<S>()[j];
    B.fx -= F.x; B.fy -= F.y; B.fz -= F.z;
    B.tx -= aj * nxF.x; B.ty -= aj * nxF.y; B.tz -= aj * nxF.z;
    if constexpr (Rolling) accm_[static_cast<std::size_t>(j)] += mrj;
  } else {
    remote.push(j, F.x, F.y, F.z, aj * nxF.x, aj * nxF.y, aj * nxF.z, mrj);
  }
}
template <bool Rolling, class S>
inline void World::end_row(const RowSums& r, int i) {
  SphereAccT<S>& A = acc_.data<S>()[i];
  A.fx += r.fx; A.fy += r.fy; A.fz += r.fz; A.tx += r.tx; A.ty += r.ty; A.tz += r.tz;
  if constexpr (Rolling) accm_[static_cast<std::size_t>(i)] += r.mr;
}

template <ContactLaw L, bool Periodic, bool Rolling, class HT>
void World::pair_forces(int tid) {
  constexpr int H = history_size<L>();
  SphereAccT<HT>* acc = acc_.data<HT>();
  RemoteBuffer& remote = remote_[static_cast<std::size_t>(tid)];
  remote.clear();
  const SpherePos* pos = pos_.data();
  const SphereKinT<HT>* kin = kin_.data<HT>();
  const std::uint8_t* smat = smat_.data();
  const int* pj = pj_.data();
  HT* ph = ph_.data<HT>();
  const PairParams* pp = pp_.data();
  const std::size_t nm = mats_.size();
  const double dt = s_.dt;
  double shx[25], shy[25];
  for (int c = 0; c < 25; ++c) {
    shx[c] = (c % 5 - 2) * s_.period_x;
    shy[c] = (c / 5 - 2) * s_.period_y;
  }
  std::uint8_t* __restrict act = pact_.data();
  const std::uint8_t* __restrict img = pimg_.data();
  double maxov = 0;
  int maxs = -1;
  std::int64_t ncont = 0;
  constexpr int kPrefetch = 6;
  const int np = std::max(1, row_.empty() ? 1 : row_.back());
  const int i0 = row_split_[static_cast<std::size_t>(tid)], i1 = row_split_[static_cast<std::size_t>(tid) + 1];
  for (int i = i0; i < i1; ++i) {
    const SpherePos& a = pos[i];
    const auto& ka = widened(kin[i]);
    const PairParams* pa = pp + static_cast<std::size_t>(smat[i]) * nm;
    RowSums sums;
    const int k1 = row_[static_cast<std::size_t>(i) + 1];
    for (int k = row_[static_cast<std::size_t>(i)]; k < k1; ++k) {
      const int j = pj[k];
      // the neighbour records are gathered at random: fetch a few entries ahead
      const int jp = pj[std::min(k + kPrefetch, np - 1)];
      __builtin_prefetch(&pos[jp]);
      __builtin_prefetch(&kin[jp]);
      // (a later thread's j is added to the remote buffer: its accumulator, in that thread's cache, is
      // not fetched for writing, which would take the line from its owner)
      __builtin_prefetch(&acc[std::min(jp, i1 - 1)], 1);
      const SpherePos& b = pos[j];
      double dx, dy, dz, d2;
      const bool touch = separation<Periodic>(a, b, k, shx, shy, img, dx, dy, dz, d2);
      set_contact<H>(act, ph, static_cast<std::size_t>(k), touch);
      if (!touch) continue;
      const double rs = a.r + b.r;
      HT* hs = ph + static_cast<std::size_t>(k) * H;
      double hd[5];  // mixed precision: the contact law runs on the history widened to double
      double* h = hd;
      if constexpr (std::is_same_v<HT, double>) h = hs;
      else for (int q = 0; q < H; ++q) hd[q] = hs[q];
      ++ncont;
      const auto& kb = widened(kin[j]);
      const double dist = std::sqrt(d2), inv = 1.0 / dist;
      ContactGeom g;
      g.n = {dx * inv, dy * inv, dz * inv};
      g.delta = rs - dist;
      g.ri = a.r;
      g.rj = b.r;
      g.rstar = a.r * b.r / rs;
      g.mstar = ka.m * kb.m / (ka.m + kb.m);
      const double ai = a.r - 0.5 * g.delta, aj = b.r - 0.5 * g.delta;  // centre -> contact point distances
      const V3 wsum{ai * ka.wx + aj * kb.wx, ai * ka.wy + aj * kb.wy, ai * ka.wz + aj * kb.wz};
      g.vrel = V3{ka.vx - kb.vx, ka.vy - kb.vy, ka.vz - kb.vz} - cross(wsum, g.n);
      V3 F;
      const PairParams& pab = pa[static_cast<std::size_t>(smat[j])];
      const double fn = contact_force<L>(pab, h, g, dt, F);
      if constexpr (!std::is_same_v<HT, double>)
        for (int q = 0; q < H; ++q) hs[q] = static_cast<HT>(hd[q]);
      const double ovf = g.delta / std::min(a.r, b.r);
      if (ovf > maxov) { maxov = ovf; maxs = i; }
      double mri = 0, mrj = 0;
      if constexpr (Rolling)
        rolling_torques(off_[static_cast<std::size_t>(i)], off_[static_cast<std::size_t>(j)], g.n, ai, aj, pab.mu_r, fn,
                        mri, mrj);
      add_pair<Rolling, HT>(sums, j, i1, g.n, F, ai, aj, mri, mrj, remote);
    }
    end_row<Rolling, HT>(sums, i);
  }
  tmax_[static_cast<std::size_t>(tid)] = maxov;
  tmax_sphere_[static_cast<std::size_t>(tid)] = maxs;
  tcont_[static_cast<std::size_t>(tid)] = ncont;
}


// Three phases per block of rows: (1) the distance tests of the rows' entries (separations end their
// contact as in pair_forces), the touching ones gathered into the thread's ContactBatch; (2) the
// contact law of every batched entry in one loop over arrays, which the compiler vectorises (the
// material is uniform: one parameter set); (3) the accumulation, entry by entry in list order, the
// same additions as pair_forces: the results are bit-identical to it.
template <ContactLaw L, bool Periodic, bool Rolling, class HT>
SOILSWEEP_BATCH_TARGET void World::pair_forces_batched(int tid, ContactLawsFn kernel, bool wide) {
  constexpr int H = history_size<L>();
  RemoteBuffer& remote = remote_[static_cast<std::size_t>(tid)];
  remote.clear();
  const SpherePos* pos = pos_.data();
  const SphereKinT<HT>* kin = kin_.data<HT>();
  const SphereAccT<HT>* acc = acc_.data<HT>();
  const double* accm = accm_.data();
  const V3* off = off_.data();
  const int* pj = pj_.data();
  const int* row = row_.data();
  HT* ph = ph_.data<HT>();
  const PairParams P = pp_[0];
  const double dt = s_.dt;
  double shx[25], shy[25];
  for (int c = 0; c < 25; ++c) {
    shx[c] = (c % 5 - 2) * s_.period_x;
    shy[c] = (c / 5 - 2) * s_.period_y;
  }
  ContactBatch& B = batch_[static_cast<std::size_t>(tid)];
  double maxov = 0;
  int maxs = -1;
  std::int64_t ncont = 0;
  constexpr int kPrefetch = 12;  // entries ahead (6 in pair_forces; 12 here: paper bed plate stage -5 %, Hertz beds within +-1.5 %)
  const int np = std::max(1, row_.empty() ? 1 : row_.back());
  const int i0 = row_split_[static_cast<std::size_t>(tid)], i1 = row_split_[static_cast<std::size_t>(tid) + 1];
  // local copies of the list arrays: the flag stores below are char stores, which may alias anything,
  // and would otherwise make the compiler reload every vector's data pointer after each of them
  std::uint8_t* __restrict act = pact_.data();
  const std::uint8_t* __restrict img = pimg_.data();
  for (int ib = i0; ib < i1;) {
    // (1) rows ib..ie: at most kBatch entries (a longer row is a block of its own, in pieces of kBatch).
    // The distance test of pair_forces, without a branch on its outcome: every entry is written at
    // the batch's next slot and the slot is kept when the spheres touch (a row fits in the batch's
    // free slots, so the writes stay inside it); only a contact that ends (rare) branches, to clear
    // its history.
    int ie = ib, n = 0;
#if SOILSWEEP_HAVE_WIDE
    if (wide) {  // the rows whose entries fit kBatch - 8, 8 entries per operation (a longer row: below)
      while (ie < i1 && row[ie + 1] - row[ib] <= kBatch - 8) ++ie;
      if (ie > ib)
        n = distance_tests_wide<Periodic, H, HT>(pos, row, pj, img, act, ph, shx, shy, ib, ie, B,
                                                 reinterpret_cast<const char*>(kin), sizeof(SphereKinT<HT>),
                                                 Rolling ? off : nullptr, np);
    }
#endif
    // the scalar phase (and the wide tier's block whose first row has more than kBatch - 8 entries)
    if (ie == ib) while (ie < i1 && row[ie + 1] - row[ie] <= kBatch - n) {
      const SpherePos a = pos[ie];
      for (int k = row[ie]; k < row[ie + 1]; ++k) {
        const int j = pj[k];
        const int kp = std::min(k + kPrefetch, np - 1);
        const int jp = pj[kp];
        __builtin_prefetch(&pos[jp]);
        __builtin_prefetch(&kin[jp]);
        if constexpr (Rolling) __builtin_prefetch(&off[jp]);  // the lever of the gather below
        // the history the gather reads and phase (3) writes, in list order: ahead of the hardware's
        // stream among the others (paper bed, 0.4 m plate stage: -8 % beside the char-store fix)
        __builtin_prefetch(ph + static_cast<std::size_t>(kp) * H, 1);
        const SpherePos& b = pos[j];
        double dx, dy, dz, d2;
        const bool t = separation<Periodic>(a, b, k, shx, shy, img, dx, dy, dz, d2);
        set_contact<H>(act, ph, static_cast<std::size_t>(k), t);
        B.k[n] = k; B.i[n] = ie; B.j[n] = j;
        B.dx[n] = dx; B.dy[n] = dy; B.dz[n] = dz; B.d2[n] = d2; B.ri[n] = a.r; B.rj[n] = b.r;
        n += t;
      }
      ++ie;
    }
    if (ie == ib && ib < i1) {  // a row longer than a batch (compute_forces then takes pair_forces)
      throw Error("pair list row of " + std::to_string(row[ib + 1] - row[ib]) + " entries exceeds the contact batch (" +
                  std::to_string(kBatch) + ")");
    }
    ncont += n;
    // gather the touching entries' velocities and histories; the records phase (3) adds into (j's
    // accumulator, and its offset for the rolling torque) are fetched now, while the kernel runs
    int c0 = 0;
#if SOILSWEEP_HAVE_WIDE
    if (wide) {
      c0 = n & ~7;
      gather_wide<H, Rolling, HT>(kin, ph, acc, accm, off, B, c0, i1);
    }
#endif
    for (int c = c0; c < n; ++c) {
      const auto& ka = widened(kin[B.i[c]]);
      const auto& kb = widened(kin[B.j[c]]);
      const int jw = std::min(B.j[c], i1 - 1);  // this thread's accumulators only (see pair_forces)
      __builtin_prefetch(acc + jw, 1);
      if constexpr (Rolling) {
        __builtin_prefetch(accm + jw, 1);
        const V3 oa = off[B.i[c]], ob = off[B.j[c]];
        B.oix[c] = oa.x; B.oiy[c] = oa.y; B.oiz[c] = oa.z;
        B.ojx[c] = ob.x; B.ojy[c] = ob.y; B.ojz[c] = ob.z;
      }
      B.mi[c] = ka.m; B.mj[c] = kb.m;
      B.vx[c] = ka.vx - kb.vx; B.vy[c] = ka.vy - kb.vy; B.vz[c] = ka.vz - kb.vz;
      B.wix[c] = ka.wx; B.wiy[c] = ka.wy; B.wiz[c] = ka.wz;
      B.wjx[c] = kb.wx; B.wjy[c] = kb.wy; B.wjz[c] = kb.wz;
      const HT* h = ph + static_cast<std::size_t>(B.k[c]) * H;
      for (int q = 0; q < H; ++q) B.h[q][c] = h[q];
    }
    // (2) the contact law, vectorised over the batch by the compiler (the arithmetic of pair_forces,
    // operation by operation; `#pragma omp simd` would keep GCC 12 from it: its lane arrays for the
    // local structs have no vector type)
    kernel(B, P, n, dt);
    if constexpr (Rolling) {  // the rolling torques of the batch as one vectorised loop
      for (int c = 0; c < n; ++c)
        rolling_torques(V3{B.oix[c], B.oiy[c], B.oiz[c]}, V3{B.ojx[c], B.ojy[c], B.ojz[c]}, V3{B.nx[c], B.ny[c], B.nz[c]},
                        B.ai[c], B.aj[c], P.mu_r, B.fn[c], B.oix[c], B.ojx[c]);
    }
    // (3) histories back; forces and torques added in entry order, as pair_forces adds them
    int c = 0;
    for (int i = ib; i < ie; ++i) {
      RowSums sums;
      for (; c < n && B.i[c] == i; ++c) {
        HT* h = ph + static_cast<std::size_t>(B.k[c]) * H;
        for (int q = 0; q < H; ++q) h[q] = static_cast<HT>(B.h[q][c]);
        if (B.ovf[c] > maxov) { maxov = B.ovf[c]; maxs = i; }
        add_pair<Rolling, HT>(sums, B.j[c], i1, V3{B.nx[c], B.ny[c], B.nz[c]}, V3{B.fx[c], B.fy[c], B.fz[c]}, B.ai[c],
                          B.aj[c], B.oix[c], B.ojx[c], remote);
      }
      end_row<Rolling, HT>(sums, i);
    }
    ib = ie;
  }
  tmax_[static_cast<std::size_t>(tid)] = maxov;
  tmax_sphere_[static_cast<std::size_t>(tid)] = maxs;
  tcont_[static_cast<std::size_t>(tid)] = ncont;
}

template <ContactLaw L, bool Rolling, class HT>
void World::wall_forces(int tid) {
  constexpr int H = history_size<L>();
  SphereAccT<HT>* acc = acc_.data<HT>();
  double* accm = Rolling ? accm_.data() : nullptr;
  V3* ga = gacc_.data() + static_cast<std::size_t>(tid) * geoms_.size() * 2;
  const double dt = s_.dt;
  double maxov = tmax_[static_cast<std::size_t>(tid)];
  int maxs = tmax_sphere_[static_cast<std::size_t>(tid)];
  std::int64_t ncont = 0;
  const int k0 = wall_split_[static_cast<std::size_t>(tid)], k1 = wall_split_[static_cast<std::size_t>(tid) + 1];
  for (int k = k0; k < k1; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const int i = wi_[uk];
    const Geometry& G = geoms_[wg_[uk]];
    HT* hs = wh_.data<HT>() + uk * H;
    double hd[5];
    double* h = hd;
    if constexpr (std::is_same_v<HT, double>) h = hs;
    const SpherePos& a = pos_[static_cast<std::size_t>(i)];
    const V3 x{a.x, a.y, a.z};
    V3 n, c;
    const double delta = wall_contact(G, x, a.r, n, c);
    if (!(delta > 0) || !G.active) {
      if (wact_[uk]) {
        wact_[uk] = 0;
        for (int q = 0; q < H; ++q) hs[q] = 0;
      }
      continue;
    }
    wact_[uk] = 1;
    ++ncont;
    if constexpr (!std::is_same_v<HT, double>)
      for (int q = 0; q < H; ++q) hd[q] = hs[q];
    ContactGeom g;
    g.n = n;
    g.delta = delta;
    g.ri = a.r;
    g.rj = 0;
    g.rstar = a.r;
    const auto& ka = widened(kin_.data<HT>()[i]);
    g.mstar = ka.m;
    const V3 arm = c - x;  // sphere centre -> contact point
    g.vrel = V3{ka.vx, ka.vy, ka.vz} + cross(V3{ka.wx, ka.wy, ka.wz}, arm) - G.velocity;
    V3 F;
    const PairParams& p = wp_[static_cast<std::size_t>(smat_[static_cast<std::size_t>(i)])];
    const double fn = contact_force<L>(p, h, g, dt, F);
    if constexpr (!std::is_same_v<HT, double>)
      for (int q = 0; q < H; ++q) hs[q] = static_cast<HT>(hd[q]);
    const double ovf = delta / a.r;
    if (ovf > maxov) { maxov = ovf; maxs = i; }
    const V3 t = cross(arm, F);
    SphereAccT<HT>& A = acc[i];
    A.fx += F.x; A.fy += F.y; A.fz += F.z;
    A.tx += t.x; A.ty += t.y; A.tz += t.z;
    if constexpr (Rolling) accm[i] += contact::StandardRolling::torque(p.mu_r, fn, off_[static_cast<std::size_t>(i)] + arm);
    ga[2 * wg_[uk]] -= F;
    ga[2 * wg_[uk] + 1] -= cross(c - G.point, F);
  }
  tmax_[static_cast<std::size_t>(tid)] = maxov;
  tmax_sphere_[static_cast<std::size_t>(tid)] = maxs;
  twcont_[static_cast<std::size_t>(tid)] = ncont;
}

bool World::batching_supported() { return batching_pays(); }
bool World::wide_kernels_supported() { return batching_wide(); }

// One thread's pair and wall loops, the instantiation chosen once per step (law, periodic images,
// rolling friction, history storage).
template <class HT>
void World::force_loops(int t, ContactLawsFn kernel, bool wide, bool periodic, bool rolling) {
  if (kernel && s_.law == ContactLaw::Eepa) {
    constexpr ContactLaw E = ContactLaw::Eepa;
    if (periodic) rolling ? pair_forces_batched<E, true, true, HT>(t, kernel, wide) : pair_forces_batched<E, true, false, HT>(t, kernel, wide);
    else rolling ? pair_forces_batched<E, false, true, HT>(t, kernel, wide) : pair_forces_batched<E, false, false, HT>(t, kernel, wide);
    rolling ? wall_forces<E, true, HT>(t) : wall_forces<E, false, HT>(t);
  } else if (kernel) {
    constexpr ContactLaw M = ContactLaw::HertzMindlin;
    if (periodic) rolling ? pair_forces_batched<M, true, true, HT>(t, kernel, wide) : pair_forces_batched<M, true, false, HT>(t, kernel, wide);
    else rolling ? pair_forces_batched<M, false, true, HT>(t, kernel, wide) : pair_forces_batched<M, false, false, HT>(t, kernel, wide);
    rolling ? wall_forces<M, true, HT>(t) : wall_forces<M, false, HT>(t);
  } else if (s_.law == ContactLaw::Eepa) {
    constexpr ContactLaw E = ContactLaw::Eepa;
    if (periodic) rolling ? pair_forces<E, true, true, HT>(t) : pair_forces<E, true, false, HT>(t);
    else rolling ? pair_forces<E, false, true, HT>(t) : pair_forces<E, false, false, HT>(t);
    rolling ? wall_forces<E, true, HT>(t) : wall_forces<E, false, HT>(t);
  } else {
    constexpr ContactLaw M = ContactLaw::HertzMindlin;
    if (periodic) rolling ? pair_forces<M, true, true, HT>(t) : pair_forces<M, true, false, HT>(t);
    else rolling ? pair_forces<M, false, true, HT>(t) : pair_forces<M, false, false, HT>(t);
    rolling ? wall_forces<M, true, HT>(t) : wall_forces<M, false, HT>(t);
  }
}

void World::compute_forces() {
  if (params_dirty_) update_params();
  if (need_rebuild_) {
    // the order drifts from the spatial one as the bed moves: re-sort every resort_rebuilds rebuilds
    if (s_.resort_rebuilds > 0 && stats_.rebuilds - sorted_at_rebuild_ >= s_.resort_rebuilds) sort_spatially();
    build_lists();
  }
  const int T = nthreads();
  const std::size_t ns = pos_.size(), ng = geoms_.size();
  // the body pass zeroes the accumulators of the threads it knew of; otherwise (outside step(),
  // a thread count changed by the rebuild, rolling switched on) they are zeroed here
  const bool rolling = rolling_;
  const bool zeroed = acc_zeroed_ == 2 || (acc_zeroed_ == 1 && !rolling);
  acc_zeroed_ = 0;
  acc_.resize(ns);
  if (rolling) accm_.resize(ns);
  remote_.resize(static_cast<std::size_t>(T));
  gacc_.assign(static_cast<std::size_t>(T) * ng * 2, V3{});
  tmax_.assign(static_cast<std::size_t>(T), 0);
  tmax_sphere_.assign(static_cast<std::size_t>(T), -1);
  tcont_.assign(static_cast<std::size_t>(T), 0);
  twcont_.assign(static_cast<std::size_t>(T), 0);
  const bool periodic = s_.periodic_x || s_.periodic_y;
  // the batched loop: one material, rows no longer than a batch (checked at the list build)
  const ContactLawsFn kernel =
      mats_.size() == 1 && batching_ && max_row_ <= kBatch && batching_pays() ? batched_kernel(s_.law, pp_[0], wide_kernels_) : nullptr;
  if (kernel && batch_.size() < static_cast<std::size_t>(T)) batch_.resize(static_cast<std::size_t>(T));
  // the wide tier: the kernel's AVX-512 variant (batched_kernel) and the wide distance phase
  const bool wide = kernel != nullptr && wide_kernels_ && batching_wide();
  stats_.batched = kernel != nullptr;
  stats_.wide = wide;
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    if (!zeroed) {
#pragma omp for schedule(static)
      for (std::int64_t s = 0; s < static_cast<std::int64_t>(ns); ++s) {
        acc_.zero(static_cast<std::size_t>(s));
        if (rolling) accm_[static_cast<std::size_t>(s)] = 0;
      }
    }
    if (ph_.mixed()) force_loops<float>(t, kernel, wide, periodic, rolling);
    else force_loops<double>(t, kernel, wide, periodic, rolling);
    if (T > 1) {  // the earlier threads' contributions to this thread's spheres, in thread and entry order
#if defined(__SSE2__)
      _mm_sfence();  // the streaming stores of the thread's Remote records, before the barrier
#endif
#pragma omp barrier
      const int i0 = row_split_[static_cast<std::size_t>(t)], i1 = row_split_[static_cast<std::size_t>(t) + 1];
      auto apply = [&](auto* acc) {
        for (int u = 0; u < t; ++u)
          for (const Remote& r : remote_[static_cast<std::size_t>(u)]) {
            if (r.j < i0 || r.j >= i1) continue;
            auto& B = acc[r.j];
            B.fx -= r.fx; B.fy -= r.fy; B.fz -= r.fz;
            B.tx -= r.tx; B.ty -= r.ty; B.tz -= r.tz;
            if (rolling) accm_[static_cast<std::size_t>(r.j)] += r.mroll;
          }
      };
      if (acc_.mixed()) apply(acc_.data<float>());
      else apply(acc_.data<double>());
    }
  }
  for (std::size_t g = 0; g < ng; ++g) {
    V3 f{}, tq{};
    for (int t = 0; t < T; ++t) {
      f += gacc_[(static_cast<std::size_t>(t) * ng + g) * 2];
      tq += gacc_[(static_cast<std::size_t>(t) * ng + g) * 2 + 1];
    }
    geoms_[g].force = f;
    geoms_[g].torque = tq;
  }
  double maxov = 0;
  int maxs = -1;
  stats_.contacts = stats_.wall_contacts = 0;
  for (int t = 0; t < T; ++t) {
    if (tmax_[static_cast<std::size_t>(t)] > maxov) { maxov = tmax_[static_cast<std::size_t>(t)]; maxs = tmax_sphere_[static_cast<std::size_t>(t)]; }
    stats_.contacts += tcont_[static_cast<std::size_t>(t)];
    stats_.wall_contacts += twcont_[static_cast<std::size_t>(t)];
  }
  stats_.max_overlap_fraction = maxov;
  stats_.peak_overlap_fraction = std::max(stats_.peak_overlap_fraction, maxov);
  // Instability bound (PHYSICS.md 3.8): overlaps up to ~r are the physics of a soft bed under load and
  // are reported as statistics; only a contact beyond a bound well above r (default 1.5 r: the sphere
  // centres nearly coincide) means the integration has broken down.
  if (maxov > s_.max_overlap_fraction) {
    const auto b = static_cast<std::size_t>(sbody_[static_cast<std::size_t>(maxs)]);
    throw Error("instability at step " + std::to_string(steps_) + " (t = " + std::to_string(time_) + " s): particle " +
                std::to_string(id_[b]) + " (sphere " + std::to_string(maxs) + ") overlaps by " +
                std::to_string(maxov) + " r, beyond the physical bound " + std::to_string(s_.max_overlap_fraction) +
                " r (spheres interpenetrating: the integration has broken down; reduce the time step)");
  }
}

double World::elastic_energy() {
  if (need_rebuild_) {
    compute_forces();
    body_pass(Pass::Gather);
  }
  double e = 0;
  auto hertz = [](const PairParams& p, double rstar, double d) {
    return (8.0 / 15.0) * p.e_star * std::sqrt(rstar) * std::pow(d, 2.5);
  };
  const bool periodic = s_.periodic_x || s_.periodic_y;
  for (std::size_t i = 0; i + 1 < row_.size(); ++i)
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      const SpherePos& a = pos_[i];
      const auto j = static_cast<std::size_t>(pj_[static_cast<std::size_t>(k)]);
      const SpherePos& b = pos_[j];
      double dx = a.x - b.x, dy = a.y - b.y;
      if (periodic) {
        const int c = pimg_[static_cast<std::size_t>(k)];
        dx -= (c % 5 - 2) * s_.period_x;
        dy -= (c / 5 - 2) * s_.period_y;
      }
      const double d = a.r + b.r - std::sqrt(dx * dx + dy * dy + (a.z - b.z) * (a.z - b.z));
      if (d > 0) e += hertz(pair_params(smat_[i], smat_[j]), a.r * b.r / (a.r + b.r), d);
    }
  for (std::size_t k = 0; k < wi_.size(); ++k) {
    const auto i = static_cast<std::size_t>(wi_[k]);
    const SpherePos& a = pos_[i];
    const Geometry& G = geoms_[wg_[k]];
    if (G.kind != Geometry::Kind::Plane) continue;
    const double d = a.r - dot(V3{a.x, a.y, a.z} - G.point, G.normal);
    if (d > 0) e += hertz(wall_params(smat_[i]), a.r, d);
  }
  return e;
}

void World::contact_overlap_fractions(std::vector<double>& out) const {
  out.clear();
  const bool periodic = s_.periodic_x || s_.periodic_y;
  for (std::size_t i = 0; i + 1 < row_.size(); ++i)
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (!pact_[uk]) continue;
      const SpherePos& a = pos_[i];
      const SpherePos& b = pos_[static_cast<std::size_t>(pj_[uk])];
      double dx = a.x - b.x, dy = a.y - b.y;
      if (periodic) {
        const int c = pimg_[uk];
        dx -= (c % 5 - 2) * s_.period_x;
        dy -= (c / 5 - 2) * s_.period_y;
      }
      const double d = a.r + b.r - std::sqrt(dx * dx + dy * dy + (a.z - b.z) * (a.z - b.z));
      out.push_back(d / std::min(a.r, b.r));
    }
  for (std::size_t k = 0; k < wi_.size(); ++k) {
    if (!wact_[k]) continue;
    const SpherePos& a = pos_[static_cast<std::size_t>(wi_[k])];
    V3 n, c;
    out.push_back(wall_contact(geoms_[wg_[k]], {a.x, a.y, a.z}, a.r, n, c) / a.r);
  }
}

}  // namespace soilsweep::dem
