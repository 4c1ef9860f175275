#pragma once
// LAMMPS/LIGGGHTS data files of sphere beds (atom_style sphere / granular: `id type diameter
// density x y z` in the Atoms section), so that the same settled bed can be run in soilsweep and
// in the peer codes (bench/compare-peers.sh). Only single-sphere bodies are written.
#include <string>
#include <vector>

#include "soilsweep/dem/vecmath.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {

struct DataSphere {
  double diameter_m, density_kg_m3;
  V3 x;
};

struct DataBed {
  V3 lo, hi;  // box bounds (xlo xhi, ylo yhi, zlo zhi)
  std::vector<DataSphere> spheres;
};

// Reads a data file (gzip-compressed when the name ends in .gz). Throws dem::Error naming the
// file and line on malformed input.
DataBed read_lammps_data(const std::string& path);

// `tiles` copies of the bed side by side along x (the box is periodic in x, so the copies join
// seamlessly): the 100,000-sphere peer bed is the 20,000-sphere tile repeated 5 times.
DataBed tile_x(const DataBed& bed, int tiles);

// Writes the bed (plain text). Throws dem::Error when the file cannot be written.
void write_lammps_data(const DataBed& bed, const std::string& path, const std::string& title);

// The bed of a World whose bodies are all single spheres, in the box [lo, hi]; density per sphere
// from its body mass and radius. Throws dem::Error when a body has more than one sphere.
DataBed bed_from_world(const World& w, V3 lo, V3 hi);

}  // namespace soilsweep::dem
