// Checkpoints of a World's dynamic state (bed reuse across a sweep, issue 8 item 4).
//
// What is stored: every array the next step reads — bodies (position, velocity, angular momentum and
// velocity, orientation, mass properties, forces of the last evaluation), spheres, the pair and wall
// lists with their contact history and thread partitions, geometry motion (position, velocity,
// activity, last forces), time, step count and the rebuild flags. What is not stored: materials,
// templates and geometry shapes (radius, thickness, normal) — the caller rebuilds them in the same
// order from its own configuration, which is how a bevameter run restores a pre-compressed bed and
// then uses its own plate diameter. A restored World continues bit for bit as the original did.
//
// Format: "SSWCKPT2" (2: the lean sphere records of issue 22), u64 payload length, payload, u64 FNV-1a hash of the payload. Little-endian
// host layout (the file is a cache, read back by the same binary on the same kind of machine).
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {
namespace {

constexpr char kMagic[8] = {'S', 'S', 'W', 'C', 'K', 'P', 'T', '2'};

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

// The number of members of an aggregate: the most initialisers its braces take (each member, a nested
// aggregate too, takes one AnyField). Writer::fields checks its list of members against it, so a member
// added to a record is caught even where it fits in the record's padding (sizeof would not change).
struct AnyField {
  template <class T>
  operator T() const;  // unevaluated only
};
template <class T, class... A>
constexpr std::size_t aggregate_members() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) return aggregate_members<T, A..., AnyField>();
  else return sizeof...(A);
}

struct Writer {
  std::string& out;
  // a file is written in the run's precision (the header's law word says which); for arr() only
  static constexpr bool mixed_file = false, float_records_file = false;
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  // v as pod() writes it, but with every byte outside the named members zero: a struct's padding
  // holds whatever the memory held, and two equal states are to give equal files
  template <class T, class... M>
  void fields(const T& v, M T::*... m) {
    static_assert(std::is_trivially_copyable_v<T>);
    static_assert(aggregate_members<T>() == sizeof...(M), "fields(): name every member of the record");
    unsigned char img[sizeof(T)] = {};
    const auto* base = reinterpret_cast<const unsigned char*>(&v);
    ((std::memcpy(img + (reinterpret_cast<const unsigned char*>(&(v.*m)) - base), &(v.*m), sizeof(v.*m))), ...);
    out.append(reinterpret_cast<const char*>(img), sizeof(T));
  }
};

struct Reader {
  const char* p;
  const char* end;
  const std::string& what;
  bool mixed_file = false;          // the file's contact histories are float (the header's law word: 256)
  bool float_records_file = false;  // its sphere records are float (512; mixed files before them: double)
  [[noreturn]] void bad(const std::string& why) const { throw Error(what + ": checkpoint " + why); }
  template <class T>
  void pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (static_cast<std::size_t>(end - p) < sizeof(T)) bad("is truncated");
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > static_cast<std::uint64_t>(end - p) / sizeof(T)) bad("is truncated (array of " + std::to_string(n) + ")");
    v.resize(static_cast<std::size_t>(n));
    if (n) std::memcpy(v.data(), p, static_cast<std::size_t>(n) * sizeof(T));
    p += n * sizeof(T);
  }
};

struct GeometryMotion {
  V3 point, velocity, force, torque;
  std::uint8_t active;
};
// the members save_state writes by name (Writer::fields): a new member must join the lists there
// (fields() counts them); the sizes pin the file layout
static_assert(aggregate_members<GeometryMotion>() == 5 && aggregate_members<WorldStats>() == 8);
static_assert(sizeof(GeometryMotion) == 4 * sizeof(V3) + 8, "GeometryMotion changed: update save_state");
static_assert(sizeof(WorldStats) == 6 * 8 + 8, "WorldStats changed: update save_state");

// A precision array (contact histories, sphere records) as it is stored: in the run's precision. A
// file of the other precision (`file_float`: the header's law word, 256 for the histories, 512 for the
// records; mixed files before the float records have double records) is converted as it is read: a
// double bed restored into a mixed run rounds each value to float once; a mixed bed into a double run
// widens them exactly.
template <template <class> class R>
void arr(Writer& io, PrecisionArray<R>& v, bool) {
  v.visit([&](auto& vec) { io.vec(vec); });
}
template <template <class> class R>
void arr(Reader& io, PrecisionArray<R>& v, bool file_float) {
  if (file_float == v.mixed()) {
    v.visit([&](auto& vec) { io.vec(vec); });
    return;
  }
  if (file_float) {
    std::vector<R<float>> f;
    io.vec(f);
    v.resize(f.size());
    for (std::size_t k = 0; k < f.size(); ++k) v.put(k, PrecisionArray<R>::template convert<double>(f[k]));
  } else {
    std::vector<R<double>> d;
    io.vec(d);
    v.resize(d.size());
    for (std::size_t k = 0; k < d.size(); ++k) v.put(k, d[k]);
  }
}

}  // namespace

// The arrays of the state, in file order: one list for writing and reading.
template <class IO>
void World::visit_arrays(IO& io) {
  io.vec(gbuild_);
  io.vec(X_); io.vec(V_); io.vec(L_); io.vec(W_); io.vec(Ib_); io.vec(F_); io.vec(T_);
  io.vec(q_);
  io.vec(mass_); io.vec(scale_); io.vec(mroll_);
  io.vec(btmpl_); io.vec(sbeg_); io.vec(bmat_); io.vec(id_);
  io.pod(next_id_);
  io.pod(sorted_at_rebuild_);
  io.vec(pos_); arr(io, kin_, io.float_records_file); io.vec(off_); io.vec(smat_); io.vec(xbuild_); io.vec(sbody_);
  io.vec(row_); io.vec(pj_); io.vec(pact_); io.vec(pimg_); arr(io, ph_, io.mixed_file);
  io.vec(wi_); io.vec(wg_); io.vec(wact_); arr(io, wh_, io.mixed_file);
  io.vec(row_split_); io.vec(wall_split_);
}

void World::save_state(std::string& out) const {
  std::string payload;
  Writer w{payload};
  w.pod(static_cast<std::uint64_t>(mats_.size()));
  w.pod(static_cast<std::uint64_t>(tmpls_.size()));
  w.pod(static_cast<std::uint64_t>(geoms_.size()));
  w.pod(s_.dt);
  w.pod(law_word());
  w.pod(static_cast<std::int32_t>(requested_threads_));
  w.pod(static_cast<std::int32_t>(threads_now_));
  w.pod(static_cast<std::uint64_t>(geoms_.size()));  // as vec() of GeometryMotion, padding zero
  for (const auto& g : geoms_) {
    const GeometryMotion m{g.point, g.velocity, g.force, g.torque, static_cast<std::uint8_t>(g.active)};
    w.fields(m, &GeometryMotion::point, &GeometryMotion::velocity, &GeometryMotion::force, &GeometryMotion::torque,
             &GeometryMotion::active);
  }
  const_cast<World*>(this)->visit_arrays(w);
  w.pod(static_cast<std::uint8_t>(need_rebuild_));
  w.pod(static_cast<std::uint8_t>(forces_valid_));
  w.pod(time_);
  w.pod(steps_);
  w.fields(stats_, &WorldStats::rebuilds, &WorldStats::pairs, &WorldStats::contacts, &WorldStats::wall_contacts,
           &WorldStats::max_overlap_fraction, &WorldStats::peak_overlap_fraction, &WorldStats::batched, &WorldStats::wide);
  out.assign(kMagic, sizeof kMagic);
  Writer o{out};
  o.pod(static_cast<std::uint64_t>(payload.size()));
  out += payload;
  o.pod(fnv1a(payload.data(), payload.size()));
}

void World::load_state(const std::string& in, const std::string& what) {
  max_row_ = kBatch + 1;  // the restored list's rows are not measured: unbatched until the next build
  if (in.size() < sizeof kMagic + 16 || std::memcmp(in.data(), kMagic, sizeof kMagic) != 0)
    throw Error(what + ": not a soilsweep checkpoint (expected the SSWCKPT2 header)");
  std::uint64_t n = 0, h = 0;
  std::memcpy(&n, in.data() + sizeof kMagic, 8);
  if (n != in.size() - sizeof kMagic - 16) throw Error(what + ": checkpoint is truncated or has trailing bytes");
  const char* payload = in.data() + sizeof kMagic + 8;
  std::memcpy(&h, payload + n, 8);
  if (h != fnv1a(payload, static_cast<std::size_t>(n))) throw Error(what + ": checkpoint hash does not match (corrupted)");
  Reader r{payload, payload + n, what};
  std::uint64_t nm = 0, nt = 0, ng = 0;
  double dt = 0;
  std::int32_t law = 0, req = 0, now = 0;
  r.pod(nm); r.pod(nt); r.pod(ng); r.pod(dt); r.pod(law); r.pod(req); r.pod(now);
  if (nm != mats_.size() || nt != tmpls_.size() || ng != geoms_.size())
    r.bad("was written for " + std::to_string(nm) + " materials, " + std::to_string(nt) + " templates, " +
          std::to_string(ng) + " geometries; this world has " + std::to_string(mats_.size()) + ", " +
          std::to_string(tmpls_.size()) + ", " + std::to_string(geoms_.size()));
  if (dt != s_.dt || (law & 255) != (law_word() & 255) || req != requested_threads_)
    r.bad("was written with another time step, contact law or thread count");
  r.mixed_file = (law & 256) != 0;
  r.float_records_file = (law & 512) != 0;
  std::vector<GeometryMotion> gm;
  r.vec(gm);
  if (gm.size() != geoms_.size()) r.bad("geometry count differs");
  for (std::size_t g = 0; g < gm.size(); ++g) {
    geoms_[g].point = gm[g].point;
    geoms_[g].velocity = gm[g].velocity;
    geoms_[g].force = gm[g].force;
    geoms_[g].torque = gm[g].torque;
    geoms_[g].active = gm[g].active != 0;
  }
  visit_arrays(r);
  std::uint8_t nr = 0, fv = 0;
  r.pod(nr); r.pod(fv);
  r.pod(time_);
  r.pod(steps_);
  r.pod(stats_);
  // WorldStats::wide sits where a checkpoint of before it has padding (any byte): a bool only when 1
  std::uint8_t wide_byte = 0;
  std::memcpy(&wide_byte, &stats_.wide, 1);
  stats_.wide = wide_byte == 1;
  if (r.p != r.end) r.bad("has trailing data");
  // consistency of what the loops index with
  const std::size_t nb = X_.size(), ns = pos_.size();
  if (V_.size() != nb || L_.size() != nb || W_.size() != nb || Ib_.size() != nb || F_.size() != nb || T_.size() != nb ||
      q_.size() != nb || mass_.size() != nb || scale_.size() != nb || mroll_.size() != nb || btmpl_.size() != nb ||
      bmat_.size() != nb || id_.size() != nb || sbeg_.size() != nb + 1 || xbuild_.size() != ns || kin_.size() != ns ||
      off_.size() != ns || smat_.size() != ns ||
      sbody_.size() != ns || gbuild_.size() != geoms_.size() || (!row_.empty() && row_.size() != ns + 1))
    r.bad("arrays have inconsistent sizes");
  for (int t : btmpl_)
    if (t < 0 || static_cast<std::size_t>(t) >= tmpls_.size()) r.bad("refers to a template that does not exist");
  for (auto m : bmat_)
    if (m >= mats_.size()) r.bad("refers to a material that does not exist");
  for (int b : sbody_)
    if (b < 0 || static_cast<std::size_t>(b) >= nb) r.bad("refers to a body that does not exist");
  for (int j : pj_)
    if (j < 0 || static_cast<std::size_t>(j) >= ns) r.bad("pair list refers to a sphere that does not exist");
  for (int i : wi_)
    if (i < 0 || static_cast<std::size_t>(i) >= ns) r.bad("wall list refers to a sphere that does not exist");
  for (auto g : wg_)
    if (g >= geoms_.size()) r.bad("wall list refers to a geometry that does not exist");
  threads_now_ = now;
  need_rebuild_ = nr != 0;
  forces_valid_ = fv != 0;
  for (int m : smat_)
    if (static_cast<std::size_t>(m) >= mats_.size()) r.bad("refers to a material that does not exist");
  for (std::size_t b = 0; b + 1 < sbeg_.size(); ++b)
    if (sbeg_[b] < 0 || sbeg_[b] > sbeg_[b + 1] || static_cast<std::size_t>(sbeg_[b + 1]) > ns) r.bad("sphere ranges are inconsistent");
  blean_.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) blean_[b] = is_lean(b);
  acc_zeroed_ = 0;
  params_dirty_ = true;
}

}  // namespace soilsweep::dem
