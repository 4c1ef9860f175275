// World: bodies, materials, integrator (velocity Verlet + Richardson quaternion, PHYSICS.md 8.4),
// removal and reordering with contact history kept by key.
#include "soilsweep/dem/world.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {

World::World(const WorldSettings& s) : s_(s) {
  if (s_.threads <= 0) s_.threads = omp_get_max_threads();
  requested_threads_ = s_.threads;
  acc_.resize(static_cast<std::size_t>(s_.threads));
  if (!(s_.dt > 0)) throw Error("time step must be > 0");
  if (!(s_.skin > 0)) throw Error("neighbour skin must be > 0");
}

int World::add_material(const Material& m) {
  if (mats_.size() >= 255) throw Error("too many materials (max 255)");
  mats_.push_back(m);
  params_dirty_ = true;
  return static_cast<int>(mats_.size()) - 1;
}

int World::add_template(const ClumpTemplate& t) {
  tmpls_.push_back(t);
  return static_cast<int>(tmpls_.size()) - 1;
}

int World::add_geometry(const Geometry& g) {
  geoms_.push_back(g);
  gbuild_.push_back(g.point);
  need_rebuild_ = true;
  return static_cast<int>(geoms_.size()) - 1;
}

void World::update_params() {
  const std::size_t nm = mats_.size();
  pp_.assign(nm * nm, {});
  wp_.assign(nm, {});
  for (std::size_t i = 0; i < nm; ++i) {
    for (std::size_t j = 0; j < nm; ++j) pp_[i * nm + j] = make_pair_params(mats_[i], mats_[j]);
    wp_[i] = make_wall_params(mats_[i], wall_);
  }
  params_dirty_ = false;
}

const PairParams& World::pair_params(int mi, int mj) {
  if (params_dirty_) update_params();
  return pp_[static_cast<std::size_t>(mi) * mats_.size() + static_cast<std::size_t>(mj)];
}
const PairParams& World::wall_params(int mi) {
  if (params_dirty_) update_params();
  return wp_[static_cast<std::size_t>(mi)];
}

int World::add_body(int tmpl, double scale, int material, V3 X, Quat q, V3 V, V3 omega) {
  if (tmpl < 0 || static_cast<std::size_t>(tmpl) >= tmpls_.size()) throw Error("add_body: bad template");
  if (material < 0 || static_cast<std::size_t>(material) >= mats_.size()) throw Error("add_body: bad material");
  const ClumpTemplate& t = tmpls_[static_cast<std::size_t>(tmpl)];
  if (sbeg_.empty()) sbeg_.push_back(0);
  const double s3 = scale * scale * scale, s5 = s3 * scale * scale;
  q = qnormalized(q);
  X_.push_back(X);
  V_.push_back(V);
  q_.push_back(q);
  mass_.push_back(t.mass_kg * s3);
  Ib_.push_back(t.inertia_kg_m2 * s5);
  scale_.push_back(scale);
  btmpl_.push_back(tmpl);
  bmat_.push_back(static_cast<std::uint8_t>(material));
  id_.push_back(next_id_++);
  // a new body is placed clear of all others: its force until the next evaluation is its weight
  F_.push_back(mass_.back() * s_.gravity);
  T_.push_back({});
  mroll_.push_back(0);
  W_.push_back(omega);
  // L = R Ib R^T omega
  const M33 R = qmatrix(q);
  const V3 wb = mulT(R, omega), ib = Ib_.back();
  L_.push_back(mul(R, {ib.x * wb.x, ib.y * wb.y, ib.z * wb.z}));
  const int b = static_cast<int>(X_.size()) - 1;
  for (std::size_t k = 0; k < t.offsets.size(); ++k) {
    st_.push_back({});
    st_.back().r = t.radii[k] * scale;
    st_.back().mat = material;
    sbody_.push_back(b);
    xbuild_.push_back({});
  }
  sbeg_.push_back(static_cast<int>(st_.size()));
  update_sphere(static_cast<std::size_t>(b));
  for (std::size_t s = static_cast<std::size_t>(sbeg_[static_cast<std::size_t>(b)]); s < st_.size(); ++s)
    xbuild_[s] = {st_[s].x, st_[s].y, st_[s].z};
  // Forces of the other bodies stay valid (re-evaluating them would advance the contact history
  // twice in one step); the new body joins the pair list at the next rebuild.
  need_rebuild_ = true;
  return b;
}

void World::set_omega(std::size_t b, V3 w) {
  W_[b] = w;
  const M33 R = qmatrix(q_[b]);
  const V3 wb = mulT(R, w), ib = Ib_[b];
  L_[b] = mul(R, {ib.x * wb.x, ib.y * wb.y, ib.z * wb.z});
  update_sphere(b);
}

void World::update_sphere(std::size_t b) {
  const ClumpTemplate& t = tmpls_[static_cast<std::size_t>(btmpl_[b])];
  const std::size_t s0 = static_cast<std::size_t>(sbeg_[b]);
  const V3 X = X_[b], V = V_[b], W = W_[b];
  const double m = mass_[b], sc = scale_[b];
  if (t.offsets.size() == 1) {
    SphereState& p = st_[s0];
    p.x = X.x; p.y = X.y; p.z = X.z;
    p.vx = V.x; p.vy = V.y; p.vz = V.z;
    p.wx = W.x; p.wy = W.y; p.wz = W.z;
    p.ox = p.oy = p.oz = 0;
    p.m = m;
    return;
  }
  const M33 R = qmatrix(q_[b]);
  for (std::size_t k = 0; k < t.offsets.size(); ++k) {
    const V3 o = mul(R, t.offsets[k] * sc);
    const V3 v = V + cross(W, o);
    SphereState& p = st_[s0 + k];
    p.x = X.x + o.x; p.y = X.y + o.y; p.z = X.z + o.z;
    p.vx = v.x; p.vy = v.y; p.vz = v.z;
    p.wx = W.x; p.wy = W.y; p.wz = W.z;
    p.ox = o.x; p.oy = o.y; p.oz = o.z;
    p.m = m;
  }
}

// V += h F/m, L += h T, omega from L.
void World::kick(double h) {
  const std::int64_t nb = static_cast<std::int64_t>(X_.size());
#pragma omp parallel for schedule(static) num_threads(nthreads())
  for (std::int64_t bi = 0; bi < nb; ++bi) {
    const auto b = static_cast<std::size_t>(bi);
    V_[b] += (h / mass_[b]) * F_[b];
    L_[b] += h * T_[b];
    const V3 ib = Ib_[b];
    if (ib.x == ib.y && ib.y == ib.z) W_[b] = L_[b] * (1.0 / ib.x);
    else W_[b] = omega_from_L(q_[b], L_[b], ib);
  }
}

// X += dt V, Richardson step for q, sphere states; flags a rebuild on skin/2 displacement.
void World::drift() {
  const std::int64_t nb = static_cast<std::int64_t>(X_.size());
  const double dt = s_.dt, half_skin2 = 0.25 * s_.skin * s_.skin, vmax2 = s_.max_speed * s_.max_speed;
  int rebuild = 0;
  std::int64_t fast = -1;
#pragma omp parallel for schedule(static) num_threads(nthreads()) reduction(max : rebuild, fast)
  for (std::int64_t bi = 0; bi < nb; ++bi) {
    const auto b = static_cast<std::size_t>(bi);
    const double v2 = dot(V_[b], V_[b]);
    if (!(v2 <= vmax2)) fast = std::max<std::int64_t>(fast, bi);
    X_[b] += dt * V_[b];
    const V3 ib = Ib_[b];
    if (!(ib.x == ib.y && ib.y == ib.z)) {
      q_[b] = richardson(q_[b], L_[b], ib, dt);
      W_[b] = omega_from_L(q_[b], L_[b], ib);
    }
    update_sphere(b);
    for (int s = sbeg_[b]; s < sbeg_[b + 1]; ++s) {
      const auto si = static_cast<std::size_t>(s);
      const double dx = st_[si].x - xbuild_[si].x, dy = st_[si].y - xbuild_[si].y, dz = st_[si].z - xbuild_[si].z;
      if (dx * dx + dy * dy + dz * dz > half_skin2) rebuild = 1;
    }
  }
  if (fast >= 0) {
    const auto b = static_cast<std::size_t>(fast);
    throw Error("blow-up at step " + std::to_string(steps_) + " (t = " + std::to_string(time_) + " s): particle " +
                std::to_string(id_[b]) + " moves at " + std::to_string(norm(V_[b])) + " m/s (limit " +
                std::to_string(s_.max_speed) + " m/s): the integration is unstable (runaway or NaN velocity); reduce the time step");
  }
  for (std::size_t g = 0; g < geoms_.size(); ++g) {
    Geometry& G = geoms_[g];
    G.point += dt * G.velocity;
    const V3 d = G.point - gbuild_[g];
    if (G.active && dot(d, d) > half_skin2) rebuild = 1;
  }
  if (rebuild) need_rebuild_ = true;
}

void World::evaluate_forces() {
  compute_forces();
  forces_valid_ = true;
}

void World::step(std::int64_t n) {
  if (!forces_valid_) evaluate_forces();
  const double h = 0.5 * s_.dt;
  for (std::int64_t k = 0; k < n; ++k) {
    kick(h);
    drift();
    compute_forces();
    kick(h);
    time_ += s_.dt;
    ++steps_;
  }
}

double World::kinetic_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < X_.size(); ++b) e += 0.5 * mass_[b] * dot(V_[b], V_[b]) + 0.5 * dot(W_[b], L_[b]);
  return e;
}

double World::max_sphere_radius() const {
  double r = 0;
  for (const auto& s : st_) r = std::max(r, s.r);
  return r;
}
double World::min_sphere_radius() const {
  double r = 1e300;
  for (const auto& s : st_) r = std::min(r, s.r);
  return r;
}

std::size_t World::bytes_per_sphere() const {
  return sizeof(SphereState) + sizeof(SphereAcc) * static_cast<std::size_t>(threads_now_) + sizeof(V3) + sizeof(int);
}
std::size_t World::bytes_per_pair() const {
  const std::size_t h = s_.law == ContactLaw::Eepa ? 5 : 3;
  return sizeof(int) + 1 + 8 * h + ((s_.periodic_x || s_.periodic_y) ? 1 : 0);
}

void World::remove_bodies(const std::vector<char>& remove) {
  std::vector<int> s_o2n(st_.size(), -1);
  std::size_t nb = 0, ns = 0;
  std::vector<int> nsbeg{0};
  for (std::size_t b = 0; b < X_.size(); ++b) {
    if (b < remove.size() && remove[b]) continue;
    X_[nb] = X_[b]; V_[nb] = V_[b]; L_[nb] = L_[b]; W_[nb] = W_[b]; Ib_[nb] = Ib_[b];
    F_[nb] = F_[b]; T_[nb] = T_[b]; q_[nb] = q_[b]; mass_[nb] = mass_[b]; scale_[nb] = scale_[b];
    mroll_[nb] = mroll_[b]; btmpl_[nb] = btmpl_[b]; bmat_[nb] = bmat_[b]; id_[nb] = id_[b];
    for (int s = sbeg_[b]; s < sbeg_[b + 1]; ++s) {
      const auto si = static_cast<std::size_t>(s);
      s_o2n[si] = static_cast<int>(ns);
      st_[ns] = st_[si]; xbuild_[ns] = xbuild_[si]; sbody_[ns] = static_cast<int>(nb);
      ++ns;
    }
    nsbeg.push_back(static_cast<int>(ns));
    ++nb;
  }
  X_.resize(nb); V_.resize(nb); L_.resize(nb); W_.resize(nb); Ib_.resize(nb); F_.resize(nb); T_.resize(nb);
  q_.resize(nb); mass_.resize(nb); scale_.resize(nb); mroll_.resize(nb); btmpl_.resize(nb); bmat_.resize(nb);
  id_.resize(nb);
  st_.resize(ns); xbuild_.resize(ns); sbody_.resize(ns);
  sbeg_ = nsbeg;
  remap_spheres(s_o2n, ns);
  // F_ and T_ were compacted with the bodies: the next half kick uses the forces of the last
  // evaluation (for the remaining bodies, contacts with removed ones included for that half step).
}

void World::sort_spatially() {
  const std::size_t nb = X_.size();
  if (nb < 2) return;
  const double cs = 2 * max_sphere_radius() + s_.skin;
  V3 lo{1e300, 1e300, 1e300};
  for (const auto& x : X_) lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
  std::vector<std::uint64_t> key(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto cx = static_cast<std::uint64_t>((X_[b].x - lo.x) / cs), cy = static_cast<std::uint64_t>((X_[b].y - lo.y) / cs),
               cz = static_cast<std::uint64_t>((X_[b].z - lo.z) / cs);
    // Morton (Z-order) key of the cell: neighbours in all three directions stay close in memory
    std::uint64_t k = 0;
    for (int bit = 0; bit < 21; ++bit)
      k |= (((cx >> bit) & 1u) << (3 * bit)) | (((cy >> bit) & 1u) << (3 * bit + 1)) | (((cz >> bit) & 1u) << (3 * bit + 2));
    key[b] = k;
  }
  std::vector<int> order(nb);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)]; });
  auto perm = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < nb; ++k) v[k] = old[static_cast<std::size_t>(order[k])];
  };
  std::vector<int> s_o2n(st_.size(), -1);
  std::vector<SphereState> nst;
  std::vector<V3> nxb;
  std::vector<int> nsb, nbeg{0};
  nst.reserve(st_.size());
  for (std::size_t k = 0; k < nb; ++k) {
    const auto b = static_cast<std::size_t>(order[k]);
    for (int s = sbeg_[b]; s < sbeg_[b + 1]; ++s) {
      s_o2n[static_cast<std::size_t>(s)] = static_cast<int>(nst.size());
      nst.push_back(st_[static_cast<std::size_t>(s)]);
      nxb.push_back(xbuild_[static_cast<std::size_t>(s)]);
      nsb.push_back(static_cast<int>(k));
    }
    nbeg.push_back(static_cast<int>(nst.size()));
  }
  perm(X_); perm(V_); perm(L_); perm(W_); perm(Ib_); perm(F_); perm(T_); perm(q_); perm(mass_); perm(scale_);
  perm(mroll_); perm(btmpl_); perm(bmat_); perm(id_);
  st_ = std::move(nst); xbuild_ = std::move(nxb); sbody_ = std::move(nsb); sbeg_ = std::move(nbeg);
  remap_spheres(s_o2n, st_.size());
}

}  // namespace soilsweep::dem
