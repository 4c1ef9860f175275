// Random non-overlapping insertion, porosity by union-volume sampling, bed connectivity, VTK frames.
#include "soilsweep/dem/bed.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <unordered_map>
#include <vector>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {
namespace {

struct Ball {
  double x, y, z, r;
};

// Sparse uniform grid keyed by integer cell coordinates: the insertion's and the porosity probe's
// balls, and detached_bodies' sphere indices.
template <class T>
class CellGrid {
 public:
  explicit CellGrid(double cell) : cs_(cell) {}
  void add(double x, double y, double z, const T& item) { cells_[key(ix(x), ix(y), ix(z))].push_back(item); }
  // Calls stop(item) for every item in the 27 cells around (x, y, z), z slowest, in insertion order
  // within a cell, until it returns true; returns whether it did.
  template <class F>
  bool any_near(double x, double y, double z, F&& stop) const {
    const int cx = ix(x), cy = ix(y), cz = ix(z);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (const T& item : it->second)
            if (stop(item)) return true;
        }
    return false;
  }

 private:
  int ix(double v) const { return static_cast<int>(std::floor(v / cs_)); }
  static std::int64_t key(int x, int y, int z) {
    return (static_cast<std::int64_t>(x + (1 << 20)) << 42) ^ (static_cast<std::int64_t>(y + (1 << 20)) << 21) ^
           static_cast<std::int64_t>(z + (1 << 20));
  }
  double cs_;
  std::unordered_map<std::int64_t, std::vector<T>> cells_;
};

// The balls of the insertion and the porosity probe.
class BallGrid {
 public:
  explicit BallGrid(double cell) : grid_(cell) {}
  void add(const Ball& b) { grid_.add(b.x, b.y, b.z, b); }
  bool overlaps(const Ball& b) const {
    return grid_.any_near(b.x, b.y, b.z, [&](const Ball& o) {
      const double ex = b.x - o.x, ey = b.y - o.y, ez = b.z - o.z, rr = b.r + o.r;
      return ex * ex + ey * ey + ez * ez < rr * rr;
    });
  }
  // true when point p lies inside any ball (balls no larger than half a cell)
  bool contains(double x, double y, double z) const {
    return grid_.any_near(x, y, z, [&](const Ball& o) {
      const double ex = x - o.x, ey = y - o.y, ez = z - o.z;
      return ex * ex + ey * ey + ez * ez <= o.r * o.r;
    });
  }

 private:
  CellGrid<Ball> grid_;
};

}  // namespace

double draw_scale(const SizeDistribution& d, std::mt19937_64& rng) {
  if (d.sd <= 0) return d.mean;
  std::normal_distribution<double> nd(d.mean, d.sd);
  for (int k = 0; k < 100000; ++k) {
    const double s = nd(rng);
    if (s >= d.min && s <= d.max) return s;
  }
  throw Error("particle.size: no draw inside [min, max] after 100000 tries");
}

Quat random_orientation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2 * M_PI * u(rng), u3 = 2 * M_PI * u(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return {a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)};
}

double insert_random(World& w, int tmpl, int mat, const SizeDistribution& size, std::int64_t count, V3 lo, V3 hi,
                     std::mt19937_64& rng, int attempts) {
  const std::size_t before = w.num_bodies();
  double rmax = w.num_spheres() ? w.max_sphere_radius() : 0.0;
  const ClumpTemplate& t = w.template_at(tmpl);
  const std::vector<V3>& offs = t.offsets;
  const std::vector<double>& radii = t.radii;
  double rt = 0;
  for (double r : radii) rt = std::max(rt, r);
  const double smax = size.sd > 0 ? size.max : size.mean;
  rmax = std::max(rmax, rt * smax);
  BallGrid grid(2 * rmax);
  for (std::size_t s = 0; s < w.num_spheres(); ++s) {
    const SphereState& p = w.sphere(s);
    if (p.z + p.r > lo.z - 2 * rmax) grid.add({p.x, p.y, p.z, p.r});
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Ball> cand;
  for (std::int64_t n = 0; n < count; ++n) {
    const double s = draw_scale(size, rng);
    bool placed = false;
    for (int tries = 0; !placed; ++tries) {
      if (tries == attempts) {
        hi.z = lo.z + 1.1 * (hi.z - lo.z);
        tries = 0;
      }
      const Quat q = random_orientation(rng);
      const V3 X{lo.x + (hi.x - lo.x) * u(rng), lo.y + (hi.y - lo.y) * u(rng), lo.z + (hi.z - lo.z) * u(rng)};
      cand.clear();
      bool ok = true;
      for (std::size_t k = 0; k < offs.size() && ok; ++k) {
        const V3 c = X + rotate(q, offs[k] * s);
        const double r = radii[k] * s;
        ok = c.x - r >= lo.x && c.x + r <= hi.x && c.y - r >= lo.y && c.y + r <= hi.y && c.z - r >= lo.z &&
             c.z + r <= hi.z;
        cand.push_back({c.x, c.y, c.z, r});
      }
      for (std::size_t k = 0; k < cand.size() && ok; ++k) ok = !grid.overlaps(cand[k]);
      if (!ok) continue;
      w.add_body(tmpl, s, mat, X, q);
      for (const Ball& c : cand) grid.add(c);
      placed = true;
    }
  }
  spdlog::debug("inserted {} particles, region top {:.3f} m", w.num_bodies() - before, hi.z);
  return hi.z;
}

Porosity measure_porosity(const World& w, double cx, double cy, double radius, double z_lo, double z_hi,
                          std::int64_t samples, std::uint64_t seed) {
  Porosity p;
  p.region_radius = radius;
  p.z_lo = z_lo;
  p.z_hi = z_hi;
  p.samples = samples;
  if (!(z_hi > z_lo) || !(radius > 0)) throw Error("porosity region is empty (bed too thin for the margins)");
  const double rmax = w.max_sphere_radius();
  BallGrid grid(2 * rmax);
  for (std::size_t s = 0; s < w.num_spheres(); ++s) {
    const SphereState& b = w.sphere(s);
    const double dx = b.x - cx, dy = b.y - cy;
    if (b.z + b.r < z_lo || b.z - b.r > z_hi || std::sqrt(dx * dx + dy * dy) > radius + b.r) continue;
    grid.add({b.x, b.y, b.z, b.r});
  }
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::int64_t solid = 0;
  for (std::int64_t k = 0; k < samples; ++k) {
    // uniform in the disc: r = R sqrt(u)
    const double rr = radius * std::sqrt(u(rng)), th = 2 * M_PI * u(rng), z = z_lo + (z_hi - z_lo) * u(rng);
    if (grid.contains(cx + rr * std::cos(th), cy + rr * std::sin(th), z)) ++solid;
  }
  const double phi = static_cast<double>(solid) / static_cast<double>(samples);
  p.union_sampled = 1 - phi;
  p.stderr_ = std::sqrt(phi * (1 - phi) / static_cast<double>(samples));
  const double vol = M_PI * radius * radius * (z_hi - z_lo);
  double vs = 0;
  for (std::size_t b = 0; b < w.num_bodies(); ++b) {
    const V3 X = w.position(b);
    const double dx = X.x - cx, dy = X.y - cy;
    if (X.z < z_lo || X.z > z_hi || dx * dx + dy * dy > radius * radius) continue;
    const double s = w.body_scale(b);
    vs += w.body_template(b).volume_m3 * s * s * s;
  }
  p.mass_based = 1 - vs / vol;
  return p;
}

std::vector<char> detached_bodies(const World& w, double floor_z, double gap) {
  const std::size_t nb = w.num_bodies(), ns = w.num_spheres();
  std::vector<char> remove(nb, 1);
  if (nb == 0) return remove;
  CellGrid<std::size_t> cells(2 * w.max_sphere_radius() + gap);
  for (std::size_t s = 0; s < ns; ++s) cells.add(w.sphere(s).x, w.sphere(s).y, w.sphere(s).z, s);
  // breadth-first from the bodies on the floor, through touching spheres
  std::vector<std::size_t> queue;
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t s = w.sphere_begin(b); s < w.sphere_end(b); ++s)
      if (w.sphere(s).z - w.sphere(s).r <= floor_z + gap) {
        remove[b] = 0;
        queue.push_back(b);
        break;
      }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t b = queue[head];
    for (std::size_t s = w.sphere_begin(b); s < w.sphere_end(b); ++s) {
      const SphereState& p = w.sphere(s);
      cells.any_near(p.x, p.y, p.z, [&](std::size_t o) {
        const auto ob = static_cast<std::size_t>(w.sphere_body(o));
        if (!remove[ob]) return false;
        const SphereState& q = w.sphere(o);
        const double ex = p.x - q.x, ey = p.y - q.y, ez = p.z - q.z, rr = p.r + q.r + gap;
        if (ex * ex + ey * ey + ez * ez <= rr * rr) {
          remove[ob] = 0;
          queue.push_back(ob);
        }
        return false;  // visit every neighbour
      });
    }
  }
  return remove;
}

void write_vtk(const World& w, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw Error("cannot write VTK file " + path);
  const std::size_t n = w.num_spheres();
  f << "# vtk DataFile Version 3.0\nsoilsweep spheres t=" << w.time() << "\nASCII\nDATASET POLYDATA\nPOINTS " << n
    << " double\n";
  for (std::size_t s = 0; s < n; ++s) f << w.sphere(s).x << ' ' << w.sphere(s).y << ' ' << w.sphere(s).z << '\n';
  f << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t s = 0; s < n; ++s) f << "1 " << s << '\n';
  f << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (std::size_t s = 0; s < n; ++s) f << w.sphere(s).r << '\n';
  f << "SCALARS particle_id int 1\nLOOKUP_TABLE default\n";
  for (std::size_t s = 0; s < n; ++s) f << w.body_id(static_cast<std::size_t>(w.sphere_body(s))) << '\n';
  f << "VECTORS velocity double\n";
  for (std::size_t s = 0; s < n; ++s) f << w.sphere(s).vx << ' ' << w.sphere(s).vy << ' ' << w.sphere(s).vz << '\n';
}

}  // namespace soilsweep::dem
