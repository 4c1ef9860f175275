// LAMMPS-format data files of sphere beds (see lammps_data.hpp).
#include "soilsweep/dem/lammps_data.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {

namespace {

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

}  // namespace

DataBed read_lammps_data(const std::string& path) {
  std::FILE* f = nullptr;
  bool piped = false;
  if (ends_with(path, ".gz")) {
    if (std::FILE* probe = std::fopen(path.c_str(), "rb")) std::fclose(probe);
    else throw Error(path + ": cannot open");
    const std::string cmd = "gzip -dc '" + path + "'";
    f = popen(cmd.c_str(), "r");
    piped = true;
  } else {
    f = std::fopen(path.c_str(), "r");
  }
  if (!f) throw Error(path + ": cannot open");
  DataBed bed;
  char line[1024];
  long lineno = 0, declared = -1;
  bool atoms = false;
  while (std::fgets(line, sizeof line, f)) {
    ++lineno;
    double a = 0, b = 0;
    if (!atoms) {
      if (std::strncmp(line, "Atoms", 5) == 0) atoms = true;
      else if (std::strstr(line, "xlo xhi") && std::sscanf(line, "%lf %lf", &a, &b) == 2) bed.lo.x = a, bed.hi.x = b;
      else if (std::strstr(line, "ylo yhi") && std::sscanf(line, "%lf %lf", &a, &b) == 2) bed.lo.y = a, bed.hi.y = b;
      else if (std::strstr(line, "zlo zhi") && std::sscanf(line, "%lf %lf", &a, &b) == 2) bed.lo.z = a, bed.hi.z = b;
      else if (lineno > 1 && std::strstr(line, " atoms") && lineno < 20) std::sscanf(line, "%ld", &declared);
      continue;
    }
    const char* p = line;
    while (*p == ' ' || *p == '\t') ++p;
    if (*p == '\n' || *p == '\0' || *p == '#') continue;
    if ((*p < '0' || *p > '9') && *p != '-') break;  // next section
    long id = 0, type = 0;
    DataSphere s{};
    if (std::sscanf(p, "%ld %ld %lf %lf %lf %lf %lf", &id, &type, &s.diameter_m, &s.density_kg_m3, &s.x.x, &s.x.y,
                    &s.x.z) != 7 ||
        !(s.diameter_m > 0) || !(s.density_kg_m3 > 0)) {
      if (piped) pclose(f);
      else std::fclose(f);
      throw Error(path + ":" + std::to_string(lineno) +
                  ": expected `id type diameter density x y z` with positive diameter and density");
    }
    bed.spheres.push_back(s);
  }
  if (piped) pclose(f);
  else std::fclose(f);
  if (bed.spheres.empty()) throw Error(path + ": no Atoms section with spheres");
  if (declared >= 0 && declared != static_cast<long>(bed.spheres.size()))
    throw Error(path + ": header declares " + std::to_string(declared) + " atoms, Atoms section has " +
                std::to_string(bed.spheres.size()));
  return bed;
}

DataBed tile_x(const DataBed& bed, int tiles) {
  DataBed out = bed;
  const double lx = bed.hi.x - bed.lo.x;
  out.hi.x = bed.lo.x + lx * tiles;
  out.spheres.reserve(bed.spheres.size() * static_cast<std::size_t>(tiles));
  for (int k = 1; k < tiles; ++k)
    for (const DataSphere& s : bed.spheres) {
      DataSphere c = s;
      c.x.x += lx * k;
      out.spheres.push_back(c);
    }
  return out;
}

void write_lammps_data(const DataBed& bed, const std::string& path, const std::string& title) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw Error(path + ": cannot write");
  std::fprintf(f.get(), "%s\n\n%zu atoms\n1 atom types\n\n", title.c_str(), bed.spheres.size());
  std::fprintf(f.get(), "%.10g %.10g xlo xhi\n%.10g %.10g ylo yhi\n%.10g %.10g zlo zhi\n\nAtoms\n\n", bed.lo.x,
               bed.hi.x, bed.lo.y, bed.hi.y, bed.lo.z, bed.hi.z);
  std::size_t id = 1;
  for (const DataSphere& s : bed.spheres)
    std::fprintf(f.get(), "%zu 1 %.17g %.17g %.17g %.17g %.17g\n", id++, s.diameter_m, s.density_kg_m3, s.x.x, s.x.y,
                 s.x.z);
  if (std::ferror(f.get())) throw Error(path + ": write failed");
}

DataBed bed_from_world(const World& w, V3 lo, V3 hi) {
  DataBed bed;
  bed.lo = lo;
  bed.hi = hi;
  bed.spheres.reserve(w.num_bodies());
  for (std::size_t b = 0; b < w.num_bodies(); ++b) {
    if (w.sphere_end(b) - w.sphere_begin(b) != 1)
      throw Error("bed_from_world: body " + std::to_string(w.body_id(b)) + " is a clump, only single spheres are written");
    const SphereState& s = w.sphere(w.sphere_begin(b));
    const double vol = 4.0 / 3.0 * std::numbers::pi * s.r * s.r * s.r;
    const V3 x = w.position(b);
    bed.spheres.push_back({2 * s.r, w.mass(b) / vol, x});
  }
  return bed;
}

}  // namespace soilsweep::dem
