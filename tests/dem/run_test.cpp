// SimSpec -> Config mapping of the presets, and `soilsweep run --preset tiny` end to end.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/sim_config.hpp"
#include "reference.hpp"

namespace soilsweep {
namespace {

v1::SimSpec preset(const std::string& name) {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 1);
  return spec::load_sim_spec(name);
}

TEST(SimConfig, PaperPresetMapsEveryPaperValue) {
  const dem::Config c = worker::to_dem_config(preset("paper"));
  EXPECT_EQ(c.material.contact_law, dem::ContactLaw::Eepa);
  EXPECT_DOUBLE_EQ(c.material.density_kg_m3, 2500);
  EXPECT_DOUBLE_EQ(c.material.shear_modulus_pa, 5e6);
  EXPECT_DOUBLE_EQ(c.material.restitution, 0.5);
  EXPECT_DOUBLE_EQ(c.material.rolling_friction, 0.01);
  EXPECT_DOUBLE_EQ(c.material.eepa.pull_off_force_n, -60);
  EXPECT_DOUBLE_EQ(c.material.eepa.plasticity_ratio, 0.5);
  EXPECT_DOUBLE_EQ(c.material.eepa.slope_exponent, 1.5);
  EXPECT_DOUBLE_EQ(c.material.eepa.tensile_exponent, 1.5);
  EXPECT_NEAR(c.material.eepa.tangential_stiffness_multiplier, 0.666667, 1e-9);
  EXPECT_EQ(c.particle.shape, dem::Shape::TripleSphere);
  EXPECT_DOUBLE_EQ(c.particle.sphere_radius_m, 0.01);
  EXPECT_DOUBLE_EQ(c.particle.size.sd, 0.1);
  EXPECT_DOUBLE_EQ(c.bed.box_length_x_m, 1.2);
  EXPECT_DOUBLE_EQ(c.bed.top_layer_height_m, 0.8);
  EXPECT_DOUBLE_EQ(c.bevameter.speed_m_s, 0.025);
  EXPECT_DOUBLE_EQ(c.bevameter.duration_s, 10);
  EXPECT_DOUBLE_EQ(c.bevameter.save_interval_s, 0.01);
  EXPECT_DOUBLE_EQ(dem::time_step(c), 3.5e-5);
  EXPECT_NO_THROW(dem::validate(c));
}

TEST(SimConfig, LayersAndEnumsMap) {
  v1::SimSpec s = preset("tiny");
  spec::apply_set(s, "material.normal_damping=CONSTANT_K1", "test");
  spec::apply_set(s, "material.tangential_stiffness=MINDLIN", "test");
  auto* l = s.mutable_bed()->add_layers();
  l->set_thickness_m(0.05);
  l->set_precompression_m(0.01);
  l->mutable_material()->CopyFrom(s.material());
  l->mutable_material()->set_static_friction(0.3);
  s.mutable_bed()->add_layers()->set_thickness_m(0.07);
  const dem::Config c = worker::to_dem_config(s);
  EXPECT_EQ(c.material.normal_damping, dem::NormalDamping::ConstantK1);
  EXPECT_EQ(c.material.tangential_stiffness, dem::TangentialStiffness::Mindlin);
  ASSERT_EQ(c.bed.layers.size(), 2u);
  ASSERT_TRUE(c.bed.layers[0].material.has_value());
  EXPECT_DOUBLE_EQ(c.bed.layers[0].material->static_friction, 0.3);
  EXPECT_DOUBLE_EQ(c.bed.layers[0].precompression_m, 0.01);
  EXPECT_FALSE(c.bed.layers[1].material.has_value());
}

std::vector<std::vector<double>> read_csv(const std::string& path, std::string& header) {
  std::ifstream f(path);
  std::getline(f, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

TEST(RunCommand, TinyPresetGivesRisingPressureSinkageCurve) {
  const std::string out = testing::TempDir() + "/soilsweep_run_tiny";
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(SOILSWEEP_BIN) + " run --preset tiny --quiet --out " + out + " > " + out +
                          ".log 2>&1";
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 1);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << out << ".log";
  std::string header;
  const auto rows = read_csv(out + "/trace.csv", header);
  EXPECT_EQ(header, "t_s,plate_z_m,force_N,pressure_Pa,sinkage_m");
  ASSERT_GT(rows.size(), 20u);
  // after first contact: pressure rises on average (positive slope, last third above first third)
  std::vector<double> z, p;
  for (const auto& r : rows)
    if (r[4] > 0) { z.push_back(r[4]); p.push_back(r[3]); }
  ASSERT_GT(z.size(), 10u);
  const std::size_t n3 = z.size() / 3;
  double first = 0, last = 0;
  for (std::size_t k = 0; k < n3; ++k) { first += p[k]; last += p[z.size() - 1 - k]; }
  EXPECT_GT(last, 1.5 * first);
  // The command's trace is the engine's stored reference trace (reference_test.cpp) as the command
  // prints it (t to 6, the rest to 9 significant digits): line for line, exactly.
  const std::filesystem::path ref = dem::reference_dir() / "tiny.trace.csv";
  ASSERT_TRUE(std::filesystem::exists(ref)) << ref << ": no stored reference for engine '" << dem::engine_version()
                               << "' (tests/reference/regenerate.sh)";
  std::ifstream stored_in(ref), got_in(out + "/trace.csv");
  std::string stored_line, got_line;
  std::getline(stored_in, stored_line);
  std::getline(got_in, got_line);
  for (int line = 2; std::getline(stored_in, stored_line); ++line) {
    double v[5];
    ASSERT_EQ(std::sscanf(stored_line.c_str(), "%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4]), 5);
    char want[256];
    std::snprintf(want, sizeof want, "%.6g,%.9g,%.9g,%.9g,%.9g", v[0], v[1], v[2], v[3], v[4]);
    ASSERT_TRUE(static_cast<bool>(std::getline(got_in, got_line))) << "trace.csv ends before line " << line;
    ASSERT_EQ(got_line, want) << "trace.csv:" << line << " differs from " << ref;
  }
  EXPECT_FALSE(static_cast<bool>(std::getline(got_in, got_line))) << "trace.csv is longer than " << ref;
  std::ifstream js(out + "/summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  for (const char* key : {"porosity", "spheres", "particles", "steps", "dt_s", "wall_s", "sphere_steps_per_s",
                          "bed_mass_kg", "base_force_after_settle_N", "side_walls_vertical_force_after_settle_N",
                          "stages", "at_rest", "balance", "max_overlap_fraction", "p99_overlap_fraction"})
    EXPECT_NE(ss.str().find(std::string("\"") + key + "\""), std::string::npos) << key;
}

TEST(RunCommand, UserErrorsGiveOneLineAndNonZeroExit) {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 1);
  const std::string out = testing::TempDir() + "/soilsweep_run_bad";
  const std::string cmd = std::string(SOILSWEEP_BIN) + " run --preset tiny --set numerics.time_step_s=0.01 --out " +
                          out + " > " + out + ".log 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  std::ifstream f(out + ".log");
  std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("time_step"), std::string::npos) << all;
}

}  // namespace
}  // namespace soilsweep
