// Hide one effect in synthetic measured data and require the diagnosis to find it, name it,
// recover its parameter, and gain from the extension; clean controls must stay quiet.
// The analysis sees only the trials (points and plate size); the planted effect and its
// magnitude are used afterwards, to score (docs/diagnosis.md, "Tests").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "synth.hpp"

namespace soilsweep::diagnose_test {
namespace {

namespace dg = fitting::diagnose;
constexpr int kSeeds = 20;

std::set<std::string> detected(const dg::Diagnosis& d) {
  std::set<std::string> s;
  for (const auto& e : d.effects)
    if (e.detected) s.insert(e.id);
  return s;
}

double param(const dg::Effect& e, const std::string& name) {
  for (const auto& p : e.parameters)
    if (p.name == name) return p.value;
  ADD_FAILURE() << e.id << " has no parameter " << name;
  return NAN;
}

// Truth-based error of the shape analysis: per trial, RMS of ln p (model - noise-free truth)
// over the trial's fit window, for the plain power law and for the chosen extended model.
struct Errors {
  double before = 0, after = 0;
};
Errors shape_errors(const Synth& s, const dg::Diagnosis& d, bool robust_vs_naive) {
  Errors e;
  int n = 0;
  for (size_t j = 0; j < d.trials.size(); ++j) {
    const auto& t = d.trials[j];
    const auto& before = robust_vs_naive ? t.naive : t.power;
    const auto& after = robust_vs_naive ? t.robust : t.best;
    double b = 0, a = 0;
    for (size_t i : t.window) {
      const double truth = std::log(s.truth[j].p_virgin(t.z_m[i]));
      b += std::pow(before.predict_ln(t.z_m[i]) - truth, 2);
      a += std::pow(after.predict_ln(t.z_m[i]) - truth, 2);
    }
    e.before += std::sqrt(b / t.window.size());
    e.after += std::sqrt(a / t.window.size());
    ++n;
  }
  e.before /= n;
  e.after /= n;
  return e;
}

// Plate-level error: population curve of each plate vs the size-independent and the
// size-dependent soil law, RMS of ln p over the depth range all trials share.
Errors plate_errors(const Synth& s, const dg::Diagnosis& d, const SynthOptions& o) {
  Errors e;
  const double lo = d.shared_z_lo_m, hi = d.shared_z_hi_m;
  for (double D : o.diameters_m) {
    double b = 0, a = 0;
    const int m = 50;
    for (int i = 0; i <= m; ++i) {
      const double z = lo * std::pow(hi / lo, static_cast<double>(i) / m);
      const double truth = std::log(s.population(z, D));
      b += std::pow(d.plate_law.predict_ln(z, 0.5 * D, false) - truth, 2);
      a += std::pow(d.plate_law.predict_ln(z, 0.5 * D, true) - truth, 2);
    }
    e.before += std::sqrt(b / (m + 1));
    e.after += std::sqrt(a / (m + 1));
  }
  return e;
}

// Unload-reload points: virgin law vs Wong's line with the fitted k0, Au, against the truth (Pa).
Errors unload_errors(const Synth& s, const dg::Diagnosis& d) {
  Errors e;
  long n = 0;
  for (size_t j = 0; j < d.trials.size(); ++j)
    for (const auto& b : d.trials[j].unloads)
      for (size_t i = b.start + 1; i < b.end; ++i) {
        const double z = d.trials[j].z_m[i], truth = s.truth[j].p_true[i];
        e.before += std::pow(d.trials[j].best.predict(z) - truth, 2);
        e.after += std::pow(dg::wong_unload_p(b, z, d.unload_k0_pa_per_m, d.unload_au_pa_per_m2) - truth, 2);
        ++n;
      }
  e.before = std::sqrt(e.before / n);
  e.after = std::sqrt(e.after / n);
  return e;
}

struct Tally {
  int runs = 0, right = 0, others = 0, recovered = 0, gained = 0;
  std::map<std::string, int> false_ids;
};

void report(const char* what, const Tally& t) {
  std::printf("[diagnose] %-18s seeds %d: detected %d/%d, other effects reported %d/%d, parameter "
              "recovered %d/%d, error drop >= 50%% %d/%d",
              what, t.runs, t.right, t.runs, t.others, t.runs, t.recovered, t.runs, t.gained, t.runs);
  for (const auto& [id, c] : t.false_ids) std::printf(" [%s x%d]", id.c_str(), c);
  std::printf("\n");
}

// Plants `plant` in kSeeds data sets and checks detection, exclusivity, recovery and gain.
void planted(Plant plant, const std::string& id) {
  Tally t;
  SynthOptions o;
  o.plant = plant;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Synth s = make_synthetic(o, static_cast<std::uint64_t>(seed));
    const dg::Diagnosis d = dg::diagnose_measured(s.trials);  // data only
    const auto found = detected(d);
    ++t.runs;
    const bool right = found.count(id) == 1;
    t.right += right;
    bool others = false;
    for (const auto& f : found)
      if (f != id) { others = true; ++t.false_ids[f]; }
    t.others += others;
    EXPECT_TRUE(right) << id << " missed, seed " << seed << ", soil " << s.soil;
    EXPECT_FALSE(others) << "seed " << seed << ": another effect reported next to " << id;
    if (!right) continue;
    const dg::Effect& e = d.effect(id);
    bool rec = true;
    Errors err;
    switch (plant) {
      case Plant::seating_offset:
        rec = std::abs(param(e, "offset_mm") - 1e3 * s.offset_m) <= 0.5;
        err = shape_errors(s, d, false);
        break;
      case Plant::layered_bed:
        rec = std::abs(param(e, "interface_depth_m") / s.interface_m - 1) <= 0.15;
        err = shape_errors(s, d, false);
        break;
      case Plant::depth_gradient: {
        const double g = s.exponent_change / std::log(o.z_max_m / 0.002);
        rec = std::abs(param(e, "exponent_gradient_per_ln_depth") / g - 1) <= 0.2;
        err = shape_errors(s, d, false);
        break;
      }
      case Plant::plate_size_effect:
        rec = std::abs(param(e, "size_exponent") - s.size_exponent) <= 0.1;
        err = plate_errors(s, d, o);
        break;
      case Plant::unload_reload:
        rec = std::abs(param(e, "k0_kN_per_m3") * 1e3 / s.k0 - 1) <= 0.2 &&
              std::abs(param(e, "Au_kN_per_m4") * 1e3 / s.au - 1) <= 0.2;
        err = unload_errors(s, d);
        break;
      case Plant::outliers: {
        size_t planted_n = 0, hit = 0, found_n = 0;
        for (size_t j = 0; j < d.trials.size(); ++j) {
          for (bool b : s.truth[j].spike) planted_n += b;
          found_n += d.trials[j].spikes.size();
          for (size_t i : d.trials[j].spikes) hit += s.truth[j].spike[i];
        }
        rec = hit >= 0.9 * planted_n && hit >= 0.9 * found_n;  // recall and precision >= 90%
        err = shape_errors(s, d, true);
        break;
      }
      case Plant::none: break;
    }
    t.recovered += rec;
    EXPECT_TRUE(rec) << id << " parameter off, seed " << seed;
    const bool gain = err.after <= 0.5 * err.before;
    t.gained += gain;
    EXPECT_TRUE(gain) << id << " seed " << seed << ": error " << err.before << " -> " << err.after;
  }
  report(id.c_str(), t);
}

TEST(DiagnosePlanted, SeatingOffset) { planted(Plant::seating_offset, "seating_offset"); }
TEST(DiagnosePlanted, LayeredBed) { planted(Plant::layered_bed, "layered_bed"); }
TEST(DiagnosePlanted, DepthGradient) { planted(Plant::depth_gradient, "depth_gradient"); }
TEST(DiagnosePlanted, PlateSizeEffect) { planted(Plant::plate_size_effect, "plate_size_effect"); }
TEST(DiagnosePlanted, UnloadReload) { planted(Plant::unload_reload, "unload_reload"); }
TEST(DiagnosePlanted, SpikesAreOutliersOnly) { planted(Plant::outliers, "outliers"); }

// Clean control: noise and trial scatter only. Nothing but `outliers` may be reported; the
// false-positive rate per effect is printed.
TEST(DiagnoseControl, NoiseAndScatterOnly) {
  Tally t;
  SynthOptions o;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Synth s = make_synthetic(o, static_cast<std::uint64_t>(1000 + seed));
    const dg::Diagnosis d = dg::diagnose_measured(s.trials);
    ++t.runs;
    bool any = false;
    for (const auto& f : detected(d)) {
      ++t.false_ids[f];
      if (f != "outliers") {
        any = true;
        ADD_FAILURE() << "clean control seed " << seed << " reported " << f;
      }
    }
    t.others += any;
    EXPECT_FALSE(d.effect("particle_scale").evaluable);
    EXPECT_FALSE(d.effect("container_effect").evaluable);
  }
  report("clean control", t);
}

TEST(DiagnoseControl, NotEvaluableWithoutSimulations) {
  SynthOptions o;
  const Synth s = make_synthetic(o, 7);
  const dg::Diagnosis d = dg::diagnose_measured(s.trials);
  for (const char* id : {"particle_scale", "container_effect"}) {
    const auto& e = d.effect(id);
    EXPECT_FALSE(e.detected);
    EXPECT_FALSE(e.evaluable);
    bool says = false;
    for (const auto& en : e.evidence)
      if (const auto* v = std::get_if<std::string>(&en.value)) says |= v->rfind("not evaluable: needs", 0) == 0;
    EXPECT_TRUE(says) << id;
  }
  ASSERT_EQ(d.effects.size(), dg::effect_ids().size());
  for (size_t i = 0; i < d.effects.size(); ++i) EXPECT_EQ(d.effects[i].id, dg::effect_ids()[i]);
}

}  // namespace
}  // namespace soilsweep::diagnose_test
