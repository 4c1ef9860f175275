// LAMMPS-format bed files (dem/lammps_data.hpp): the bed compare-peers.sh hands to LAMMPS and
// LIGGGHTS must be the bed soilsweep runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "soilsweep/dem/clump.hpp"
#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/lammps_data.hpp"
#include "soilsweep/dem/world.hpp"

using namespace soilsweep::dem;
namespace fs = std::filesystem;

namespace {
std::string tmp_path(const char* name) { return (fs::temp_directory_path() / (std::string("soilsweep_perf_") + name)).string(); }
}  // namespace

TEST(LammpsData, WorldRoundTripIsExact) {
  WorldSettings ws;
  World w(ws);
  Material m;
  m.density_kg_m3 = 2650;
  const int mat = w.add_material(m);
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, m.density_kg_m3));
  w.add_body(t, 1.0, mat, {0.1, 0.2, 0.3});
  w.add_body(t, 1.1, mat, {0.123456789012345, 0.5, 0.0110000000000001});
  const DataBed bed = bed_from_world(w, {0, 0, 0}, {0.6, 0.6, 0.4});
  ASSERT_EQ(bed.spheres.size(), 2u);
  EXPECT_NEAR(bed.spheres[1].diameter_m, 0.022, 1e-15);
  EXPECT_NEAR(bed.spheres[0].density_kg_m3, 2650, 1e-9);
  const std::string p = tmp_path("roundtrip.data");
  write_lammps_data(bed, p, "test bed");
  const DataBed back = read_lammps_data(p);
  ASSERT_EQ(back.spheres.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {  // %.17g: bit-exact
    EXPECT_EQ(back.spheres[i].x.x, bed.spheres[i].x.x);
    EXPECT_EQ(back.spheres[i].x.y, bed.spheres[i].x.y);
    EXPECT_EQ(back.spheres[i].x.z, bed.spheres[i].x.z);
    EXPECT_EQ(back.spheres[i].diameter_m, bed.spheres[i].diameter_m);
  }
  EXPECT_DOUBLE_EQ(back.hi.x, 0.6);
  EXPECT_DOUBLE_EQ(back.hi.z, 0.4);
  fs::remove(p);
}

TEST(LammpsData, ClumpsAreRefused) {
  World w(WorldSettings{});
  const int mat = w.add_material(Material{});
  const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  w.add_body(t, 1.0, mat, {0.1, 0.1, 0.1});
  EXPECT_THROW(bed_from_world(w, {}, {1, 1, 1}), Error);
}

TEST(LammpsData, MalformedLineNamesFileAndLine) {
  const std::string p = tmp_path("bad.data");
  {
    std::ofstream f(p);
    f << "title\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n"
         "1 1 0.02 2500 0.1 0.1 0.1\n2 1 -0.02 2500 0.2 0.2 0.2\n";
  }
  try {
    read_lammps_data(p);
    FAIL() << "negative diameter accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.data:13"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(p);
    f << "title\n\n3 atoms\n\nAtoms\n\n1 1 0.02 2500 0.1 0.1 0.1\n";
  }
  EXPECT_THROW(read_lammps_data(p), Error);  // header count != Atoms section
  fs::remove(p);
}

TEST(LammpsData, SharedPeerBedAndItsTiling) {
  const std::string p = std::string(SOILSWEEP_SHARED_DIR) + "/bench-peers/bed_20k.bench.data.gz";
  if (!fs::exists(p)) GTEST_SKIP() << "no " << p;
  const DataBed bed = read_lammps_data(p);
  ASSERT_EQ(bed.spheres.size(), 20000u);
  EXPECT_DOUBLE_EQ(bed.hi.x - bed.lo.x, 0.6);
  EXPECT_DOUBLE_EQ(bed.hi.y - bed.lo.y, 0.6);
  const DataBed big = tile_x(bed, 5);
  ASSERT_EQ(big.spheres.size(), 100000u);
  EXPECT_NEAR(big.hi.x, 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(big.spheres[20000 * 3 + 17].x.x, bed.spheres[17].x.x + 1.8);
  EXPECT_EQ(big.spheres[20000 * 3 + 17].x.z, bed.spheres[17].x.z);
  for (const DataSphere& s : big.spheres) {
    ASSERT_GE(s.x.x, 0.0);
    ASSERT_LT(s.x.x, 3.0);
  }
}
