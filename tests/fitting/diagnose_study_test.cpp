// Study (ctest label `long`): detection and false-positive rates of every detector over many
// seeds, one planted effect at a time; prints the table quoted in docs/diagnosis.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <utility>
#include <vector>

#include "../common/synth.hpp"

namespace soilsweep::diagnose_test {
namespace {

namespace dg = fitting::diagnose;

int seeds() {
  const char* e = std::getenv("SOILSWEEP_DIAGNOSE_SEEDS");
  return e ? std::max(1, std::atoi(e)) : 200;
}

TEST(DiagnoseStudy, RatesOverSeeds) {
  const int N = seeds();
  std::printf("[study] %d seeds per row; cell = fraction of data sets in which the column's effect was reported;\n"
              "[study] 'any other' = data sets with an effect other than the planted one (the counts in "
              "tests/fitting/diagnose_detectors_test.cpp)\n", N);
  std::printf("[study] %-26s", "planted (form)");
  for (const auto& id : dg::effect_ids()) std::printf(" %9.9s", id.c_str());
  std::printf(" %9s %9s\n", "detected", "any other");
  for (Form f : {Form::model, Form::other})
    for (Plant p : {Plant::none, Plant::seating_offset, Plant::layered_bed, Plant::depth_gradient,
                    Plant::plate_size_effect, Plant::unload_reload, Plant::outliers}) {
      if (f == Form::other && p == Plant::outliers) continue;  // one form only
      SynthOptions o;
      o.plant = p;
      o.form = f;
      std::map<std::string, int> count;
      int right = 0, others = 0;
      for (int s = 0; s < N; ++s) {
        const Synth syn = make_synthetic(o, static_cast<std::uint64_t>(100000 + s));
        bool other = false;
        for (const auto& e : dg::diagnose_measured(syn.trials).effects) {
          count[e.id] += e.detected;
          if (e.detected && e.id == plant_name(p)) ++right;
          other |= e.detected && e.id != plant_name(p);
        }
        others += other;
      }
      std::printf("[study] %-26s", (std::string(plant_name(p)) + " (" + form_name(f) + ")").c_str());
      for (const auto& id : dg::effect_ids()) {
        const double rate = static_cast<double>(count[id]) / N;
        std::printf(" %9.3f", rate);
        if (id == plant_name(p)) {
          EXPECT_GE(rate, 0.95) << id << " detection rate, " << form_name(f) << " form";
        } else {
          EXPECT_LE(rate, 0.05) << id << " false-positive rate, planted " << plant_name(p) << ", " << form_name(f) << " form";
        }
      }
      std::printf(" %5d/%-3d %5d/%-3d\n", right, N, others, N);
    }
}

// The database-side size detectors: detection rate (planted change of 0.4-0.8 in ln p between the
// two most converged sizes) and false-positive rate (converged series), by the simulation's seed
// scatter and replicate count; the measurement has 16 trials scattering by 0.3 in ln p.
TEST(DiagnoseStudy, SizeRatesOverSeeds) {
  const int N = seeds();
  std::printf("[study] size detectors, %d draws per cell: detection rate (planted) / false-positive rate (converged)\n", N);
  std::printf("[study] %-18s %-26s %10s %10s\n", "effect", "simulation", "planted", "converged");
  for (const bool grain : {true, false}) {
    const std::string id = grain ? "particle_scale" : "container_effect";
    for (const auto& [sd, reps] : std::vector<std::pair<double, int>>{{0.1, 3}, {0.3, 3}, {0.1, 1}, {0.3, 1}}) {
      int found = 0, fp = 0;
      for (int s = 0; s < N; ++s) {
        const double change = 0.4 + 0.4 * (s % 41) / 40.0;
        const auto a = make_size_series(grain, s % 2 ? change : -change, sd, reps, 0.3, 16, 100000 + s);
        found += dg::size_effect(id, {a.series}, a.ctx).detected;
        const auto b = make_size_series(grain, 0.0, sd, reps, 0.3, 16, 300000 + s);
        fp += dg::size_effect(id, {b.series}, b.ctx).detected;
      }
      char what[64];
      std::snprintf(what, sizeof what, "seed sd %.1f, %d seed%s", sd, reps, reps > 1 ? "s" : "");
      std::printf("[study] %-18s %-26s %10.3f %10.3f\n", id.c_str(), what, static_cast<double>(found) / N,
                  static_cast<double>(fp) / N);
      if (reps > 1 && sd <= 0.1) {
        EXPECT_GE(static_cast<double>(found) / N, 0.95);
        EXPECT_LE(static_cast<double>(fp) / N, 0.05);
      }
    }
  }
}

}  // namespace
}  // namespace soilsweep::diagnose_test
