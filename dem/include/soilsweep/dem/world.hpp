#pragma once
// The simulation state and the time step of the DEM engine: rigid multi-sphere bodies, analytic
// geometries (planes and finite discs), a Verlet pair list with per-pair contact history, and the
// velocity-Verlet / Richardson integrator. run_bevameter() drives one World; tests, `soilsweep
// verify` and the benchmarks build small Worlds directly.
//
// Data layout (STYLE.md habit 4, issue 22). The distance test of the force loop reads one 32-byte
// record per sphere, SpherePos {x, y, z, r}; a touching pair also reads each side's 64-byte
// SphereKin (contact-point velocity, body mass, body angular velocity, 1/I) and one material byte,
// and adds into the 48-byte SphereAcc of each side (one copy per thread). A body of one sphere with
// isotropic inertia (a "lean" body) is integrated directly on those arrays plus its angular momentum
// L_[b]: no body-array copy, no update_sphere. Clumps keep their body arrays (X, V, L, W, q, ...),
// fill SpherePos/SphereKin of their spheres from them and keep the body-frame offset in off_.
// One fused pass per step over the bodies: gather (F = m g + sum of the accumulators), the second
// half kick of the last step, the first half kick of this one, drift, skin check and the zeroing
// of the accumulators; the arithmetic is that of the separate passes it replaces (bit for bit).
//
// Byte budget per sphere-step of a lean sphere, 1 thread (a contact reads i's and j's records):
//   SpherePos 32 + SphereKin 64 + SphereAcc 48 + L 24 + position at the last build 24
//   + material 1 + per body (lean flag 1, sphere start 4) 5 + pair-list row start 4     = 202 B
//   + pair-list entries: 3.88 x (4 j + 1 active + 1 image) + 2.64 touching x 24 history = 86 B
//   = 288 B (was ~560 B: 128 B sphere record, 64 B accumulator, ~250 B of body arrays, the list)
// No copy per thread (each thread owns a range of spheres); clumps add the body arrays (~250 B per body) and
// 24 B of offset per sphere; rolling friction adds 8 B (rolling-torque accumulator).
// Per pair-list entry: 4 (j) + 1 (active flag) + 8*H (history: H = 3 Hertz-Mindlin, 5 EEPA)
// (+1 image code when periodic). Mixed precision (numerics.precision) stores the history in float:
// 4*H, so 2.64 touching x 12 B = 32 B instead of 63 B per lean Hertz sphere-step, and 25 instead of
// 45 B per EEPA entry; and the sphere records in float: SphereKin 64 -> 32 B, SphereAcc 48 -> 24 B.
// Mixed, a lean Hertz sphere-step: 202 - 56 = 146 B + 86 - 31 = 55 B of list = 201 B (target 200 B;
// double 288 B). peer_bench prints bytes_per_sphere 193 -> 137 and bytes_per_pair 30 -> 18 (its
// count leaves out the row start and the per-body bytes).
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "soilsweep/dem/clump.hpp"
#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/contact_law.hpp"
#include "soilsweep/dem/vecmath.hpp"

namespace soilsweep::dem {

// A kinematic geometry. Plane: `point` on it, `normal` (unit) pointing to the particle side;
// particles interact with the half-space behind it. Disc: a finite solid cylinder with centre
// `point`, unit axis `normal`, `radius` and `thickness` (face, side and rim, PHYSICS.md 10).
struct Geometry {
  enum class Kind { Plane, Disc };
  Kind kind = Kind::Plane;
  V3 point, normal{0, 0, 1};
  double radius = 0, thickness = 0;
  V3 velocity;              // translation, m/s (moved by the World every step)
  bool active = true;
  // output of the last force evaluation: force and torque (about `point`) of particles on it
  V3 force, torque;
};

// An array of values R<S> in the run's precision (Precision, config.hpp): R<double> in double, R<float>
// in mixed precision, where R is a record of the force loops (SphereKinT, SphereAccT) or Scalar (a
// contact history value). The hot loops take the typed array (data<S>(), S the history type of their
// instantiation); the rest of the engine goes through get/put, which widen and round.
template <class S>
using Scalar = S;
template <template <class> class R>
class PrecisionArray {
 public:
  using Wide = R<double>;
  void set_precision(Precision p) { mixed_ = p == Precision::Mixed; d_.clear(); f_.clear(); }
  // The stored values in precision p, as a checkpoint of the other precision is read (checkpoint.cpp
  // arr()): each double rounded to float once, or each float widened exactly.
  void convert_to(Precision p) {
    const bool m = p == Precision::Mixed;
    if (m == mixed_) return;
    if (m) {
      f_.resize(d_.size());
      for (std::size_t k = 0; k < d_.size(); ++k) f_[k] = convert<float>(d_[k]);
      std::vector<R<double>>().swap(d_);
    } else {
      d_.resize(f_.size());
      for (std::size_t k = 0; k < f_.size(); ++k) d_[k] = convert<double>(f_[k]);
      std::vector<R<float>>().swap(f_);
    }
    mixed_ = m;
  }
  bool mixed() const { return mixed_; }
  std::size_t size() const { return mixed_ ? f_.size() : d_.size(); }
  void resize(std::size_t n) {
    if (mixed_) f_.resize(n);
    else d_.resize(n);
  }
  void assign_zero(std::size_t n) {
    if (mixed_) f_.assign(n, R<float>{});
    else d_.assign(n, R<double>{});
  }
  Wide get(std::size_t k) const { return mixed_ ? convert<double>(f_[k]) : d_[k]; }
  void put(std::size_t k, const Wide& v) {
    if (mixed_) f_[k] = convert<float>(v);
    else d_[k] = v;
  }
  void zero(std::size_t k) {
    if (mixed_) f_[k] = {};
    else d_[k] = {};
  }
  void copy(std::size_t to, std::size_t from) {
    if (mixed_) f_[to] = f_[from];
    else d_[to] = d_[from];
  }
  template <class Fn>
  void visit(Fn&& fn) {  // fn(the stored vector): permutations, checkpoints
    if (mixed_) fn(f_);
    else fn(d_);
  }
  template <class S>
  R<S>* data() {
    if constexpr (std::is_same_v<S, float>) return f_.data();
    else return d_.data();
  }
  void swap(PrecisionArray& o) { std::swap(mixed_, o.mixed_); d_.swap(o.d_); f_.swap(o.f_); }
  std::size_t bytes_per_record() const { return mixed_ ? sizeof(R<float>) : sizeof(R<double>); }
  // a value of the other precision: a scalar cast, a record's from()
  template <class To, class From>
  static R<To> convert(const R<From>& v) {
    if constexpr (std::is_arithmetic_v<R<From>>) return static_cast<R<To>>(v);
    else return R<To>::from(v);
  }

 private:
  bool mixed_ = false;
  std::vector<R<double>> d_;
  std::vector<R<float>> f_;
};

// Per-entry contact history of a pair or wall list, H values per entry. In float, a tangential spring
// of ~1e-5 m is resolved to ~1e-12 m, below the ~1e-9 m a step adds to it.
using ContactHistory = PrecisionArray<Scalar>;

struct WorldSettings {
  double dt = 1e-5;
  V3 gravity{0, 0, -9.81};
  double skin = 0.001;
  int threads = 1;
  ContactLaw law = ContactLaw::HertzMindlin;
  bool periodic_x = false, periodic_y = false;
  double period_x = 0, period_y = 0;  // domain [0, L) in each periodic direction
  double max_overlap_fraction = 1.5;  // instability bound (overlap / smaller radius), PHYSICS.md 3.8
  double max_speed = 1e30;            // blow-up guard, m/s
  // Re-sort the bodies spatially (sort_spatially) at every this many neighbour rebuilds, 0 = never.
  // Body indices change at a re-sort: only for callers that identify bodies by body_id().
  int resort_rebuilds = 0;
  Precision precision = Precision::Double;  // storage of the contact history (see Precision)
};

// A sphere's state as the rest of the program sees it (assembled by World::sphere()).
struct SphereState {
  double x, y, z, r;
  double vx, vy, vz, m;      // velocity of the sphere centre, mass of its body
  double wx, wy, wz, mat;    // body angular velocity, material index
  double ox, oy, oz, pad;    // world offset from the body centre of mass
};
// Hot per-sphere records of the force loop (see the byte budget above). Positions are always double
// (a step moves a grain ~1e-8 m, below float resolution at 1 m); the kinematic record and the
// accumulators are stored in the run's precision (S = double, or float in mixed precision), and all
// arithmetic on them is double.
struct SpherePos {  // 32 bytes: all a distance test reads
  double x, y, z, r;
};
template <class S>
struct alignas(8 * sizeof(S)) SphereKinT {  // 64 bytes (one cache line) in double, 32 in float: touching pairs only
  S vx, vy, vz, m;      // velocity of the sphere centre, mass of its body
  S wx, wy, wz, inv_i;  // body angular velocity; 1/I for a lean body (unused for clumps)
  template <class U>
  static SphereKinT from(const SphereKinT<U>& k) {
    return {static_cast<S>(k.vx), static_cast<S>(k.vy), static_cast<S>(k.vz), static_cast<S>(k.m),
            static_cast<S>(k.wx), static_cast<S>(k.wy), static_cast<S>(k.wz), static_cast<S>(k.inv_i)};
  }
};
template <class S>
struct SphereAccT {  // 48 bytes per sphere in double, 24 in float
  S fx, fy, fz, tx, ty, tz;  // force, torque about the sphere centre
  template <class U>
  static SphereAccT from(const SphereAccT<U>& a) {
    return {static_cast<S>(a.fx), static_cast<S>(a.fy), static_cast<S>(a.fz),
            static_cast<S>(a.tx), static_cast<S>(a.ty), static_cast<S>(a.tz)};
  }
};
using SphereKin = SphereKinT<double>;
using SphereAcc = SphereAccT<double>;

// Per-sphere records of the force loops in the run's precision.
template <template <class> class R>
using SphereRecords = PrecisionArray<R>;

// The touching entries of a block of rows, as arrays (pair_forces_batched): inputs gathered from
// the records, outputs of the contact law. 128 entries: 40 KB per thread, in L1/L2.
inline constexpr int kBatch = 128;
struct ContactBatch {
  int k[kBatch], i[kBatch], j[kBatch];
  double dx[kBatch], dy[kBatch], dz[kBatch], d2[kBatch], ri[kBatch], rj[kBatch], mi[kBatch], mj[kBatch];
  double vx[kBatch], vy[kBatch], vz[kBatch];           // v_i - v_j
  double wix[kBatch], wiy[kBatch], wiz[kBatch], wjx[kBatch], wjy[kBatch], wjz[kBatch];
  double h[5][kBatch];                                  // contact history, then its new value
  double fx[kBatch], fy[kBatch], fz[kBatch], nx[kBatch], ny[kBatch], nz[kBatch];
  double ai[kBatch], aj[kBatch], fn[kBatch], ovf[kBatch];
  // rolling friction only: the spheres' offsets from their body centres, then the torque magnitudes
  // on i's and j's body (in oix, ojx)
  double oix[kBatch], oiy[kBatch], oiz[kBatch], ojx[kBatch], ojy[kBatch], ojz[kBatch];
};
// A batched contact-law kernel (dem/src/contact/kernels.cpp: one per row of its registry).
using ContactLawsFn = void (*)(ContactBatch&, const PairParams&, int, double);

struct WorldStats {
  std::int64_t rebuilds = 0;
  std::int64_t pairs = 0;          // pair-list entries at the last build
  std::int64_t contacts = 0;       // sphere-sphere contacts at the last force evaluation
  std::int64_t wall_contacts = 0;
  double max_overlap_fraction = 0; // at the last force evaluation
  double peak_overlap_fraction = 0;  // max of max_overlap_fraction since reset_peak_overlap()
  bool batched = false;            // the last force evaluation took the batched loop
  bool wide = false;               // ... with the AVX-512 tier of its contact-law kernels
};

class World {
 public:
  explicit World(const WorldSettings& s);

  int add_material(const Material& m);         // index <= 255
  // Replaces material i (pair and wall parameters are rebuilt before the next force pass; contact
  // histories are kept).
  void set_material(int i, const Material& m);
  const Material& material_at(int i) const { return mats_.at(static_cast<std::size_t>(i)); }
  void set_wall_material(const WallMaterial& w) { wall_ = w; params_dirty_ = true; }
  int add_template(const ClumpTemplate& t);
  const ClumpTemplate& template_at(int t) const { return tmpls_[static_cast<std::size_t>(t)]; }
  // Adds a body of template `tmpl` scaled by `scale` (all lengths) at centre of mass X.
  int add_body(int tmpl, double scale, int material, V3 X, Quat q = {}, V3 V = {}, V3 omega = {});
  int add_geometry(const Geometry& g);
  Geometry& geometry(int g) { return geoms_[static_cast<std::size_t>(g)]; }
  const Geometry& geometry(int g) const { return geoms_[static_cast<std::size_t>(g)]; }
  int num_geometries() const { return static_cast<int>(geoms_.size()); }
  // Call after changing a geometry's position or activity other than through its velocity.
  void geometry_changed() { need_rebuild_ = true; }
  // Deletes the bodies with remove[b] != 0; contact history of the others is kept.
  void remove_bodies(const std::vector<char>& remove);
  // Reorders bodies along a space-filling order of cells (cache locality); history is kept. An
  // order that is already sorted is left as it is (no list rebuild: the run goes on bit for bit).
  void sort_spatially();

  // Checkpoint of the dynamic state (dem/src/checkpoint.cpp): bodies, spheres, geometry motion,
  // pair/wall lists with contact history, time. Materials, templates and geometry shapes are not
  // stored: rebuild them in the same order, then load_state (which checks the counts, the time step,
  // the contact law and the thread count, and throws Error naming `what` for a bad or corrupt file).
  // A restored World of the same precision continues bit for bit as the one that was saved; a file of
  // the other precision is converted (its contact histories rounded to float or widened to double).
  void save_state(std::string& out) const;
  void load_state(const std::string& in, const std::string& what);

  void step(std::int64_t n = 1);
  // Forces for the current state without moving (also done by the first step()).
  void evaluate_forces();

  // --- state access -----------------------------------------------------------------------
  std::size_t num_bodies() const { return X_.size(); }
  std::size_t num_spheres() const { return pos_.size(); }
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double dt() const { return s_.dt; }
  void set_dt(double dt) { s_.dt = dt; }
  // Changes the storage precision of the running world (WorldSettings::precision): the contact histories
  // and the sphere records are converted as a checkpoint of the other precision is read on restore, so a
  // world switched here goes on bit for bit as one restored from its checkpoint into a world of precision
  // p (the bevameter's numerics.penetration_precision: the plate stage in MIXED from a DOUBLE bed).
  void set_precision(Precision p);
  Precision precision() const { return s_.precision; }
  void set_gravity(V3 g) { s_.gravity = g; }
  const WorldSettings& settings() const { return s_; }
  V3 position(std::size_t b) const { return X_[b]; }
  V3 velocity(std::size_t b) const { return V_[b]; }
  V3 omega(std::size_t b) const { return W_[b]; }
  // Overlap / smaller radius of every active contact (sphere-sphere, then wall) at the current
  // positions, for statistics of a stage (percentiles); stats().max_overlap_fraction is the
  // largest at the last force evaluation, stats().peak_overlap_fraction the largest since
  // reset_peak_overlap() (both as the overlap guard computes them, at no extra cost).
  void contact_overlap_fractions(std::vector<double>& out) const;
  void reset_peak_overlap() { stats_.peak_overlap_fraction = 0; }
  V3 angular_momentum(std::size_t b) const { return L_[b]; }
  Quat orientation(std::size_t b) const { return q_[b]; }
  double mass(std::size_t b) const { return mass_[b]; }
  V3 principal_inertia(std::size_t b) const { return Ib_[b]; }
  V3 force(std::size_t b) const { return F_[b]; }
  std::int64_t body_id(std::size_t b) const { return id_[b]; }
  int body_material(std::size_t b) const { return bmat_[b]; }
  void set_velocity(std::size_t b, V3 v) { V_[b] = v; }
  void set_omega(std::size_t b, V3 w);
  std::size_t sphere_begin(std::size_t b) const { return static_cast<std::size_t>(sbeg_[b]); }
  std::size_t sphere_end(std::size_t b) const { return static_cast<std::size_t>(sbeg_[b + 1]); }
  SphereState sphere(std::size_t s) const;
  int sphere_body(std::size_t s) const { return sbody_[s]; }
  double max_sphere_radius() const;
  double min_sphere_radius() const;
  const ClumpTemplate& body_template(std::size_t b) const { return tmpls_[static_cast<std::size_t>(btmpl_[b])]; }
  double body_scale(std::size_t b) const { return scale_[b]; }
  const WorldStats& stats() const { return stats_; }
  const PairParams& pair_params(int mi, int mj);
  const PairParams& wall_params(int mi);

  double kinetic_energy() const;                  // translational + rotational, J
  double elastic_energy();                        // normal elastic energy of all contacts (Hertz), J
  // Bytes of the hot per-sphere and per-pair data (for the benchmark report).
  std::size_t bytes_per_sphere() const;
  std::size_t bytes_per_pair() const;

 private:
  // HT: the contact history's storage type (double, or float in mixed precision)
  template <ContactLaw L, bool Periodic, bool Rolling, class HT>
  void pair_forces(int tid);
  // The same loop in three phases over blocks of rows (forces.cpp): distance tests, the contact
  // laws of the touching entries as one vectorised loop over arrays, the accumulation in entry order
  // (bit-identical to pair_forces). One material only (the parameters are uniform over the block).
  template <ContactLaw L, bool Periodic, bool Rolling, class HT>
  void pair_forces_batched(int tid, ContactLawsFn kernel, bool wide);
  template <ContactLaw L, bool Rolling, class HT>
  void wall_forces(int tid);
  template <class HT>
  void force_loops(int t, ContactLawsFn kernel, bool wide, bool periodic, bool rolling);
  void compute_forces();
  void build_lists();
  void transfer_history();
  void remap_spheres(const std::vector<int>& old_to_new, std::size_t new_count);
  void update_params();
  void update_sphere(std::size_t b);
  void update_sphere(std::size_t b, const M33& R);  // R = qmatrix(q_[b]) (unused for one-sphere bodies)
  template <class IO>
  void visit_arrays(IO& io);
  // the checkpoint header's law word: the contact law, plus 256 + 512 in mixed precision (float
  // histories, float sphere records; files of engine 1.4's mixed precision, 256 alone, have double
  // records and are converted; a double run's files are byte for byte those of before the option)
  std::int32_t law_word() const {
    return static_cast<std::int32_t>(s_.law) + (s_.precision == Precision::Mixed ? 256 + 512 : 0);
  }  // checkpoint.cpp: the state arrays, one list for save and load
  // The fused per-body pass (world.cpp): First = half kick with F_/T_ + drift + zeroing; Middle =
  // gather from the accumulators + two half kicks + drift + zeroing; Last = gather into F_/T_ +
  // half kick, the body arrays of lean bodies brought up to date; Gather = F_/T_ only.
  enum class Pass { First, Middle, Last, Gather };
  void body_pass(Pass mode);
  template <class S>
  void body_pass_t(Pass mode);  // S: the records' scalar type
  void sync_lean_bodies();
  bool is_lean(std::size_t b) const;
  // Threads actually used: the requested count, but at most one per kSpheresPerThread spheres
  // (OpenMP start-up costs more than it saves on small worlds). A function of the requested count
  // and the sphere count only, so runs stay bit-for-bit reproducible for a fixed thread setting.
  int nthreads() const { return threads_now_; }
  static constexpr std::size_t kSpheresPerThread = 3000;
  int requested_threads_ = 1, threads_now_ = 1;

  WorldSettings s_;
  std::vector<Material> mats_;
  WallMaterial wall_;
  std::vector<PairParams> pp_, wp_;  // pp_[mi * nm + mj], wp_[mi]
  bool params_dirty_ = true;
  std::vector<ClumpTemplate> tmpls_;
  std::vector<Geometry> geoms_;
  std::vector<V3> gbuild_;           // geometry positions at the last build

  // bodies
  std::vector<V3> X_, V_, L_, W_, Ib_, F_, T_;
  std::vector<Quat> q_;
  std::vector<double> mass_, scale_, mroll_;
  std::vector<int> btmpl_, sbeg_;
  std::vector<std::uint8_t> bmat_, blean_;
  std::vector<std::int64_t> id_;
  std::int64_t next_id_ = 0;

  // spheres
  std::vector<SpherePos> pos_;
  SphereRecords<SphereKinT> kin_;            // in the run's precision (SphereRecords)
  std::vector<V3> off_;                      // world offset from the body centre (0 for lean bodies)
  std::vector<std::uint8_t> smat_;
  SphereRecords<SphereAccT> acc_;
  std::vector<double> accm_;                 // rolling-torque magnitude (rolling only)
  int acc_zeroed_ = 0;                       // by the last body pass: 1 forces, 2 forces and rolling
  // Threads own contiguous ranges of spheres (row_split_) and write only their own accumulators;
  // a pair whose j lies in a later thread's range goes to the thread's buffer, applied by j's owner
  // after the force loops in thread and entry order (deterministic for a fixed thread count).
  struct alignas(64) Remote {  // one cache line
    std::int64_t j;
    double fx, fy, fz, tx, ty, tz, mroll;  // subtracted from j's force and torque; mroll added
  };
  // A thread's Remote records, written with streaming stores (forces.cpp): whole lines that go to the
  // owner's core without first being fetched for writing from it, where the owner read them last step.
  // Its contents live for one force evaluation; the vector only holds the storage (alignas(64): aligned
  // new), grown by doubling, so that a push writes nothing but its own line.
  class RemoteBuffer {
   public:
    void clear() { n_ = 0; }
    std::size_t size() const { return n_; }
    const Remote* begin() const { return store_.data(); }
    const Remote* end() const { return store_.data() + n_; }
    inline void push(std::int64_t j, double fx, double fy, double fz, double tx, double ty, double tz, double mroll);
   private:
    std::vector<Remote> store_;
    std::size_t n_ = 0;
  };
  std::vector<RemoteBuffer> remote_;  // per thread
  struct RowSums {  // a row's force and torque sums (and rolling-torque magnitude) in the force loops
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0, mr = 0;
  };
  template <bool Rolling, class S>
  void add_pair(RowSums& r, int j, int i1, const V3& n, const V3& F, double ai, double aj, double mri, double mrj,
                RemoteBuffer& remote);
  template <bool Rolling, class S>
  void end_row(const RowSums& r, int i);
  std::vector<ContactBatch> batch_;  // per thread
  int max_row_ = 0;                  // longest pair-list row (entries), at the last build
 public:
  // The batched force loop and the clumps' batched rotation on (default) or off: the same results bit
  // for bit (tests compare them).
  void set_batching(bool on) { batching_ = on; }
  // Whether this CPU runs the batched loop at all (x86-64 with AVX2, or a build for such a CPU).
  static bool batching_supported();
  // The batched loop's distance tests and contact laws, and the clumps' batched rotation, in their
  // AVX-512 tier where the CPU has it (default) or in the AVX2 one: the same results bit for bit (tests
  // compare them).
  void set_wide_kernels(bool on) { wide_kernels_ = on; }
  // Whether this CPU runs the AVX-512 tier (AVX-512 F, DQ, BW and VL).
  static bool wide_kernels_supported();
 private:
  bool batching_ = true;
  bool wide_kernels_ = true;
  bool rolling_ = false;
  std::vector<V3> xbuild_;
  std::vector<int> sbody_;

  // pair list (CSR by sphere i, neighbours j > i sorted) with history; wall list sorted by (i, g)
  std::vector<int> row_, pj_;
  std::vector<std::uint8_t> pact_, pimg_;
  ContactHistory ph_;
  std::vector<int> wi_;
  std::vector<std::uint8_t> wg_, wact_;
  ContactHistory wh_;
  // previous lists, kept for the history transfer of a rebuild
  std::vector<int> orow_, opj_, owi_;
  std::vector<std::uint8_t> opact_, owg_, owact_;
  ContactHistory oph_, owh_;
  std::vector<int> row_split_, wall_split_;  // thread partitions, balanced by entries
  std::vector<V3> gacc_;                     // per thread and geometry: force, torque
  std::vector<double> tmax_;                 // per thread: max overlap fraction
  std::vector<int> tmax_sphere_;
  std::vector<std::int64_t> tcont_, twcont_;

  bool need_rebuild_ = true, forces_valid_ = false;
  std::int64_t sorted_at_rebuild_ = 0;  // stats_.rebuilds at the last sort_spatially()
  double time_ = 0;
  std::int64_t steps_ = 0;
  WorldStats stats_;
};

}  // namespace soilsweep::dem
