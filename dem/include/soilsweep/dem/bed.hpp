#pragma once
// Bed preparation helpers and probes used by run_bevameter (and by tests/benchmarks):
// random non-overlapping insertion, porosity by union-volume sampling, VTK frames.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {

// Truncated normal scale factor (redraw outside [min, max]; PHYSICS.md 8.3).
double draw_scale(const SizeDistribution& d, std::mt19937_64& rng);
// Uniformly distributed random orientation.
Quat random_orientation(std::mt19937_64& rng);

// Inserts `count` bodies of template `tmpl` (material `mat`) at random non-overlapping
// positions and orientations inside the box [lo, hi] (every sphere fully inside it and clear of
// all spheres already in the world). Raises hi.z in steps of 10 % when a particle finds no room
// within `attempts` tries. Returns the final hi.z.
double insert_random(World& w, int tmpl, int mat, const SizeDistribution& size, std::int64_t count, V3 lo, V3 hi,
                     std::mt19937_64& rng, int attempts = 200);

struct Porosity {
  double union_sampled = 0, stderr_ = 0;  // 1 - solid fraction of the union of all spheres
  double mass_based = 0;                   // 1 - sum(body volume, centre in region) / region volume
  std::int64_t samples = 0;
  double region_radius = 0, z_lo = 0, z_hi = 0;  // the vertical cylinder sampled (axis at cx, cy)
};
// Porosity of the vertical cylinder of radius `radius` around (cx, cy) between z_lo and z_hi.
Porosity measure_porosity(const World& w, double cx, double cy, double radius, double z_lo, double z_hi,
                          std::int64_t samples, std::uint64_t seed);

// Bodies not held by the bed: a body belongs to the bed when one of its spheres touches the floor
// plane z = floor_z (sphere bottom within `gap` of it) or touches (centre distance <= r_i + r_j +
// gap) a sphere of a body that belongs to it. Returns remove[b] = 1 for every other body: particles
// in flight, or lifted off by an adhesive plate and left in the air when it withdrew. Inactive and
// moving geometries are ignored; only the floor anchors the bed.
std::vector<char> detached_bodies(const World& w, double floor_z, double gap);

// Writes a legacy-VTK polydata file of the spheres (radius, body id, velocity) for ParaView.
void write_vtk(const World& w, const std::string& path);

}  // namespace soilsweep::dem
