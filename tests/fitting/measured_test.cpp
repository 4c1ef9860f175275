// Measured-curve reader, preprocessing, and fits of the real LHS-1, LSMK and Pond Silt data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "soilsweep/fitting/bekker.hpp"
#include "soilsweep/fitting/measured_csv.hpp"
#include "soilsweep/fitting/preprocess.hpp"

namespace soilsweep::fitting {
namespace {

std::string data_file(const std::string& name) {
  return std::string(SOILSWEEP_SHARED_DIR) + "/data/bevameter-frankiezoo/" + name;
}

MeasuredData parse(const std::string& text) {
  std::istringstream in(text);
  return parse_measured_csv(in, "t.csv");
}

long error_line(const std::string& text, std::string* what = nullptr) {
  try {
    parse(text);
  } catch (const MeasuredCsvError& e) {
    if (what) *what = e.what();
    return e.line;
  }
  return -1;
}

TEST(MeasuredCsv, UnitsFromColumnNames) {
  const auto d = parse("# provenance\nplate_diameter_m,sinkage_mm,pressure_kPa\n0.1,2.5,10\n0.1,5,20\n");
  ASSERT_EQ(d.trials.size(), 1u);
  EXPECT_EQ(d.comments.at(0), "provenance");
  EXPECT_DOUBLE_EQ(d.trials[0].sinkage_m[1], 0.005);
  EXPECT_DOUBLE_EQ(d.trials[0].pressure_pa[1], 20000);
  EXPECT_EQ(d.trials[0].line[0], 3);
  const auto f = parse("trial,plate_diameter_m,force_N,sinkage_m\nA,0.2,31.4159265358979,0.01\nB,0.2,1,0.02\n");
  ASSERT_EQ(f.trials.size(), 2u);
  EXPECT_NEAR(f.trials[0].pressure_pa[0], 31.4159265358979 / (M_PI * 0.01), 1e-9);
  const auto p = parse("sinkage_m,pressure_Pa\n0.01,5\n");
  EXPECT_DOUBLE_EQ(p.trials[0].pressure_pa[0], 5);
  EXPECT_DOUBLE_EQ(p.trials[0].plate_diameter_m, 0);
}

TEST(MeasuredCsv, MalformedFilesNameTheLineAndWhatWasExpected) {
  std::string what;
  EXPECT_EQ(error_line("# c\nsinkage_in,pressure_kPa\n1,2\n", &what), 2);
  EXPECT_NE(what.find("unknown column 'sinkage_in'"), std::string::npos) << what;
  EXPECT_EQ(error_line("sinkage_mm,pressure_kPa\n1,2\n1,x\n", &what), 3);
  EXPECT_NE(what.find("'pressure_kPa': expected a number, found 'x'"), std::string::npos) << what;
  EXPECT_EQ(error_line("sinkage_mm,pressure_kPa\n1,2,3\n", &what), 2);
  EXPECT_NE(what.find("expected 2 fields, found 3"), std::string::npos);
  EXPECT_EQ(error_line("sinkage_mm,force_N\n1,2\n", &what), 1);
  EXPECT_NE(what.find("plate_diameter_m"), std::string::npos);
  EXPECT_EQ(error_line("pressure_kPa\n1\n", &what), 1);
  EXPECT_EQ(error_line("sinkage_mm,sinkage_m,pressure_kPa\n1,2,3\n", &what), 1);
  EXPECT_EQ(error_line("# only comments\n", &what), 1);
  EXPECT_EQ(error_line("plate_diameter_m,sinkage_mm,pressure_kPa\n-0.1,1,2\n", &what), 2);
  EXPECT_NE(what.find("t.csv:2:"), std::string::npos) << what;
}

TEST(Preprocess, SpikesContactUnloadingAndAveraging) {
  Trial t;
  t.plate_diameter_m = 0.04;
  // seating at zero load, contact at 1.0 mm, loading, a 90 mm spike, unload-reload, loading.
  const double z_mm[] = {0, 0.5, 1.0, 1.5, 2.0, 90.0, 2.5, 3.0, 2.9, 2.8, 2.9, 3.1, 3.5, 4.0};
  const double p_kpa[] = {0, 0.01, 0.5, 10, 20, 25, 30, 40, 20, 5, 20, 41, 50, 60};
  for (size_t i = 0; i < std::size(z_mm); ++i) {
    t.sinkage_m.push_back(z_mm[i] * 1e-3);
    t.pressure_pa.push_back(p_kpa[i] * 1e3);
    t.line.push_back(static_cast<long>(i) + 2);
  }
  const PreparedTrial pt = prepare_trial(t);
  EXPECT_TRUE(pt.touched);
  EXPECT_EQ(pt.spikes_removed, 1u);
  EXPECT_EQ(pt.before_contact, 2u);
  EXPECT_NEAR(pt.seating_m, 1.0e-3, 1e-12);
  EXPECT_EQ(pt.unloading_removed, 3u);  // 20, 5, 20 kPa after the 40 kPa peak
  ASSERT_EQ(pt.z_m.size(), 8u);  // 14 - 2 before contact - 1 spike - 3 unloading
  // The contact from the data: between the last sample reading no load (0 mm) and the first
  // loaded one (1.0 mm), the file's sinkage moved by it.
  EXPECT_EQ(pt.contact.how, "bracket");
  EXPECT_DOUBLE_EQ(pt.contact.bracket_lo_m, 0.0);
  EXPECT_DOUBLE_EQ(pt.contact.bracket_hi_m, 1.0e-3);
  EXPECT_GE(pt.contact.z0_m, 0.0);
  EXPECT_LT(pt.contact.z0_m, 1.0e-3);
  EXPECT_NEAR(pt.z_m[0], 1.0e-3 - pt.contact.z0_m, 1e-15);
  EXPECT_EQ(pt.line[0], 4);
  PreprocessOptions paper;
  paper.zero = ZeroRule::paper;
  const PreparedTrial pz = prepare_trial(t, paper);
  ASSERT_EQ(pz.z_m.size(), 8u);
  EXPECT_DOUBLE_EQ(pz.z_m[0], 0.0);  // paper section 6: z = 0 at the first loaded sample
  PreprocessOptions keep;
  keep.zero = ZeroRule::file;
  const PreparedTrial kept = prepare_trial(t, keep);
  ASSERT_EQ(kept.z_m.size(), 8u);
  EXPECT_DOUBLE_EQ(kept.z_m[0], 1.0e-3);
  EXPECT_NEAR(kept.seating_m, 1.0e-3, 1e-12);
  // Two copies of the trial, one with 20% more sinkage: mean and spread per pressure level.
  PreparedTrial b = pz;
  for (double& z : b.z_m) z *= 1.2;
  const std::vector<PreparedTrial> two{pz, b};
  const AveragedCurve av = average_trials(two, 5);
  ASSERT_EQ(av.p_pa.size(), 5u);
  EXPECT_EQ(av.trials, 2);
  for (size_t i = 1; i < av.p_pa.size(); ++i) {
    EXPECT_NEAR(av.z_max_m[i] / av.z_min_m[i], 1.2, 1e-9);
    EXPECT_NEAR(av.z_mean_m[i], 0.5 * (av.z_min_m[i] + av.z_max_m[i]), 1e-15);
    EXPECT_NEAR(av.z_sd_m[i], (av.z_max_m[i] - av.z_min_m[i]) / std::sqrt(2.0), 1e-12);
  }
}

struct RealSoil {
  const char* file;
  const char* name;
};

class RealData : public ::testing::TestWithParam<RealSoil> {};

TEST_P(RealData, BernsteinPerPlateAndBekkerVerdict) {
  const MeasuredData d = read_measured_csv(data_file(GetParam().file));
  const auto diameters = d.plate_diameters();
  ASSERT_EQ(diameters.size(), 2u);
  EXPECT_DOUBLE_EQ(diameters[0], 0.040);
  EXPECT_DOUBLE_EQ(diameters[1], 0.045);
  std::vector<PlateCurve> curves;
  int first_id = 0;
  for (double dia : diameters) {
    std::vector<PreparedTrial> prepared;
    for (const Trial* t : d.trials_of(dia)) prepared.push_back(prepare_trial(*t));
    EXPECT_GE(prepared.size(), 14u);
    const PooledCurve pool = pool_trials(prepared, first_id);
    first_id += static_cast<int>(prepared.size());
    FitOptions o;
    o.clusters = pool.trial;
    const PowerFit f = fit_bernstein(pool.z_m, pool.p_pa, o);
    ASSERT_TRUE(f.ok) << f.message;
    std::printf("%s d=%.3f m: k=%.0f kN/m^(n+2) [%.0f, %.0f], n=%.3f [%.3f, %.3f], R2=%.3f, "
                "RMSE=%.1f kPa, %d points, z to %.1f mm\n",
                GetParam().name, dia, f.k / 1e3, f.k_lo / 1e3, f.k_hi / 1e3, f.n, f.n_lo, f.n_hi,
                f.r2, f.rmse_pa / 1e3, f.points, f.z_max_m * 1e3);
    // Spikes are gone (the deepest kept point is a real sinkage of a few cm).
    EXPECT_LT(f.z_max_m, 0.05);
    EXPECT_GT(f.r2, 0.6);  // the pooled trials scatter by ~20% in sinkage
    EXPECT_GT(f.n, 0.5);
    EXPECT_LT(f.n, 2.0);
    EXPECT_LT(f.k_lo, f.k);
    EXPECT_GT(f.k_hi, f.k);
    curves.push_back(PlateCurve{dia, pool.z_m, pool.p_pa, pool.trial});
  }
  FitOptions o;
  const BekkerFit b = fit_bekker(curves, o);
  ASSERT_TRUE(b.ok) << b.message;
  std::printf("%s Bekker: kc=%.0f [%.0f, %.0f] kN/m^(n+1), kphi=%.0f [%.0f, %.0f] kN/m^(n+2), "
              "n=%.3f, cond=%.0f\n  %s\n",
              GetParam().name, b.kc.value / 1e3, b.kc.lo / 1e3, b.kc.hi / 1e3, b.kphi.value / 1e3,
              b.kphi.lo / 1e3, b.kphi.hi / 1e3, b.n.value, b.condition_number, b.reason.c_str());
  // 0.040 vs 0.045 m: the plate system is ill-conditioned and the code must say the
  // decomposition is ill-posed rather than print kc, kphi as soil properties.
  EXPECT_GT(b.condition_number, 100);
  EXPECT_LT(b.condition_number, 1000);
  EXPECT_TRUE(b.ill_posed) << b.reason;
  EXPECT_EQ(b.reason.rfind("ill-posed:", 0), 0u) << b.reason;
  // The kc interval is wide: wider than |kc| itself.
  EXPECT_GT(b.kc.hi - b.kc.lo, std::abs(b.kc.value));
}

INSTANTIATE_TEST_SUITE_P(Frankiezoo, RealData,
                         ::testing::Values(RealSoil{"lhs1.csv", "LHS-1"}, RealSoil{"lsmk.csv", "LSMK"},
                                           RealSoil{"pond-silt.csv", "Pond Silt"}),
                         [](const auto& info) {
                           std::string s = info.param.file;
                           return s.substr(0, s.find('.')) == "pond-silt" ? std::string("PondSilt")
                                                                          : s.substr(0, s.find('.'));
                         });

}  // namespace
}  // namespace soilsweep::fitting
