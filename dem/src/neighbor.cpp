// Neighbour search in O(N): linked cells over component spheres, a Verlet pair list with skin
// (rebuilt when a sphere or a moving geometry has moved more than skin/2), contact history carried
// across rebuilds by the key (i, j) / (i, geometry) (PHYSICS.md 9).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {
namespace {

// Image code of a periodic shift (sx, sy in -2..2) and back.
inline std::uint8_t img_code(int sx, int sy) { return static_cast<std::uint8_t>((sx + 2) + 5 * (sy + 2)); }

// Distance from a sphere centre to a geometry surface (negative inside); used for list building.
double geometry_distance(const Geometry& g, V3 x) {
  if (g.kind == Geometry::Kind::Plane) return dot(x - g.point, g.normal);
  const V3 d = x - g.point;
  const double z = dot(d, g.normal);
  const V3 rho = d - z * g.normal;
  const double rr = norm(rho), ht = 0.5 * g.thickness;
  const double dz = std::max(std::abs(z) - ht, 0.0), dr = std::max(rr - g.radius, 0.0);
  if (dz == 0 && dr == 0) return -std::min(ht - std::abs(z), g.radius - rr);
  return std::sqrt(dz * dz + dr * dr);
}

}  // namespace

void World::build_lists() {
  const std::size_t ns = pos_.size();
  const bool periodic = s_.periodic_x || s_.periodic_y;
  // periodic: keep centres of mass inside [0, L) (a lean body's centre is its sphere record; its
  // body array is updated too, for a rebuild outside step())
  if (periodic) {
    for (std::size_t b = 0; b < X_.size(); ++b) {
      const bool lean = blean_[b] != 0;
      SpherePos& p = pos_[static_cast<std::size_t>(sbeg_[b])];
      V3 X = lean ? V3{p.x, p.y, p.z} : X_[b];
      bool moved = false;
      if (s_.periodic_x) {
        const double f = std::floor(X.x / s_.period_x);
        if (f != 0) { X.x -= f * s_.period_x; moved = true; }
      }
      if (s_.periodic_y) {
        const double f = std::floor(X.y / s_.period_y);
        if (f != 0) { X.y -= f * s_.period_y; moved = true; }
      }
      if (!moved) continue;
      if (lean) {
        p.x = X.x;
        p.y = X.y;
        X_[b].x = X.x;
        X_[b].y = X.y;
      } else {
        X_[b] = X;
        update_sphere(b);
      }
    }
  }
  // history of the current lists becomes the "old" side of the transfer
  std::swap(orow_, row_); std::swap(opj_, pj_); std::swap(opact_, pact_); oph_.swap(ph_);
  std::swap(owi_, wi_); std::swap(owg_, wg_); std::swap(owact_, wact_); owh_.swap(wh_);
  const int H = s_.law == ContactLaw::Eepa ? 5 : 3;
  threads_now_ = static_cast<int>(std::clamp<std::size_t>(ns / kSpheresPerThread, 1, static_cast<std::size_t>(requested_threads_)));
  const int T = nthreads();

  // ---- cells ---------------------------------------------------------------------------------
  // bounds (min and max are exact in any order: the same cells on any thread count)
  double rmax = 0, lx = 1e300, ly = 1e300, lz = 1e300, hx = -1e300, hy = -1e300, hz = -1e300;
  const std::int64_t nsi = static_cast<std::int64_t>(ns);
#pragma omp parallel for schedule(static) num_threads(T) reduction(max : rmax, hx, hy, hz) reduction(min : lx, ly, lz)
  for (std::int64_t i = 0; i < nsi; ++i) {
    const SpherePos& p = pos_[static_cast<std::size_t>(i)];
    rmax = std::max(rmax, p.r);
    lx = std::min(lx, p.x); ly = std::min(ly, p.y); lz = std::min(lz, p.z);
    hx = std::max(hx, p.x); hy = std::max(hy, p.y); hz = std::max(hz, p.z);
  }
  const V3 lo{lx, ly, lz}, hi{hx, hy, hz};
  double cs = 2 * rmax + s_.skin;
  int n[3];
  double L[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
  double lo3[3] = {lo.x, lo.y, lo.z};
  const bool per[3] = {s_.periodic_x, s_.periodic_y, false};
  const double P[3] = {s_.period_x, s_.period_y, 0};
  for (;;) {  // bound the number of cells by the number of spheres
    double cells = 1;
    for (int d = 0; d < 3; ++d) cells *= per[d] ? std::floor(P[d] / cs) : std::floor(L[d] / cs) + 1;
    if (cells <= 4.0 * static_cast<double>(ns) + 64) break;
    cs *= 1.25;
  }
  std::size_t ncell = 1;
  for (int d = 0; d < 3; ++d) {
    if (per[d]) {
      n[d] = static_cast<int>(std::floor(P[d] / cs));
      if (n[d] < 3) throw Error("periodic box too small: needs at least 3 cells of " + std::to_string(cs) + " m");
      lo3[d] = 0;
      L[d] = P[d];
    } else {
      n[d] = static_cast<int>(std::floor(L[d] / cs)) + 1;
    }
    ncell *= static_cast<std::size_t>(n[d]);
  }
  const double csz[3] = {per[0] ? P[0] / n[0] : cs, per[1] ? P[1] / n[1] : cs, cs};
  std::vector<int> cell(ns), wrapk(2 * ns, 0);
#pragma omp parallel for schedule(static) num_threads(T)
  for (std::int64_t ii = 0; ii < nsi; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double x[3] = {pos_[i].x, pos_[i].y, pos_[i].z};
    int c[3];
    for (int d = 0; d < 3; ++d) {
      double u = x[d] - lo3[d];
      if (per[d]) {
        const double f = std::floor(u / P[d]);
        u -= f * P[d];
        wrapk[2 * i + static_cast<std::size_t>(d)] = static_cast<int>(f);
      }
      c[d] = std::clamp(static_cast<int>(u / csz[d]), 0, n[d] - 1);
    }
    cell[i] = (c[2] * n[1] + c[1]) * n[0] + c[0];
  }
  std::vector<int> cstart(ncell + 1, 0), cidx(ns);
  for (std::size_t i = 0; i < ns; ++i) ++cstart[static_cast<std::size_t>(cell[i]) + 1];
  for (std::size_t c = 0; c < ncell; ++c) cstart[c + 1] += cstart[c];
  {
    std::vector<int> fill(cstart.begin(), cstart.end() - 1);
    for (std::size_t i = 0; i < ns; ++i) cidx[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[i])]++)] = static_cast<int>(i);
  }

  // ---- pair list and wall list, one contiguous chunk of rows per thread, concatenated in thread
  // order (the lists of a serial build); the wall list is sorted by (sphere, geometry) -----------
  std::vector<std::vector<int>> tj(static_cast<std::size_t>(T)), tcount(static_cast<std::size_t>(T));
  std::vector<std::vector<std::uint8_t>> timg(static_cast<std::size_t>(T));
  std::vector<std::vector<int>> twi(static_cast<std::size_t>(T));
  std::vector<std::vector<std::uint8_t>> twg(static_cast<std::size_t>(T));
  const double skin = s_.skin;
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    auto& J = tj[static_cast<std::size_t>(t)];
    auto& IM = timg[static_cast<std::size_t>(t)];
    auto& C = tcount[static_cast<std::size_t>(t)];
    auto& WI = twi[static_cast<std::size_t>(t)];
    auto& WG = twg[static_cast<std::size_t>(t)];
    const std::size_t i0 = ns * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
    const std::size_t i1 = ns * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
    J.reserve((i1 - i0) * 8);
    std::vector<std::pair<int, std::uint8_t>> row;
    for (std::size_t i = i0; i < i1; ++i) {
      const SpherePos& a = pos_[i];
      const int ci = cell[i];
      const int cx = ci % n[0], cy = (ci / n[0]) % n[1], cz = ci / (n[0] * n[1]);
      row.clear();
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= n[2]) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          int y = cy + dy, sy = 0;
          if (y < 0 || y >= n[1]) {
            if (!per[1]) continue;
            sy = y < 0 ? -1 : 1;
            y -= sy * n[1];
          }
          for (int dx = -1; dx <= 1; ++dx) {
            int x = cx + dx, sx = 0;
            if (x < 0 || x >= n[0]) {
              if (!per[0]) continue;
              sx = x < 0 ? -1 : 1;
              x -= sx * n[0];
            }
            const int c = (z * n[1] + y) * n[0] + x;
            for (int k = cstart[static_cast<std::size_t>(c)]; k < cstart[static_cast<std::size_t>(c) + 1]; ++k) {
              const int j = cidx[static_cast<std::size_t>(k)];
              if (j <= static_cast<int>(i) || sbody_[static_cast<std::size_t>(j)] == sbody_[i]) continue;
              const SpherePos& b = pos_[static_cast<std::size_t>(j)];
              // image shift of j relative to i in raw coordinates
              const int kx = per[0] ? sx + wrapk[2 * static_cast<std::size_t>(j)] - wrapk[2 * i] : 0;
              const int ky = per[1] ? sy + wrapk[2 * static_cast<std::size_t>(j) + 1] - wrapk[2 * i + 1] : 0;
              const double ddx = a.x - b.x - kx * P[0], ddy = a.y - b.y - ky * P[1], ddz = a.z - b.z;
              const double rc = a.r + b.r + skin;
              if (ddx * ddx + ddy * ddy + ddz * ddz < rc * rc) row.push_back({j, img_code(kx, ky)});
            }
          }
        }
      }
      std::sort(row.begin(), row.end());
      C.push_back(static_cast<int>(row.size()));
      for (const auto& e : row) {
        J.push_back(e.first);
        IM.push_back(e.second);
      }
      const V3 x{a.x, a.y, a.z};
      for (std::size_t g = 0; g < geoms_.size(); ++g) {
        if (!geoms_[g].active) continue;
        if (geometry_distance(geoms_[g], x) < a.r + skin) {
          WI.push_back(static_cast<int>(i));
          WG.push_back(static_cast<std::uint8_t>(g));
        }
      }
    }
  }
  row_.assign(ns + 1, 0);
  {
    std::size_t i = 0;
    for (int t = 0; t < T; ++t)
      for (int c : tcount[static_cast<std::size_t>(t)]) { row_[i + 1] = row_[i] + c; ++i; }
  }
  const std::size_t np = static_cast<std::size_t>(row_[ns]);
  pj_.resize(np);
  pimg_.resize(periodic ? np : 0);
  {
    std::size_t o = 0;
    for (int t = 0; t < T; ++t) {
      std::copy(tj[static_cast<std::size_t>(t)].begin(), tj[static_cast<std::size_t>(t)].end(), pj_.begin() + static_cast<std::ptrdiff_t>(o));
      if (periodic)
        std::copy(timg[static_cast<std::size_t>(t)].begin(), timg[static_cast<std::size_t>(t)].end(), pimg_.begin() + static_cast<std::ptrdiff_t>(o));
      o += tj[static_cast<std::size_t>(t)].size();
    }
  }
  pact_.assign(np, 0);
  ph_.assign_zero(np * static_cast<std::size_t>(H));

  wi_.clear(); wg_.clear();
  for (int t = 0; t < T; ++t) {
    wi_.insert(wi_.end(), twi[static_cast<std::size_t>(t)].begin(), twi[static_cast<std::size_t>(t)].end());
    wg_.insert(wg_.end(), twg[static_cast<std::size_t>(t)].begin(), twg[static_cast<std::size_t>(t)].end());
  }
  wact_.assign(wi_.size(), 0);
  wh_.assign_zero(wi_.size() * static_cast<std::size_t>(H));

  transfer_history();

  // ---- thread partitions balanced by entries --------------------------------------------------
  row_split_.assign(static_cast<std::size_t>(T) + 1, static_cast<int>(ns));
  row_split_[0] = 0;
  {
    std::size_t i = 0;
    for (int t = 1; t < T; ++t) {
      const std::size_t target = np * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
      while (i < ns && static_cast<std::size_t>(row_[i]) < target) ++i;
      row_split_[static_cast<std::size_t>(t)] = static_cast<int>(i);
    }
  }
  // the wall list by the same sphere ranges: a thread's wall contacts are its own spheres'
  wall_split_.assign(static_cast<std::size_t>(T) + 1, static_cast<int>(wi_.size()));
  for (int t = 0; t < T; ++t)
    wall_split_[static_cast<std::size_t>(t)] =
        static_cast<int>(std::lower_bound(wi_.begin(), wi_.end(), row_split_[static_cast<std::size_t>(t)]) - wi_.begin());

  int max_row = 0;
#pragma omp parallel for schedule(static) num_threads(T) reduction(max : max_row)
  for (std::int64_t ii = 0; ii < nsi; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    max_row = std::max(max_row, row_[i + 1] - row_[i]);
    xbuild_[i] = {pos_[i].x, pos_[i].y, pos_[i].z};
  }
  max_row_ = max_row;
  for (std::size_t g = 0; g < geoms_.size(); ++g) gbuild_[g] = geoms_[g].point;
  need_rebuild_ = false;
  ++stats_.rebuilds;
  stats_.pairs = static_cast<std::int64_t>(np);
}

// Copies the history of active contacts from the old lists to the new ones (both sorted by key).
void World::transfer_history() {
  const int H = s_.law == ContactLaw::Eepa ? 5 : 3;
  const std::size_t ns = pos_.size();
  const std::size_t nold = orow_.empty() ? 0 : orow_.size() - 1;
  const std::int64_t nrows = static_cast<std::int64_t>(std::min(ns, nold));
#pragma omp parallel for schedule(static) num_threads(nthreads())
  for (std::int64_t ii = 0; ii < nrows; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    int a = orow_[i], ae = orow_[i + 1], b = row_[i], be = row_[i + 1];
    while (a < ae && b < be) {
      const int ja = opj_[static_cast<std::size_t>(a)], jb = pj_[static_cast<std::size_t>(b)];
      if (ja < jb) { ++a; continue; }
      if (jb < ja) { ++b; continue; }
      if (opact_[static_cast<std::size_t>(a)]) {
        pact_[static_cast<std::size_t>(b)] = 1;
        for (int h = 0; h < H; ++h)
          ph_.put(static_cast<std::size_t>(b) * static_cast<std::size_t>(H) + static_cast<std::size_t>(h),
                  oph_.get(static_cast<std::size_t>(a) * static_cast<std::size_t>(H) + static_cast<std::size_t>(h)));
      }
      ++a; ++b;
    }
  }
  std::size_t a = 0, b = 0;
  while (a < owi_.size() && b < wi_.size()) {
    const std::int64_t ka = (static_cast<std::int64_t>(owi_[a]) << 8) | owg_[a];
    const std::int64_t kb = (static_cast<std::int64_t>(wi_[b]) << 8) | wg_[b];
    if (ka < kb) { ++a; continue; }
    if (kb < ka) { ++b; continue; }
    if (owact_[a]) {
      wact_[b] = 1;
      for (int h = 0; h < H; ++h)
        wh_.put(b * static_cast<std::size_t>(H) + static_cast<std::size_t>(h), owh_.get(a * static_cast<std::size_t>(H) + static_cast<std::size_t>(h)));
    }
    ++a; ++b;
  }
}

// Renumbers the spheres of the current lists (removed: -1); only active contacts are kept.
// The result is left in the current lists, sorted by the new keys, for the next rebuild's transfer.
void World::remap_spheres(const std::vector<int>& o2n, std::size_t new_count) {
  max_row_ = kBatch + 1;  // rows change: unbatched until the next build
  const int H = s_.law == ContactLaw::Eepa ? 5 : 3;
  const auto uH = static_cast<std::size_t>(H);
  struct E { int i, j; std::size_t src; bool swapped; };
  std::vector<E> e;
  const std::size_t nrow = row_.empty() ? 0 : row_.size() - 1;
  for (std::size_t i = 0; i < nrow; ++i)
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (!pact_[uk]) continue;
      const int a = o2n[i], b = o2n[static_cast<std::size_t>(pj_[uk])];
      if (a < 0 || b < 0) continue;
      e.push_back({std::min(a, b), std::max(a, b), uk, a > b});
    }
  std::sort(e.begin(), e.end(), [](const E& x, const E& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  std::vector<int> nrow_(new_count + 1, 0), npj(e.size());
  std::vector<std::uint8_t> nact(e.size(), 1);
  ContactHistory nph;
  nph.set_precision(s_.precision);
  nph.assign_zero(e.size() * uH);
  for (std::size_t k = 0; k < e.size(); ++k) {
    ++nrow_[static_cast<std::size_t>(e[k].i) + 1];
    npj[k] = e[k].j;
    // swapping i and j flips the sign of n: the tangential spring flips too
    const double sgn = e[k].swapped ? -1.0 : 1.0;
    for (std::size_t h = 0; h < uH; ++h) nph.put(k * uH + h, ph_.get(e[k].src * uH + h) * (h < 3 ? sgn : 1.0));
  }
  for (std::size_t i = 0; i < new_count; ++i) nrow_[i + 1] += nrow_[i];
  row_ = std::move(nrow_); pj_ = std::move(npj); pact_ = std::move(nact); ph_ = std::move(nph);
  pimg_.clear();
  struct W { int i; std::uint8_t g; std::size_t src; };
  std::vector<W> w;
  for (std::size_t k = 0; k < wi_.size(); ++k) {
    if (!wact_[k]) continue;
    const int a = o2n[static_cast<std::size_t>(wi_[k])];
    if (a >= 0) w.push_back({a, wg_[k], k});
  }
  std::sort(w.begin(), w.end(), [](const W& x, const W& y) { return x.i != y.i ? x.i < y.i : x.g < y.g; });
  std::vector<int> nwi(w.size());
  std::vector<std::uint8_t> nwg(w.size()), nwa(w.size(), 1);
  ContactHistory nwh;
  nwh.set_precision(s_.precision);
  nwh.assign_zero(w.size() * uH);
  for (std::size_t k = 0; k < w.size(); ++k) {
    nwi[k] = w[k].i; nwg[k] = w[k].g;
    for (std::size_t h = 0; h < uH; ++h) nwh.put(k * uH + h, wh_.get(w[k].src * uH + h));
  }
  wi_ = std::move(nwi); wg_ = std::move(nwg); wact_ = std::move(nwa); wh_ = std::move(nwh);
  need_rebuild_ = true;
}

}  // namespace soilsweep::dem
