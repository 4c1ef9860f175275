// World: bodies, materials, integrator (velocity Verlet + Richardson quaternion, PHYSICS.md 8.4),
// removal and reordering with contact history kept by key.
#include "soilsweep/dem/world.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "soilsweep/dem/engine.hpp"
#include "integrate/rotation_batch.hpp"

namespace soilsweep::dem {

World::World(const WorldSettings& s) : s_(s) {
  if (s_.threads <= 0) s_.threads = omp_get_max_threads();
  requested_threads_ = s_.threads;
  if (!(s_.dt > 0)) throw Error("time step must be > 0");
  if (!(s_.skin > 0)) throw Error("neighbour skin must be > 0");
  for (ContactHistory* h : {&ph_, &wh_, &oph_, &owh_}) h->set_precision(s_.precision);
  kin_.set_precision(s_.precision);
  acc_.set_precision(s_.precision);
}

void World::set_precision(Precision p) {
  if (p == s_.precision) return;
  for (ContactHistory* h : {&ph_, &wh_, &oph_, &owh_}) h->convert_to(p);
  kin_.convert_to(p);
  acc_.convert_to(p);
  acc_zeroed_ = 0;  // as after load_state: the next force pass zeroes the accumulators itself
  s_.precision = p;
}

int World::add_material(const Material& m) {
  if (mats_.size() >= 255) throw Error("too many materials (max 255)");
  mats_.push_back(m);
  params_dirty_ = true;
  return static_cast<int>(mats_.size()) - 1;
}

void World::set_material(int i, const Material& m) {
  mats_.at(static_cast<std::size_t>(i)) = m;
  params_dirty_ = true;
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
  rolling_ = false;
  for (const auto& q : pp_) rolling_ = rolling_ || q.mu_r > 0;
  for (const auto& q : wp_) rolling_ = rolling_ || q.mu_r > 0;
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
  blean_.push_back(is_lean(static_cast<std::size_t>(b)));
  for (std::size_t k = 0; k < t.offsets.size(); ++k) {
    pos_.push_back({0, 0, 0, t.radii[k] * scale});
    kin_.resize(kin_.size() + 1);
    off_.push_back({});
    smat_.push_back(static_cast<std::uint8_t>(material));
    sbody_.push_back(b);
    xbuild_.push_back({});
  }
  sbeg_.push_back(static_cast<int>(pos_.size()));
  update_sphere(static_cast<std::size_t>(b));
  for (std::size_t s = static_cast<std::size_t>(sbeg_[static_cast<std::size_t>(b)]); s < pos_.size(); ++s)
    xbuild_[s] = {pos_[s].x, pos_[s].y, pos_[s].z};
  acc_zeroed_ = 0;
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

bool World::is_lean(std::size_t b) const {
  const V3 ib = Ib_[b];
  return tmpls_[static_cast<std::size_t>(btmpl_[b])].offsets.size() == 1 && ib.x == ib.y && ib.y == ib.z;
}

SphereState World::sphere(std::size_t s) const {
  const SpherePos& p = pos_[s];
  const SphereKin k = kin_.get(s);
  const V3 o = off_[s];
  return {p.x, p.y, p.z, p.r, k.vx, k.vy, k.vz, k.m, k.wx, k.wy, k.wz, static_cast<double>(smat_[s]), o.x, o.y, o.z, 0};
}

// The sphere records of body b from its body arrays (outside step() the body arrays hold the state).
void World::update_sphere(std::size_t b) {
  update_sphere(b, tmpls_[static_cast<std::size_t>(btmpl_[b])].offsets.size() == 1 ? M33{} : qmatrix(q_[b]));
}
void World::update_sphere(std::size_t b, const M33& R) {
  const ClumpTemplate& t = tmpls_[static_cast<std::size_t>(btmpl_[b])];
  const std::size_t s0 = static_cast<std::size_t>(sbeg_[b]);
  const V3 X = X_[b], V = V_[b], W = W_[b];
  const double m = mass_[b], sc = scale_[b];
  if (t.offsets.size() == 1) {
    SpherePos& p = pos_[s0];
    p.x = X.x; p.y = X.y; p.z = X.z;
    kin_.put(s0, {V.x, V.y, V.z, m, W.x, W.y, W.z, blean_[b] ? 1.0 / Ib_[b].x : 0.0});
    off_[s0] = {};
    return;
  }
  for (std::size_t k = 0; k < t.offsets.size(); ++k) {
    const V3 o = mul(R, t.offsets[k] * sc);
    const V3 v = V + cross(W, o);
    SpherePos& p = pos_[s0 + k];
    p.x = X.x + o.x; p.y = X.y + o.y; p.z = X.z + o.z;
    kin_.put(s0 + k, {v.x, v.y, v.z, m, W.x, W.y, W.z, 0.0});
    off_[s0 + k] = o;
  }
}

// The body arrays of the lean bodies from their sphere records (at the end of step()).
void World::sync_lean_bodies() {
  const std::int64_t nb = static_cast<std::int64_t>(X_.size());
#pragma omp parallel for schedule(static) num_threads(nthreads())
  for (std::int64_t bi = 0; bi < nb; ++bi) {
    const auto b = static_cast<std::size_t>(bi);
    if (!blean_[b]) continue;
    const auto s = static_cast<std::size_t>(sbeg_[b]);
    const SpherePos& p = pos_[s];
    const SphereKin k = kin_.get(s);
    X_[b] = {p.x, p.y, p.z};
    V_[b] = {k.vx, k.vy, k.vz};
    W_[b] = {k.wx, k.wy, k.wz};
  }
}

// One pass over the bodies (see world.hpp). The arithmetic is that of the separate passes it
// replaced, in the same order: gather (F = m g + the per-thread accumulators in thread order;
// rolling-torque limit with the angular velocity of the force evaluation), V += h F/m and
// L += h T once per half kick, omega from L, X += dt V, Richardson step for q, skin check.
void World::body_pass(Pass mode) {
  if (kin_.mixed()) body_pass_t<float>(mode);
  else body_pass_t<double>(mode);
}
template <class S>
void World::body_pass_t(Pass mode) {
  const std::int64_t nb = static_cast<std::int64_t>(X_.size());
  const std::size_t ns = pos_.size();
  const int T = nthreads();
  const double dt = s_.dt, h = 0.5 * dt, half_skin2 = 0.25 * s_.skin * s_.skin, vmax2 = s_.max_speed * s_.max_speed;
  const V3 grav = s_.gravity;
  const bool rolling = rolling_, zero = mode == Pass::First || mode == Pass::Middle;
  const bool gather = mode != Pass::First, kick2 = mode == Pass::Middle || mode == Pass::Last;
  const bool kick1 = zero, move = zero, store = mode == Pass::Last || mode == Pass::Gather;
  if (zero) {
    acc_.resize(ns);
    if (rolling) accm_.resize(ns);
  }
  SphereAccT<S>* const acc = acc_.data<S>();
  SphereKinT<S>* const kin = kin_.data<S>();
  int rebuild = 0;
  std::int64_t fast = -1;
  // Blocks of kRotationBatch bodies: the moving anisotropic clumps of a block are rotated together, as
  // one vectorised loop (integrate/rotation_batch.hpp), then finished one by one; every body's
  // arithmetic is the same as one at a time (and as with batching off), only the order of bodies
  // across threads changes, which no result depends on.
  const bool rotate_batched = batching_ && rotation_batch_pays(), rotate_wide = wide_kernels_;
  const std::int64_t nblk = (nb + kRotationBatch - 1) / kRotationBatch;
#pragma omp parallel for schedule(static) num_threads(T) reduction(max : rebuild, fast)
  for (std::int64_t blk = 0; blk < nblk; ++blk) {
    RotationBatch rb;
    int nrot = 0;
    // after the rotation: omega from the rotation matrix the spheres are placed with, the spheres, the
    // skin check and the zeroed accumulators
    auto finish = [&](std::size_t b, bool iso, const V3& ibi) {
      const M33 R = qmatrix(q_[b]);
      if (!iso) W_[b] = omega_from_L(R, L_[b], ibi);
      update_sphere(b, R);
      for (std::size_t s = static_cast<std::size_t>(sbeg_[b]); s < static_cast<std::size_t>(sbeg_[b + 1]); ++s) {
        const double dx = pos_[s].x - xbuild_[s].x, dy = pos_[s].y - xbuild_[s].y, dz = pos_[s].z - xbuild_[s].z;
        if (dx * dx + dy * dy + dz * dz > half_skin2) rebuild = 1;
        acc[s] = {};
        if (rolling) accm_[s] = 0;
      }
    };
    const std::int64_t bend = std::min(nb, (blk + 1) * kRotationBatch);
    for (std::int64_t bi = blk * kRotationBatch; bi < bend; ++bi) {
      const auto b = static_cast<std::size_t>(bi);
      const auto s0 = static_cast<std::size_t>(sbeg_[b]), s1 = static_cast<std::size_t>(sbeg_[b + 1]);
      const bool lean = blean_[b] != 0;
      V3 F, Tq;
      if (!gather) {
        F = F_[b];
        Tq = T_[b];
      } else {
        F = (lean ? static_cast<double>(kin[s0].m) : mass_[b]) * grav;
        Tq = {};
        double M = 0;
        for (std::size_t s = s0; s < s1; ++s) {
          V3 f{}, tq{};
          double m = 0;
          const SphereAccT<S>& a = acc[s];
          f += V3{a.fx, a.fy, a.fz};
          tq += V3{a.tx, a.ty, a.tz};
          if (rolling) m += accm_[s];
          F += f;
          Tq += cross(off_[s], f) + tq;
          M += m;
        }
        if (M > 0) {  // constant directional torque against the body's own spin, never reversing it
          // the angular velocity of the force evaluation: inside step() a lean body's is its record's
          const V3 Wb = lean && mode != Pass::Gather ? V3{kin[s0].wx, kin[s0].wy, kin[s0].wz} : W_[b];
          const double w = norm(Wb);
          if (w > 0) {
            const V3 what = Wb * (1.0 / w);
            const M33 R = qmatrix(q_[b]);
            const V3 wb = mulT(R, what), ib = Ib_[b];
            const double inv = wb.x * wb.x / ib.x + wb.y * wb.y / ib.y + wb.z * wb.z / ib.z;  // w^T I^-1 w
            M = contact::StandardRolling::limited(M, w, dt, inv);
            Tq -= M * what;
          } else {
            M = 0;
          }
        }
        if (store) {
          F_[b] = F;
          T_[b] = Tq;
          mroll_[b] = M;
        }
      }
      if (mode == Pass::Gather) continue;
      if (lean) {
        SpherePos& p = pos_[s0];
        SphereKinT<S>& k = kin[s0];
        // outside step() the body arrays hold the velocity (set_velocity writes only them)
        V3 V = kick2 ? V3{k.vx, k.vy, k.vz} : V_[b], L = L_[b];
        const double m = k.m;
        if (kick2) {
          V += (h / m) * F;
          L += h * Tq;
        }
        if (kick1) {
          V += (h / m) * F;
          L += h * Tq;
        }
        const V3 W = L * k.inv_i;
        L_[b] = L;
        if (!move) {  // Last: the body arrays get the state; the records keep the velocities of the
          X_[b] = {p.x, p.y, p.z};  // force evaluation, as update_sphere left them before
          V_[b] = V;
          W_[b] = W;
          continue;
        }
        k.vx = V.x; k.vy = V.y; k.vz = V.z;
        k.wx = W.x; k.wy = W.y; k.wz = W.z;
        const double v2 = dot(V, V);
        if (!(v2 <= vmax2)) fast = std::max<std::int64_t>(fast, bi);
        V3 X{p.x, p.y, p.z};
        X += dt * V;
        p.x = X.x; p.y = X.y; p.z = X.z;
        const V3 xb = xbuild_[s0];
        const double dx = X.x - xb.x, dy = X.y - xb.y, dz = X.z - xb.z;
        if (dx * dx + dy * dy + dz * dz > half_skin2) rebuild = 1;
        acc[s0] = {};
        if (rolling) accm_[s0] = 0;
        continue;
      }
      const V3 ib = Ib_[b];
      const bool iso = ib.x == ib.y && ib.y == ib.z;
      const int kicks = (kick2 ? 1 : 0) + (kick1 ? 1 : 0);
      for (int q = 0; q < kicks; ++q) {
        V_[b] += (h / mass_[b]) * F;
        L_[b] += h * Tq;
      }
      // omega from L; a moving anisotropic body's is computed once, after its rotation (the one of
      // the rotation matrix its spheres are placed with)
      const V3 ibi = iso ? V3{} : inverse(ib);
      if (iso) W_[b] = L_[b] * (1.0 / ib.x);
      else if (!move) W_[b] = omega_from_L(q_[b], L_[b], ibi);
      if (!move) continue;
      const double v2 = dot(V_[b], V_[b]);
      if (!(v2 <= vmax2)) fast = std::max<std::int64_t>(fast, bi);
      X_[b] += dt * V_[b];
      if (!iso && rotate_batched) {  // rotated with the block's other clumps below
        const Quat q = q_[b];
        const V3 L = L_[b];
        rb.body[nrot] = static_cast<int>(b);
        rb.qw[nrot] = q.w; rb.qx[nrot] = q.x; rb.qy[nrot] = q.y; rb.qz[nrot] = q.z;
        rb.lx[nrot] = L.x; rb.ly[nrot] = L.y; rb.lz[nrot] = L.z;
        rb.ix[nrot] = ibi.x; rb.iy[nrot] = ibi.y; rb.iz[nrot] = ibi.z;
        ++nrot;
        continue;
      }
      if (!iso) q_[b] = richardson(q_[b], L_[b], ibi, dt);
      finish(b, iso, ibi);
    }
    if (nrot > 0) {
      richardson_batch(rb, nrot, dt, rotate_wide);
      for (int c = 0; c < nrot; ++c) {
        const auto b = static_cast<std::size_t>(rb.body[c]);
        q_[b] = {rb.qw[c], rb.qx[c], rb.qy[c], rb.qz[c]};
        finish(b, false, V3{rb.ix[c], rb.iy[c], rb.iz[c]});
      }
    }
  }
  if (zero) acc_zeroed_ = rolling ? 2 : 1;
  if (fast >= 0) {
    sync_lean_bodies();
    const auto b = static_cast<std::size_t>(fast);
    throw Error("blow-up at step " + std::to_string(steps_) + " (t = " + std::to_string(time_) + " s): particle " +
                std::to_string(id_[b]) + " moves at " + std::to_string(norm(V_[b])) + " m/s (limit " +
                std::to_string(s_.max_speed) + " m/s): the integration is unstable (runaway or NaN velocity); reduce the time step");
  }
  if (!move) return;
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
  body_pass(Pass::Gather);
  forces_valid_ = true;
}

// Velocity Verlet: per step, half kick, drift, forces, half kick; the second half kick of a step
// and the first of the next are one pass (body_pass), with the time counters of the old order.
void World::step(std::int64_t n) {
  if (!forces_valid_) evaluate_forces();
  if (n <= 0) return;
  try {
    for (std::int64_t k = 0; k < n; ++k) {
      body_pass(k == 0 ? Pass::First : Pass::Middle);
      compute_forces();
      if (k + 1 < n) {
        time_ += s_.dt;
        ++steps_;
      }
    }
    body_pass(Pass::Last);
  } catch (...) {
    sync_lean_bodies();
    throw;
  }
  time_ += s_.dt;
  ++steps_;
}

double World::kinetic_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < X_.size(); ++b) e += 0.5 * mass_[b] * dot(V_[b], V_[b]) + 0.5 * dot(W_[b], L_[b]);
  return e;
}

double World::max_sphere_radius() const {
  double r = 0;
  for (const auto& s : pos_) r = std::max(r, s.r);
  return r;
}
double World::min_sphere_radius() const {
  double r = 1e300;
  for (const auto& s : pos_) r = std::min(r, s.r);
  return r;
}

std::size_t World::bytes_per_sphere() const {
  // SpherePos + SphereKin + accumulators + position at the last build + angular momentum + material
  return sizeof(SpherePos) + kin_.bytes_per_record() + acc_.bytes_per_record() + 2 * sizeof(V3) + 1;
}
std::size_t World::bytes_per_pair() const {
  const std::size_t h = s_.law == ContactLaw::Eepa ? 5 : 3;
  return sizeof(int) + 1 + ph_.bytes_per_record() * h + ((s_.periodic_x || s_.periodic_y) ? 1 : 0);
}

void World::remove_bodies(const std::vector<char>& remove) {
  std::vector<int> s_o2n(pos_.size(), -1);
  std::size_t nb = 0, ns = 0;
  std::vector<int> nsbeg{0};
  for (std::size_t b = 0; b < X_.size(); ++b) {
    if (b < remove.size() && remove[b]) continue;
    X_[nb] = X_[b]; V_[nb] = V_[b]; L_[nb] = L_[b]; W_[nb] = W_[b]; Ib_[nb] = Ib_[b];
    F_[nb] = F_[b]; T_[nb] = T_[b]; q_[nb] = q_[b]; mass_[nb] = mass_[b]; scale_[nb] = scale_[b];
    mroll_[nb] = mroll_[b]; btmpl_[nb] = btmpl_[b]; bmat_[nb] = bmat_[b]; blean_[nb] = blean_[b]; id_[nb] = id_[b];
    for (int s = sbeg_[b]; s < sbeg_[b + 1]; ++s) {
      const auto si = static_cast<std::size_t>(s);
      s_o2n[si] = static_cast<int>(ns);
      pos_[ns] = pos_[si]; kin_.copy(ns, si); off_[ns] = off_[si]; smat_[ns] = smat_[si];
      xbuild_[ns] = xbuild_[si]; sbody_[ns] = static_cast<int>(nb);
      ++ns;
    }
    nsbeg.push_back(static_cast<int>(ns));
    ++nb;
  }
  X_.resize(nb); V_.resize(nb); L_.resize(nb); W_.resize(nb); Ib_.resize(nb); F_.resize(nb); T_.resize(nb);
  q_.resize(nb); mass_.resize(nb); scale_.resize(nb); mroll_.resize(nb); btmpl_.resize(nb); bmat_.resize(nb);
  blean_.resize(nb); id_.resize(nb);
  pos_.resize(ns); kin_.resize(ns); off_.resize(ns); smat_.resize(ns); xbuild_.resize(ns); sbody_.resize(ns);
  acc_zeroed_ = 0;
  sbeg_ = nsbeg;
  remap_spheres(s_o2n, ns);
  // F_ and T_ were compacted with the bodies: the next half kick uses the forces of the last
  // evaluation (for the remaining bodies, contacts with removed ones included for that half step).
}

void World::sort_spatially() {
  const std::size_t nb = X_.size();
  if (nb < 2) return;
  sorted_at_rebuild_ = stats_.rebuilds;
  const double cs = 2 * max_sphere_radius() + s_.skin;
  // inside step() (a re-sort at a rebuild) a lean body's centre is its sphere record
  std::vector<V3> X(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const SpherePos& p = pos_[static_cast<std::size_t>(sbeg_[b])];
    X[b] = blean_[b] ? V3{p.x, p.y, p.z} : X_[b];
  }
  V3 lo{1e300, 1e300, 1e300};
  for (const auto& x : X) lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
  std::vector<std::uint64_t> key(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto cx = static_cast<std::uint64_t>((X[b].x - lo.x) / cs), cy = static_cast<std::uint64_t>((X[b].y - lo.y) / cs),
               cz = static_cast<std::uint64_t>((X[b].z - lo.z) / cs);
    // Morton (Z-order) key of the cell: neighbours in all three directions stay close in memory
    std::uint64_t k = 0;
    for (int bit = 0; bit < 21; ++bit)
      k |= (((cx >> bit) & 1u) << (3 * bit)) | (((cy >> bit) & 1u) << (3 * bit + 1)) | (((cz >> bit) & 1u) << (3 * bit + 2));
    key[b] = k;
  }
  std::vector<int> order(nb);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)]; });
  bool identity = true;
  for (std::size_t k = 0; k < nb && identity; ++k) identity = order[k] == static_cast<int>(k);
  if (identity) return;
  auto perm = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < nb; ++k) v[k] = old[static_cast<std::size_t>(order[k])];
  };
  const std::size_t ns = pos_.size();
  std::vector<int> s_o2n(ns, -1), s_order;
  std::vector<int> nsb, nbeg{0};
  s_order.reserve(ns);
  for (std::size_t k = 0; k < nb; ++k) {
    const auto b = static_cast<std::size_t>(order[k]);
    for (int s = sbeg_[b]; s < sbeg_[b + 1]; ++s) {
      s_o2n[static_cast<std::size_t>(s)] = static_cast<int>(s_order.size());
      s_order.push_back(s);
      nsb.push_back(static_cast<int>(k));
    }
    nbeg.push_back(static_cast<int>(s_order.size()));
  }
  auto sperm = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < ns; ++k) v[k] = old[static_cast<std::size_t>(s_order[k])];
  };
  perm(X_); perm(V_); perm(L_); perm(W_); perm(Ib_); perm(F_); perm(T_); perm(q_); perm(mass_); perm(scale_);
  perm(mroll_); perm(btmpl_); perm(bmat_); perm(blean_); perm(id_);
  sperm(pos_); kin_.visit(sperm); sperm(off_); sperm(smat_); sperm(xbuild_);
  sbody_ = std::move(nsb); sbeg_ = std::move(nbeg);
  acc_zeroed_ = 0;
  remap_spheres(s_o2n, ns);
}

}  // namespace soilsweep::dem
