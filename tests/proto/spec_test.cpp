// Spec parsing, --set overrides and validation: every error names the file and the exact field.
#include <gtest/gtest.h>

#include <cmath>
#include <google/protobuf/util/json_util.h>

#include "soilsweep/spec/spec.hpp"
#include "../common/test_util.hpp"

namespace soilsweep {
namespace {

using spec::SpecError;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(Presets, AllPresetsParseAndValidate) {
  for (const char* name : {"tiny", "coarse", "paper"}) {
    v1::SimSpec s = spec::load_sim_spec(name);
    EXPECT_EQ(s.name(), name);
    EXPECT_NO_THROW(spec::validate(s, name)) << name;
  }
}

TEST(Presets, PaperValuesAsPrinted) {
  v1::SimSpec s = spec::load_sim_spec("paper");
  EXPECT_DOUBLE_EQ(s.material().density_kg_m3(), 2500);
  EXPECT_DOUBLE_EQ(s.material().shear_modulus_pa(), 5e6);
  EXPECT_DOUBLE_EQ(s.material().restitution(), 0.5);
  EXPECT_DOUBLE_EQ(s.material().rolling_friction(), 0.01);
  EXPECT_DOUBLE_EQ(s.material().eepa().surface_energy_j_m2(), 0);
  EXPECT_DOUBLE_EQ(s.material().eepa().plasticity_ratio(), 0.5);
  EXPECT_DOUBLE_EQ(s.material().eepa().slope_exponent(), 1.5);
  EXPECT_DOUBLE_EQ(s.material().eepa().tensile_exponent(), 1.5);
  EXPECT_DOUBLE_EQ(s.material().eepa().tangential_stiffness_multiplier(), 0.666667);
  EXPECT_DOUBLE_EQ(s.bed().box_length_x_m(), 1.2);
  EXPECT_DOUBLE_EQ(s.bed().top_layer_height_m(), 0.8);
  EXPECT_DOUBLE_EQ(s.bevameter().speed_m_s(), 0.025);
  EXPECT_DOUBLE_EQ(s.bevameter().duration_s(), 10);
  EXPECT_DOUBLE_EQ(s.bevameter().setup_time_s(), 1.5);
  EXPECT_DOUBLE_EQ(s.bevameter().save_interval_s(), 0.01);
  EXPECT_DOUBLE_EQ(s.numerics().time_step_s(), 3.5e-5);
  EXPECT_DOUBLE_EQ(s.particle().sphere_radius_m(), 0.01);
  EXPECT_DOUBLE_EQ(s.particle().size().sd(), 0.1);
  // PHYSICS.md section 7: R_min = 0.75 x 0.01 m gives T_R = 5.74e-4 s; dt is 6.1 % of it.
  EXPECT_NEAR(spec::rayleigh_time_s(s), 5.74e-4, 0.01e-4);
  EXPECT_NEAR(spec::effective_time_step_s(s) / spec::rayleigh_time_s(s), 0.061, 0.001);
}

TEST(Load, TextSyntaxErrorNamesFileAndLine) {
  test::TempDir d;
  auto f = d.file("bad.textproto", "name: \"x\"\nmaterial {\n  density_kg_m3: oops\n}\n");
  std::string e = error_of([&] { spec::load_sim_spec(f); });
  EXPECT_NE(e.find(f), std::string::npos) << e;
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
}

TEST(Load, UnknownFieldInFileIsAnError) {
  test::TempDir d;
  auto f = d.file("bad.textproto", "name: \"x\"\nbevameter { diamter_m: 0.2 }\n");
  std::string e = error_of([&] { spec::load_sim_spec(f); });
  EXPECT_NE(e.find("diamter_m"), std::string::npos) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
}

TEST(Load, JsonRoundTripGivesSameCanonicalText) {
  v1::SimSpec s = spec::load_sim_spec("tiny");
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(s, &json).ok());
  test::TempDir d;
  v1::SimSpec back = spec::load_sim_spec(d.file("tiny.json", json));
  EXPECT_EQ(spec::canonical_text(s), spec::canonical_text(back));
  std::string e = error_of([&] { spec::load_sim_spec(d.file("bad.json", "{\"material\": {\"densty\": 1}}")); });
  EXPECT_NE(e.find("bad.json"), std::string::npos) << e;
}

TEST(Load, UnknownPresetListsKnownOnes) {
  std::string e = error_of([] { spec::load_sim_spec("huge"); });
  EXPECT_NE(e.find("preset 'huge'"), std::string::npos) << e;
  EXPECT_NE(e.find("tiny"), std::string::npos) << e;
}

TEST(Set, ScalarsEnumsBoolsAndListsByPath) {
  v1::SimSpec s = spec::load_sim_spec("tiny");
  spec::apply_set(s, "material.static_friction=0.35", "--set");
  spec::apply_set(s, "material.contact_law=HERTZ_MINDLIN", "--set");
  spec::apply_set(s, "wall.same_as_particles=false", "--set");
  spec::apply_set(s, "numerics.seed=42", "--set");
  spec::apply_set(s, "numerics.threads=2", "--set");
  spec::apply_set(s, "bed.layers[0].thickness_m=0.05", "--set");
  spec::apply_set(s, "bed.layers[1].material.static_friction=0.9", "--set");
  spec::apply_set(s, "bevameter.unload_at_sinkage_m=0.01,0.02", "--set");
  EXPECT_DOUBLE_EQ(s.material().static_friction(), 0.35);
  EXPECT_EQ(s.material().contact_law(), v1::HERTZ_MINDLIN);
  EXPECT_FALSE(s.wall().same_as_particles());
  EXPECT_EQ(s.numerics().seed(), 42u);
  EXPECT_EQ(s.numerics().threads(), 2);
  ASSERT_EQ(s.bed().layers_size(), 2);
  EXPECT_DOUBLE_EQ(s.bed().layers(0).thickness_m(), 0.05);
  EXPECT_DOUBLE_EQ(s.bed().layers(1).material().static_friction(), 0.9);
  ASSERT_EQ(s.bevameter().unload_at_sinkage_m_size(), 2);
  EXPECT_DOUBLE_EQ(s.bevameter().unload_at_sinkage_m(1), 0.02);
}

TEST(Set, ErrorsNameThePath) {
  v1::SimSpec s = spec::load_sim_spec("tiny");
  EXPECT_NE(error_of([&] { spec::apply_set(s, "material.frction=1", "--set"); }).find("'material.frction'"), std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "nonsense.x=1", "--set"); }).find("'nonsense.x'"), std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "material.static_friction=abc", "--set"); }).find("expected a number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "material.contact_law=SPRING", "--set"); }).find("HERTZ_MINDLIN"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { spec::apply_set(s, "material.contact_law=SPRING", "--set"); }).find("UNSPECIFIED"),
            std::string::npos);  // "not set" is no value to name
  // where an enum's 0 is a value of its own, it is named too
  EXPECT_NE(error_of([&] { spec::apply_set(s, "numerics.penetration_precision=HALF", "--set"); }).find("one of DOUBLE, MIXED"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "material=1", "--set"); }).find("is a message"), std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "material.static_friction", "--set"); }).find("expected path=value"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "bed.layers[5].thickness_m=1", "--set"); }).find("beyond the list size"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec::apply_set(s, "numerics.seed=-3", "--set"); }).find("non-negative integer"),
            std::string::npos);
}

// Each validation error names the exact field; the issue lists these cases.
struct BadCase {
  const char* set;
  const char* field;
};
class Validation : public ::testing::TestWithParam<BadCase> {};

TEST_P(Validation, NamesTheField) {
  v1::SimSpec s = spec::load_sim_spec("tiny");
  spec::apply_set(s, GetParam().set, "--set");
  std::string e = error_of([&] { spec::validate(s, "tiny.textproto"); });
  ASSERT_FALSE(e.empty()) << GetParam().set << " was accepted";
  EXPECT_EQ(e.rfind("tiny.textproto: field '" + std::string(GetParam().field) + "'", 0), 0u) << e;
  EXPECT_NE(e.find("expected"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, Validation,
    ::testing::Values(BadCase{"bevameter.diameter_m=-0.2", "bevameter.diameter_m"},
                      BadCase{"bevameter.diameter_m=5", "bevameter.diameter_m"},
                      BadCase{"material.static_friction=-0.1", "material.static_friction"},
                      BadCase{"material.eepa.plasticity_ratio=1", "material.eepa.plasticity_ratio"},
                      BadCase{"material.eepa.plasticity_ratio=-0.01", "material.eepa.plasticity_ratio"},
                      BadCase{"numerics.time_step_s=1e-3", "numerics.time_step_s"},
                      BadCase{"numerics.rayleigh_fraction=0.9", "numerics.rayleigh_fraction"},
                      BadCase{"material.eepa.pull_off_force_n=10", "material.eepa.pull_off_force_n"},
                      BadCase{"material.restitution=0", "material.restitution"},
                      BadCase{"material.poisson_ratio=0.5", "material.poisson_ratio"},
                      BadCase{"bed.precompression_m=0.5", "bed.precompression_m"},
                      BadCase{"particle.sphere_radius_m=0", "particle.sphere_radius_m"},
                      BadCase{"bed.layers[0].thickness_m=-1", "bed.layers[0].thickness_m"},
                      BadCase{"material.contact_law=CONTACT_LAW_UNSPECIFIED", "material.contact_law"}));

TEST(Validation, StabilityLimitIsHalfTheRayleighTime) {
  v1::SimSpec s = spec::load_sim_spec("tiny");
  const double tr = spec::rayleigh_time_s(s);
  s.mutable_numerics()->set_time_step_s(0.499 * tr);
  EXPECT_NO_THROW(spec::validate(s, "x"));
  s.mutable_numerics()->set_time_step_s(0.501 * tr);
  EXPECT_THROW(spec::validate(s, "x"), SpecError);
  // Rayleigh time by PHYSICS.md section 7 for the smallest capped sphere.
  const auto& m = s.material();
  const double rmin = s.particle().sphere_radius_m() * s.particle().size().min();
  EXPECT_DOUBLE_EQ(tr, M_PI * rmin * std::sqrt(m.density_kg_m3() / m.shear_modulus_pa()) /
                           (0.1631 * m.poisson_ratio() + 0.8766));
}

TEST(Canonical, FieldOrderAndFormattingDoNotChangeTheKey) {
  test::TempDir d;
  v1::SimSpec a = spec::load_sim_spec(d.file("a.textproto", "name: \"x\" material { static_friction: 0.5 density_kg_m3: 2500 }"));
  v1::SimSpec b = spec::load_sim_spec(d.file("b.textproto", "material {\n density_kg_m3: 2.5e3\n static_friction: 0.50 }\nname: 'x'\n"));
  EXPECT_EQ(spec::canonical_text(a), spec::canonical_text(b));
  EXPECT_EQ(spec::job_key(a, "1"), spec::job_key(b, "1"));
  EXPECT_NE(spec::job_key(a, "1"), spec::job_key(a, "2")) << "engine version is part of the key";
  b.mutable_numerics()->set_seed(7);
  EXPECT_NE(spec::job_key(a, "1"), spec::job_key(b, "1")) << "seed is part of the key";
  b = a;
  b.mutable_material()->set_static_friction(0.5000000001);
  EXPECT_NE(spec::job_key(a, "1"), spec::job_key(b, "1"));
}

TEST(Canonical, Sha256KnownVectors) {
  EXPECT_EQ(spec::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(spec::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(spec::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

}  // namespace
}  // namespace soilsweep
