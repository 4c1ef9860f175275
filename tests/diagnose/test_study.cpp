// Study (ctest label `long`): detection and false-positive rates of every detector over many
// seeds, one planted effect at a time; prints the table quoted in docs/diagnosis.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>

#include "synth.hpp"

namespace soilsweep::diagnose_test {
namespace {

namespace dg = fitting::diagnose;

int seeds() {
  const char* e = std::getenv("SOILSWEEP_DIAGNOSE_SEEDS");
  return e ? std::max(1, std::atoi(e)) : 200;
}

TEST(DiagnoseStudy, RatesOverSeeds) {
  const int N = seeds();
  std::printf("[study] %d seeds per row; cell = fraction of data sets in which the column's effect was reported\n", N);
  std::printf("[study] %-18s", "planted");
  for (const auto& id : dg::effect_ids()) std::printf(" %9.9s", id.c_str());
  std::printf("\n");
  for (Plant p : {Plant::none, Plant::seating_offset, Plant::layered_bed, Plant::depth_gradient,
                  Plant::plate_size_effect, Plant::unload_reload, Plant::outliers}) {
    SynthOptions o;
    o.plant = p;
    std::map<std::string, int> count;
    for (int s = 0; s < N; ++s) {
      const Synth syn = make_synthetic(o, static_cast<std::uint64_t>(100000 + s));
      for (const auto& e : dg::diagnose_measured(syn.trials).effects) count[e.id] += e.detected;
    }
    std::printf("[study] %-18s", plant_name(p));
    for (const auto& id : dg::effect_ids()) {
      const double rate = static_cast<double>(count[id]) / N;
      std::printf(" %9.3f", rate);
      if (id == plant_name(p)) {
        EXPECT_GE(rate, 0.95) << id << " detection rate";
      } else if (!(p == Plant::none && id == "outliers")) {
        EXPECT_LE(rate, 0.05) << id << " false-positive rate, planted " << plant_name(p);
      }
    }
    std::printf("\n");
  }
}

}  // namespace
}  // namespace soilsweep::diagnose_test
