// export-soil's documents through the analysis API (export_soil.hpp): finding a job and its soil in a
// database of planted curves, the csv table against the spec it walks, the LIGGGHTS fragment's values
// against the spec, and the Chrono SCM law against the planted Bekker law (well-posed, ill-posed, one plate).
#include "soilsweep/analysis/export_soil.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <regex>
#include <sstream>

#include "../common/json.hpp"
#include "../common/processes.hpp"
#include "../common/soil_db.hpp"

namespace soilsweep::analysis {
namespace {

namespace pb = google::protobuf;
using test::Json;
using test::TempDir;

// The planted soils: soil A (kc > 0: well-posed) on 0.2 and 0.4 m plates with 3 seeds each (the
// seeds scatter the stiffness by +-3 %), soil B (kc < 0: the smaller plate is softer, ill-posed) on
// the same plates with 2 seeds, soil C on one plate.
constexpr double kKc = 60e3, kKphi = 0.9e6, kN = 0.85;
const double kSeedFactor[] = {0.97, 1.0, 1.03};

std::vector<test::PlantedRun> planted() {
  std::vector<test::PlantedRun> runs;
  for (double d : {0.2, 0.4})
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
      runs.push_back({test::tiny_spec(d, seed), test::bekker_law(kKc, kKphi, kN, d, kSeedFactor[seed - 1])});
  for (double d : {0.2, 0.4})
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      v1::SimSpec s = test::tiny_spec(d, seed);
      s.mutable_material()->set_static_friction(0.4);
      runs.push_back({s, test::bekker_law(-60e3, 0.9e6, 0.8, d, kSeedFactor[seed])});
    }
  v1::SimSpec c = test::tiny_spec(0.08, 1);
  c.mutable_material()->set_static_friction(0.2);
  runs.push_back({c, test::bekker_law(0, 1.2e6, 1.1, 0.08)});
  return runs;
}

class ExportSoil : public ::testing::Test {
 protected:
  void SetUp() override { keys_ = test::store_planted_runs(dir_ / "soils.db", planted()); }
  StoredSoil load(const std::string& job) {
    auto d = db::Database::open(dir_ / "soils.db", {db::OpenMode::ReadOnly});
    auto s = load_stored_soil(d, job, "soils.db");
    if (!s) ADD_FAILURE() << s.error().message;
    return s ? *s : StoredSoil{};
  }
  TempDir dir_{"export-soil"};
  std::vector<std::string> keys_;
};

TEST_F(ExportSoil, FindsTheJobByIdKeyOrPrefixAndItsSoilAtEveryPlate) {
  const StoredSoil a = load("1");
  EXPECT_EQ(a.job.row.job_id, 1);
  ASSERT_EQ(a.runs.size(), 6u);  // soil A: 2 plates x 3 seeds, not soil B or C
  for (size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].row.diameter_m, i < 3 ? 0.2 : 0.4);
    EXPECT_EQ(a.runs[i].trace.size(), 80u);
  }
  EXPECT_EQ(load(keys_[4]).job.row.job_id, 5);                // the full key
  EXPECT_EQ(load(keys_[7].substr(0, 12)).job.row.job_id, 8);  // the 12 characters `query` prints
  EXPECT_EQ(load(keys_[7].substr(0, 12)).runs.size(), 4u);    // soil B
  EXPECT_EQ(load("11").runs.size(), 1u);                      // soil C

  auto d = db::Database::open(dir_ / "soils.db", {db::OpenMode::ReadOnly});
  for (const std::string bad : {"99", "zzzzzz", "abc"}) {
    const auto r = load_stored_soil(d, bad, "soils.db");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().message.find("JOB " + bad + ": no stored result"), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  }
  // A prefix two keys share: ambiguous.
  TempDir other("export-soil-keys");
  test::store_planted_runs(other / "k.db", {{test::tiny_spec(0.2, 1), test::bekker_law(0, 1e6, 1, 0.2), "abcdef01"},
                                            {test::tiny_spec(0.4, 1), test::bekker_law(0, 1e6, 1, 0.4), "abcdef02"}});
  auto k = db::Database::open(other / "k.db", {db::OpenMode::ReadOnly});
  const auto amb = load_stored_soil(k, "abcdef0", "k.db");
  ASSERT_FALSE(amb.ok());
  EXPECT_NE(amb.error().message.find("JOB abcdef0: 2 stored jobs of k.db have keys starting so"), std::string::npos)
      << amb.error().message;
  ASSERT_TRUE(load_stored_soil(k, "abcdef02", "k.db").ok());
  EXPECT_EQ(load_stored_soil(k, "abcdef02", "k.db")->job.row.job_id, 2);
}

TEST(ExportSoilUnits, FromTheFieldNameSuffix) {
  const std::map<std::string, std::string> want{
      {"density_kg_m3", "kg/m^3"},      {"shear_modulus_pa", "Pa"},        {"pull_off_force_n", "N"},
      {"surface_energy_j_m2", "J/m^2"}, {"k1_user_n_m_pow_n", "N/m^n"},    {"compression_speed_m_s", "m/s"},
      {"gravity_m_s2", "m/s^2"},        {"settle_ke_per_particle_j", "J"}, {"time_step_s", "s"},
      {"sphere_radius_m", "m"},         {"plasticity_ratio", ""},          {"seed", ""}};
  for (const auto& [field, unit] : want) EXPECT_EQ(field_unit(field), unit) << field;
}

// The csv export parsed back: group,parameter -> (value, unit), and how often each pair appears.
struct CsvRows {
  std::map<std::pair<std::string, std::string>, std::pair<std::string, std::string>> at;
  std::map<std::pair<std::string, std::string>, int> count;
};
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f(1);
  bool q = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"' && q && i + 1 < line.size() && line[i + 1] == '"') {
      f.back() += '"';
      ++i;
    } else if (c == '"') {
      q = !q;
    } else if (c == ',' && !q) {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}
CsvRows parse_rows(const std::string& text) {
  CsvRows r;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "group,parameter,value,unit");
  while (std::getline(in, line)) {
    const auto f = split_csv(line);
    EXPECT_EQ(f.size(), 4u) << line;
    if (f.size() != 4) continue;
    r.at[{f[0], f[1]}] = {f[2], f[3]};
    ++r.count[{f[0], f[1]}];
  }
  return r;
}

// Every set scalar field of `m` (proto3: non-default) as (group, parameter, field).
void set_fields(
    const pb::Message& m, const std::string& group,
    std::vector<std::tuple<std::string, std::string, const pb::Message*, const pb::FieldDescriptor*, int>>& out) {
  std::vector<const pb::FieldDescriptor*> fields;
  m.GetReflection()->ListFields(m, &fields);
  for (const auto* f : fields) {
    const std::string path = group == "spec" ? std::string(f->name()) : group + "." + std::string(f->name());
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated())
        for (int k = 0; k < m.GetReflection()->FieldSize(m, f); ++k)
          set_fields(m.GetReflection()->GetRepeatedMessage(m, f, k), path + "[" + std::to_string(k) + "]", out);
      else
        set_fields(m.GetReflection()->GetMessage(m, f), path, out);
    } else if (f->is_repeated()) {
      for (int k = 0; k < m.GetReflection()->FieldSize(m, f); ++k)
        out.emplace_back(group, std::string(f->name()) + "[" + std::to_string(k) + "]", &m, f, k);
    } else {
      out.emplace_back(group, std::string(f->name()), &m, f, -1);
    }
  }
}

TEST_F(ExportSoil, CsvHasEverySetScalarFieldOnceWithItsValueAndUnit) {
  StoredSoil s = load("1");
  // Reach the nested and repeated corners of the spec too: a layer with its own material, unload cycles.
  auto* layer = s.job.spec.mutable_bed()->add_layers();
  layer->set_thickness_m(0.05);
  layer->mutable_material()->set_static_friction(0.3);
  layer->mutable_material()->mutable_eepa()->set_pull_off_force_n(-12.5);
  s.job.spec.mutable_bevameter()->add_unload_at_sinkage_m(0.01);
  s.job.spec.mutable_bevameter()->add_unload_at_sinkage_m(0.02);
  s.job.spec.set_name("a, \"quoted\" name");
  const CsvRows rows = parse_rows(spec_csv(s).text);
  std::vector<std::tuple<std::string, std::string, const pb::Message*, const pb::FieldDescriptor*, int>> fields;
  set_fields(s.job.spec, "spec", fields);
  ASSERT_GT(fields.size(), 50u);
  for (const auto& [group, param, msg, f, k] : fields) {
    const auto key = std::make_pair(group, param);
    ASSERT_EQ(rows.count.count(key), 1u) << group << "," << param;
    EXPECT_EQ(rows.count.at(key), 1) << group << "," << param;
    const std::string& v = rows.at.at(key).first;
    const pb::Reflection* r = msg->GetReflection();
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
        EXPECT_EQ(std::stod(v), k >= 0 ? r->GetRepeatedDouble(*msg, f, k) : r->GetDouble(*msg, f)) << param;
        break;
      case pb::FieldDescriptor::CPPTYPE_ENUM:
        EXPECT_EQ(v, r->GetEnum(*msg, f)->name()) << param;
        break;
      case pb::FieldDescriptor::CPPTYPE_BOOL:
        EXPECT_EQ(v, r->GetBool(*msg, f) ? "true" : "false") << param;
        break;
      case pb::FieldDescriptor::CPPTYPE_STRING:
        EXPECT_EQ(v, r->GetString(*msg, f)) << param;
        break;
      case pb::FieldDescriptor::CPPTYPE_INT32:
        EXPECT_EQ(std::stoll(v), r->GetInt32(*msg, f)) << param;
        break;
      case pb::FieldDescriptor::CPPTYPE_INT64:
        EXPECT_EQ(std::stoll(v), r->GetInt64(*msg, f)) << param;
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT64:
        EXPECT_EQ(std::stoull(v), r->GetUInt64(*msg, f)) << param;
        break;
      default:
        ADD_FAILURE() << "no check for the type of " << param;
        break;
    }
    EXPECT_EQ(rows.at.at(key).second, field_unit(std::string(f->name()))) << param;
  }
  EXPECT_EQ(rows.at.at({"bed.layers[0].material.eepa", "pull_off_force_n"}).first, "-12.5");
  EXPECT_EQ(rows.at.at({"material.eepa", "pull_off_force_n"}), std::make_pair(std::string("-60"), std::string("N")));
  EXPECT_EQ(std::stod(rows.at.at({"fit", "k"}).first), s.job.row.k_si * 1e-3);
  EXPECT_EQ(rows.at.at({"fit", "k"}).second, "kN/m^(n+2)");
  EXPECT_EQ(std::stod(rows.at.at({"fit", "n"}).first), s.job.row.n);
  EXPECT_EQ(std::stod(rows.at.at({"result", "porosity"}).first), s.job.row.porosity);
  EXPECT_EQ(std::stod(rows.at.at({"derived", "material.youngs_modulus_pa"}).first), 2 * 5e6 * 1.25);
}

// The numbers after `fix ID ... NAME <kind>` in the fragment (kind: peratomtype, peratomtypepair N, scalar).
std::vector<double> property(const std::string& text, const std::string& name) {
  const std::regex re("property/global " + name + " (peratomtypepair \\d+|peratomtype|scalar)([^#\\n]*)");
  std::smatch m;
  if (!std::regex_search(text, m, re)) return {};
  std::istringstream in(m[2].str());
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

TEST_F(ExportSoil, LiggghtsFragmentStatesTheSpecAsTheEngineRanIt) {
  StoredSoil s = load("1");
  SoilExport f = liggghts_fragment(s);
  const std::string& t = f.text;
  EXPECT_NE(t.find("pair_style gran model edinburgh tangential history rolling_friction epsd2\n"), std::string::npos);
  EXPECT_NE(t.find("job 1 (key " + keys_[0] + ")"), std::string::npos);
  EXPECT_NE(t.find("engine synthetic"), std::string::npos);
  EXPECT_NE(t.find("hard_particles yes"), std::string::npos);  // steel walls: E = 1.82e11 Pa
  // The tiny preset: G 5e6, nu 0.25; walls G 7e10, nu 0.3, friction etc. as the particles, not adhesive.
  EXPECT_EQ(property(t, "youngsModulus"), (std::vector<double>{1.25e7, 1.82e11}));
  EXPECT_EQ(property(t, "poissonsRatio"), (std::vector<double>{0.25, 0.3}));
  EXPECT_EQ(property(t, "pullOffForce"), (std::vector<double>{-60, 0, 0, 0}));
  EXPECT_EQ(property(t, "UnloadingStiffness"), (std::vector<double>{2, 2, 2, 2}));  // 1 / (1 - 0.5)
  EXPECT_EQ(property(t, "coefficientFriction"), (std::vector<double>{0.6, 0.6, 0.6, 0.6}));
  EXPECT_EQ(property(t, "coefficientRollingFriction"), (std::vector<double>{0.01, 0.01, 0.01, 0.01}));
  EXPECT_EQ(property(t, "coefficientRestitution"), (std::vector<double>{0.5, 0.5, 0.5, 0.5}));
  EXPECT_EQ(property(t, "overlapExponent"), (std::vector<double>{1.5}));
  EXPECT_EQ(property(t, "adhesionExponent"), (std::vector<double>{1.5}));
  EXPECT_NE(t.find("create_box 2"), std::string::npos);

  // Five templates of the truncated normal (mean 1, sd 0.1, [0.75, 1.25]): centres 0.8 .. 1.2, spheres
  // of 0.01 s m at -s, 0, +s x 0.01 m; distinct prime seeds; mass fractions summing to 1, number
  // fractions symmetric about the mean, mass ~ number x s^3.
  const std::regex tmpl(
      "particletemplate/multisphere (\\d+) atom_type 1 density constant 2500 nspheres 3 ntry \\d+ "
      "spheres (\\S+) 0 0 (\\S+) 0 0 0 (\\S+) (\\S+) 0 0 (\\S+) type (\\d) +# s = (\\S+), number "
      "fraction (\\S+)");
  std::vector<double> scale, number;
  std::vector<long> seeds;
  for (auto it = std::sregex_iterator(t.begin(), t.end(), tmpl); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    const double sc = std::stod(m[8]);
    EXPECT_NEAR(std::stod(m[2]), -0.01 * sc, 1e-12);                         // centre -s (spacing = radius = 0.01 m)
    for (int g : {3, 4, 6}) EXPECT_NEAR(std::stod(m[g]), 0.01 * sc, 1e-12);  // radii
    EXPECT_NEAR(std::stod(m[5]), 0.01 * sc, 1e-12);                          // centre +s
    EXPECT_EQ(std::stoi(m[7]), static_cast<int>(scale.size()) + 1);
    scale.push_back(sc);
    number.push_back(std::stod(m[9]));
    seeds.push_back(std::stol(m[1]));
  }
  ASSERT_EQ(scale.size(), 5u) << t;
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(scale[i], 0.8 + 0.1 * static_cast<double>(i), 1e-12);
  EXPECT_NEAR(number[0], number[4], 1e-9);
  EXPECT_NEAR(number[1], number[3], 1e-9);
  EXPECT_NEAR(number[2], std::erf(0.5 / std::sqrt(2.0)) / std::erf(2.5 / std::sqrt(2.0)), 1e-9);  // |s - 1| < 0.05
  for (long seed : seeds) {
    EXPECT_GT(seed, 10000);
    for (long q = 2; q * q <= seed; ++q) EXPECT_NE(seed % q, 0) << seed;
  }
  std::smatch dm;
  ASSERT_TRUE(std::regex_search(t, dm, std::regex("particledistribution/discrete \\d+ 5((?: soil_pts\\d \\S+){5})")));
  std::istringstream in(dm[1].str());
  std::vector<double> mass;
  for (std::string id, w; in >> id >> w;) mass.push_back(std::stod(w));
  ASSERT_EQ(mass.size(), 5u);
  EXPECT_NEAR(std::accumulate(mass.begin(), mass.end(), 0.0), 1.0, 1e-9);
  double norm = 0;
  for (size_t i = 0; i < 5; ++i) norm += number[i] * std::pow(scale[i], 3);
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(mass[i], number[i] * std::pow(scale[i], 3) / norm, 1e-9);

  // Coarse-grained (s = 2): grains x 2, pull-off force x 4; adhesive, frictional walls of their own.
  v1::SimSpec& sp = s.job.spec;
  sp.set_coarse_graining_scale(2);
  sp.mutable_wall()->set_same_as_particles(false);
  sp.mutable_wall()->set_static_friction(0.3);
  sp.mutable_wall()->set_pull_off_force_n(-5);
  f = liggghts_fragment(s);
  EXPECT_EQ(property(f.text, "pullOffForce"), (std::vector<double>{-240, -20, -20, -20}));
  EXPECT_EQ(property(f.text, "coefficientFriction"), (std::vector<double>{0.6, 0.3, 0.3, 0.3}));
  EXPECT_NE(f.text.find("spheres -0.02 0 0 0.02 0 0 0 0.02 0.02 0 0 0.02 type 3"), std::string::npos) << f.text;
  EXPECT_NE(f.text.find("coarse-grained run (scale 2)"), std::string::npos);

  // Geometry of the particles' own material: one atom type; single monodisperse spheres.
  sp.set_coarse_graining_scale(0);
  sp.mutable_wall()->set_shear_modulus_pa(5e6);
  sp.mutable_wall()->set_poisson_ratio(0.25);
  sp.mutable_wall()->set_same_as_particles(true);
  sp.mutable_wall()->set_adhesion_same_as_particles(true);
  sp.mutable_particle()->set_shape(v1::SINGLE_SPHERE);
  sp.mutable_particle()->mutable_size()->set_sd(0);
  f = liggghts_fragment(s);
  EXPECT_EQ(property(f.text, "youngsModulus"), (std::vector<double>{1.25e7}));
  EXPECT_EQ(property(f.text, "pullOffForce"), (std::vector<double>{-60}));
  EXPECT_NE(f.text.find("create_box 1"), std::string::npos);
  EXPECT_EQ(f.text.find("hard_particles"), std::string::npos);
  EXPECT_NE(f.text.find("particletemplate/sphere 11027 atom_type 1 density constant 2500 radius constant 0.01"),
            std::string::npos)
      << f.text;
  EXPECT_NE(f.text.find("particledistribution/discrete 12037 1 soil_pts1 1\n"), std::string::npos) << f.text;
}

TEST_F(ExportSoil, ChronoScmGivesThePlantedBekkerLawWhenWellPosed) {
  const SoilExport e = chrono_scm(load("2"));
  EXPECT_TRUE(e.warnings.empty()) << e.warnings.front();
  const Json j = test::parse_json(e.text);
  ASSERT_TRUE(j.is_object()) << e.text;
  EXPECT_EQ(j.begin().key(), "Bekker_Kphi_N_per_m_n2");  // SetSoilParameters' order
  EXPECT_EQ(j["fit"]["law"], "bekker");
  EXPECT_FALSE(j["fit"]["bekker"]["ill_posed"].get<bool>()) << j["fit"]["bekker"]["reason"];
  // The seeds' factors 0.97, 1, 1.03 average to 1 in ln within 0.03 %: the planted law comes back.
  EXPECT_NEAR(j["Bekker_Kc_N_per_m_n1"].get<double>() / kKc, 1, 0.01);
  EXPECT_NEAR(j["Bekker_Kphi_N_per_m_n2"].get<double>() / kKphi, 1, 0.01);
  EXPECT_NEAR(j["Bekker_n"].get<double>(), kN, 1e-9);
  for (const char* k : {"Mohr_cohesion_Pa", "Mohr_friction_deg", "Janosi_shear_m"}) {
    EXPECT_TRUE(j[k].is_null()) << k;
    EXPECT_EQ(j["notes"][k], "needs the shear response (not simulated yet)");
  }
  EXPECT_TRUE(j["elastic_K_Pa_per_m"].is_number());
  EXPECT_TRUE(j["notes"].contains("damping_R_Pa_s_per_m"));
  EXPECT_EQ(j["source"]["runs"].size(), 6u);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(ExportSoil, ChronoScmFallsBackToTheBernsteinLawWithAWarning) {
  // Soil B: kc < 0 planted, the smaller plate softer: ill-posed. The job's plate is 0.4 m.
  const StoredSoil b = load("9");
  ASSERT_EQ(b.job.row.diameter_m, 0.4);
  SoilExport e = chrono_scm(b);
  ASSERT_EQ(e.warnings.size(), 1u);
  EXPECT_NE(e.warnings[0].find("ill-posed"), std::string::npos) << e.warnings[0];
  EXPECT_NE(e.warnings[0].find("Bernstein law of the 0.4 m plate"), std::string::npos) << e.warnings[0];
  Json j = test::parse_json(e.text);
  EXPECT_EQ(j["fit"]["law"], "bernstein");
  EXPECT_EQ(j["Bekker_Kc_N_per_m_n1"].get<double>(), 0.0);
  EXPECT_TRUE(j["fit"]["bekker"]["ill_posed"].get<bool>());
  EXPECT_LT(j["fit"]["bekker"]["kc_N_per_m_n1"].get<double>(), 0);
  // The law of the 0.4 m plate: kphi = (kc / 0.2 + kphi) x the geometric mean of the seeds' factors.
  const double k04 = (-60e3 / 0.2 + 0.9e6) * std::sqrt(kSeedFactor[1] * kSeedFactor[2]);
  EXPECT_NEAR(j["Bekker_Kphi_N_per_m_n2"].get<double>() / k04, 1, 1e-6);
  EXPECT_NEAR(j["Bekker_n"].get<double>(), 0.8, 1e-9);
  EXPECT_EQ(j["warnings"].size(), 1u);

  // Soil C: one plate.
  e = chrono_scm(load("11"));
  ASSERT_EQ(e.warnings.size(), 1u);
  EXPECT_NE(e.warnings[0].find("at least two plate sizes"), std::string::npos) << e.warnings[0];
  j = test::parse_json(e.text);
  EXPECT_NEAR(j["Bekker_Kphi_N_per_m_n2"].get<double>() / 1.2e6, 1, 1e-6);
  EXPECT_NEAR(j["Bekker_n"].get<double>(), 1.1, 1e-9);
  EXPECT_EQ(j["Bekker_Kc_N_per_m_n1"].get<double>(), 0.0);
}

TEST_F(ExportSoil, SoilCurvesReadBackAsTheSameDoubles) {
  const StoredSoil s = load("1");
  const fitting::MeasuredData a = soil_curves(s);
  std::istringstream in(measured_curves_csv(a));
  const fitting::MeasuredData b = fitting::parse_measured_csv(in, "roundtrip");
  ASSERT_EQ(a.trials.size(), 6u);
  ASSERT_EQ(b.trials.size(), a.trials.size());
  for (size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(b.trials[i].name, a.trials[i].name);
    EXPECT_EQ(b.trials[i].plate_diameter_m, a.trials[i].plate_diameter_m);
    EXPECT_EQ(b.trials[i].sinkage_m, a.trials[i].sinkage_m);
    EXPECT_EQ(b.trials[i].pressure_pa, a.trials[i].pressure_pa);
  }
}

}  // namespace
}  // namespace soilsweep::analysis
