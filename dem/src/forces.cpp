// The force loops. One instantiation per (law, periodic, rolling) is chosen once per step; the
// loops run over a fixed partition of the pair list per thread and accumulate into that thread's
// buffer, which the body gather reduces in thread order: results are bit-identical for a fixed
// thread count (no atomics on floats).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"
#include "wall_geometry.hpp"

namespace soilsweep::dem {

template <ContactLaw L, bool Periodic, bool Rolling>
void World::pair_forces(int tid) {
  constexpr int H = history_size<L>();
  SphereAcc* acc = acc_[static_cast<std::size_t>(tid)].data();
  const SphereState* st = st_.data();
  const int* pj = pj_.data();
  std::uint8_t* pact = pact_.data();
  double* ph = ph_.data();
  const PairParams* pp = pp_.data();
  const std::size_t nm = mats_.size();
  const double dt = s_.dt;
  double shx[25], shy[25];
  for (int c = 0; c < 25; ++c) {
    shx[c] = (c % 5 - 2) * s_.period_x;
    shy[c] = (c / 5 - 2) * s_.period_y;
  }
  double maxov = 0;
  int maxs = -1;
  std::int64_t ncont = 0;
  constexpr int kPrefetch = 6;
  const int np = std::max(1, row_.empty() ? 1 : row_.back());
  const int i0 = row_split_[static_cast<std::size_t>(tid)], i1 = row_split_[static_cast<std::size_t>(tid) + 1];
  for (int i = i0; i < i1; ++i) {
    const SphereState& a = st[i];
    const PairParams* pa = pp + static_cast<std::size_t>(a.mat) * nm;
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0, mr = 0;
    const int k1 = row_[static_cast<std::size_t>(i) + 1];
    for (int k = row_[static_cast<std::size_t>(i)]; k < k1; ++k) {
      const int j = pj[k];
      // the neighbour records are gathered at random: fetch a few entries ahead
      const int jp = pj[std::min(k + kPrefetch, np - 1)];
      __builtin_prefetch(&st[jp]);
      __builtin_prefetch(&acc[jp], 1);
      const SphereState& b = st[j];
      double dx = a.x - b.x, dy = a.y - b.y;
      const double dz = a.z - b.z;
      if constexpr (Periodic) {
        const int c = pimg_[static_cast<std::size_t>(k)];
        dx -= shx[c];
        dy -= shy[c];
      }
      const double d2 = dx * dx + dy * dy + dz * dz, rs = a.r + b.r;
      double* h = ph + static_cast<std::size_t>(k) * H;
      if (d2 >= rs * rs) {
        if (pact[k]) {  // separation: the contact and its history end (PHYSICS.md 3.5, 14#9)
          pact[k] = 0;
          for (int q = 0; q < H; ++q) h[q] = 0;
        }
        continue;
      }
      pact[k] = 1;
      ++ncont;
      const double dist = std::sqrt(d2), inv = 1.0 / dist;
      ContactGeom g;
      g.n = {dx * inv, dy * inv, dz * inv};
      g.delta = rs - dist;
      g.ri = a.r;
      g.rj = b.r;
      g.rstar = a.r * b.r / rs;
      g.mstar = a.m * b.m / (a.m + b.m);
      const double ai = a.r - 0.5 * g.delta, aj = b.r - 0.5 * g.delta;  // centre -> contact point distances
      const V3 wsum{ai * a.wx + aj * b.wx, ai * a.wy + aj * b.wy, ai * a.wz + aj * b.wz};
      g.vrel = V3{a.vx - b.vx, a.vy - b.vy, a.vz - b.vz} - cross(wsum, g.n);
      V3 F;
      const double fn = contact_force<L>(pa[static_cast<std::size_t>(b.mat)], h, g, dt, F);
      const double ovf = g.delta / std::min(a.r, b.r);
      if (ovf > maxov) { maxov = ovf; maxs = i; }
      const V3 nxF = cross(g.n, F);
      fx += F.x; fy += F.y; fz += F.z;
      tx -= ai * nxF.x; ty -= ai * nxF.y; tz -= ai * nxF.z;
      SphereAcc& B = acc[j];
      B.fx -= F.x; B.fy -= F.y; B.fz -= F.z;
      B.tx -= aj * nxF.x; B.ty -= aj * nxF.y; B.tz -= aj * nxF.z;
      if constexpr (Rolling) {
        // EDEM standard rolling friction: |tau| = mu_r |F_n| |c - X| on each body (direction in the gather)
        const double mu_r = pa[static_cast<std::size_t>(b.mat)].mu_r * fn;
        mr += mu_r * norm(V3{a.ox - ai * g.n.x, a.oy - ai * g.n.y, a.oz - ai * g.n.z});
        B.mroll += mu_r * norm(V3{b.ox + aj * g.n.x, b.oy + aj * g.n.y, b.oz + aj * g.n.z});
      }
    }
    SphereAcc& A = acc[i];
    A.fx += fx; A.fy += fy; A.fz += fz; A.tx += tx; A.ty += ty; A.tz += tz; A.mroll += mr;
  }
  tmax_[static_cast<std::size_t>(tid)] = maxov;
  tmax_sphere_[static_cast<std::size_t>(tid)] = maxs;
  tcont_[static_cast<std::size_t>(tid)] = ncont;
}

template <ContactLaw L, bool Rolling>
void World::wall_forces(int tid) {
  constexpr int H = history_size<L>();
  SphereAcc* acc = acc_[static_cast<std::size_t>(tid)].data();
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
    double* h = wh_.data() + uk * H;
    const SphereState& a = st_[static_cast<std::size_t>(i)];
    const V3 x{a.x, a.y, a.z};
    const detail::WallContact wc = detail::wall_contact(G, x, a.r);
    const V3 n = wc.n, c = wc.c;
    const double delta = wc.delta;
    if (!(delta > 0) || !G.active) {
      if (wact_[uk]) {
        wact_[uk] = 0;
        for (int q = 0; q < H; ++q) h[q] = 0;
      }
      continue;
    }
    wact_[uk] = 1;
    ++ncont;
    ContactGeom g;
    g.n = n;
    g.delta = delta;
    g.ri = a.r;
    g.rj = 0;
    g.rstar = a.r;
    g.mstar = a.m;
    const V3 arm = c - x;  // sphere centre -> contact point
    g.vrel = V3{a.vx, a.vy, a.vz} + cross(V3{a.wx, a.wy, a.wz}, arm) - G.velocity;
    V3 F;
    const PairParams& p = wp_[static_cast<std::size_t>(a.mat)];
    const double fn = contact_force<L>(p, h, g, dt, F);
    const double ovf = delta / a.r;
    if (ovf > maxov) { maxov = ovf; maxs = i; }
    const V3 t = cross(arm, F);
    SphereAcc& A = acc[i];
    A.fx += F.x; A.fy += F.y; A.fz += F.z;
    A.tx += t.x; A.ty += t.y; A.tz += t.z;
    if constexpr (Rolling) A.mroll += p.mu_r * fn * norm(V3{a.ox, a.oy, a.oz} + arm);
    ga[2 * wg_[uk]] -= F;
    ga[2 * wg_[uk] + 1] -= cross(c - G.point, F);
  }
  tmax_[static_cast<std::size_t>(tid)] = maxov;
  tmax_sphere_[static_cast<std::size_t>(tid)] = maxs;
  twcont_[static_cast<std::size_t>(tid)] = ncont;
}

void World::compute_forces() {
  if (params_dirty_) update_params();
  if (need_rebuild_) build_lists();
  const int T = nthreads();
  const std::size_t ns = st_.size(), ng = geoms_.size();
  for (auto& a : acc_) a.resize(ns);
  gacc_.assign(static_cast<std::size_t>(T) * ng * 2, V3{});
  tmax_.assign(static_cast<std::size_t>(T), 0);
  tmax_sphere_.assign(static_cast<std::size_t>(T), -1);
  tcont_.assign(static_cast<std::size_t>(T), 0);
  twcont_.assign(static_cast<std::size_t>(T), 0);
  bool rolling = false;
  for (const auto& p : pp_) rolling = rolling || p.mu_r > 0;
  for (const auto& p : wp_) rolling = rolling || p.mu_r > 0;
  const bool periodic = s_.periodic_x || s_.periodic_y;
  const std::int64_t nb = static_cast<std::int64_t>(X_.size());
  const V3 grav = s_.gravity;
  const double dt = s_.dt;
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    auto& A = acc_[static_cast<std::size_t>(t)];
    std::fill(A.begin(), A.end(), SphereAcc{});
    if (s_.law == ContactLaw::Eepa) {
      if (periodic) rolling ? pair_forces<ContactLaw::Eepa, true, true>(t) : pair_forces<ContactLaw::Eepa, true, false>(t);
      else rolling ? pair_forces<ContactLaw::Eepa, false, true>(t) : pair_forces<ContactLaw::Eepa, false, false>(t);
      rolling ? wall_forces<ContactLaw::Eepa, true>(t) : wall_forces<ContactLaw::Eepa, false>(t);
    } else {
      if (periodic) rolling ? pair_forces<ContactLaw::HertzMindlin, true, true>(t) : pair_forces<ContactLaw::HertzMindlin, true, false>(t);
      else rolling ? pair_forces<ContactLaw::HertzMindlin, false, true>(t) : pair_forces<ContactLaw::HertzMindlin, false, false>(t);
      rolling ? wall_forces<ContactLaw::HertzMindlin, true>(t) : wall_forces<ContactLaw::HertzMindlin, false>(t);
    }
#pragma omp barrier
#pragma omp for schedule(static)
    for (std::int64_t bi = 0; bi < nb; ++bi) {
      const auto b = static_cast<std::size_t>(bi);
      V3 F = mass_[b] * grav, Tq{};
      double M = 0;
      for (int s = sbeg_[b]; s < sbeg_[b + 1]; ++s) {
        const auto si = static_cast<std::size_t>(s);
        V3 f{}, tq{};
        double m = 0;
        for (int u = 0; u < T; ++u) {
          const SphereAcc& a = acc_[static_cast<std::size_t>(u)][si];
          f += V3{a.fx, a.fy, a.fz};
          tq += V3{a.tx, a.ty, a.tz};
          m += a.mroll;
        }
        F += f;
        Tq += cross(V3{st_[si].ox, st_[si].oy, st_[si].oz}, f) + tq;
        M += m;
      }
      if (M > 0) {  // constant directional torque against the body's own spin, never reversing it
        const double w = norm(W_[b]);
        if (w > 0) {
          const V3 what = W_[b] * (1.0 / w);
          const M33 R = qmatrix(q_[b]);
          const V3 wb = mulT(R, what), ib = Ib_[b];
          const double inv = wb.x * wb.x / ib.x + wb.y * wb.y / ib.y + wb.z * wb.z / ib.z;  // w^T I^-1 w
          M = std::min(M, w / (dt * inv));
          Tq -= M * what;
        } else {
          M = 0;
        }
      }
      F_[b] = F;
      T_[b] = Tq;
      mroll_[b] = M;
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
  if (need_rebuild_) compute_forces();
  double e = 0;
  auto hertz = [](const PairParams& p, double rstar, double d) {
    return (8.0 / 15.0) * p.e_star * std::sqrt(rstar) * std::pow(d, 2.5);
  };
  const bool periodic = s_.periodic_x || s_.periodic_y;
  for (std::size_t i = 0; i + 1 < row_.size(); ++i)
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      const SphereState& a = st_[i];
      const SphereState& b = st_[static_cast<std::size_t>(pj_[static_cast<std::size_t>(k)])];
      double dx = a.x - b.x, dy = a.y - b.y;
      if (periodic) {
        const int c = pimg_[static_cast<std::size_t>(k)];
        dx -= (c % 5 - 2) * s_.period_x;
        dy -= (c / 5 - 2) * s_.period_y;
      }
      const double d = a.r + b.r - std::sqrt(dx * dx + dy * dy + (a.z - b.z) * (a.z - b.z));
      if (d > 0) e += hertz(pair_params(static_cast<int>(a.mat), static_cast<int>(b.mat)), a.r * b.r / (a.r + b.r), d);
    }
  for (std::size_t k = 0; k < wi_.size(); ++k) {
    const SphereState& a = st_[static_cast<std::size_t>(wi_[k])];
    const Geometry& G = geoms_[wg_[k]];
    if (G.kind != Geometry::Kind::Plane) continue;
    const double d = a.r - dot(V3{a.x, a.y, a.z} - G.point, G.normal);
    if (d > 0) e += hertz(wall_params(static_cast<int>(a.mat)), a.r, d);
  }
  return e;
}

}  // namespace soilsweep::dem
