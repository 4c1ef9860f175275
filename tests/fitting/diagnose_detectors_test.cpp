// Hide one effect in synthetic measured data and require the diagnosis to find it, name it,
// recover its parameter, and gain from the extension; clean controls must stay quiet.
// The analysis sees only the trials (points and plate size); the planted effect and its
// magnitude are used afterwards, to score (docs/diagnosis.md, "Tests").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "../common/binomial.hpp"
#include "soilsweep/fitting/diagnose_models.hpp"
#include "../common/synth.hpp"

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
  std::vector<double> rel_errors;  // parameter error per detected data set (see `planted`)
};

void report(const std::string& what, const Tally& t) {
  std::printf("[diagnose] %-24s seeds %d: detected %d/%d, other effects reported %d/%d, parameter "
              "recovered %d/%d, error drop >= 50%% %d/%d",
              what.c_str(), t.runs, t.right, t.runs, t.others, t.runs, t.recovered, t.runs, t.gained, t.runs);
  for (const auto& [id, c] : t.false_ids) std::printf(" [%s x%d]", id.c_str(), c);
  if (!t.rel_errors.empty()) {
    std::vector<double> e = t.rel_errors;
    std::sort(e.begin(), e.end());
    std::printf(" parameter error median %.3g max %.3g", e[e.size() / 2], e.back());
  }
  std::printf("\n");
}

// The 200-seed study (diagnose_study, docs/diagnosis.md "Measured rates"): per planted effect and
// form, in how many of 200 data sets the effect was reported, and in how many another effect was.
struct Measured {
  int detected, others;
};
Measured measured_rate(Plant p, Form f) {
  static const std::map<std::pair<Plant, Form>, Measured> table = {
      {{Plant::seating_offset, Form::model}, {200, 0}},    {{Plant::seating_offset, Form::other}, {200, 0}},
      {{Plant::layered_bed, Form::model}, {200, 0}},       {{Plant::layered_bed, Form::other}, {200, 0}},
      {{Plant::depth_gradient, Form::model}, {200, 0}},    {{Plant::depth_gradient, Form::other}, {194, 0}},
      {{Plant::plate_size_effect, Form::model}, {200, 0}}, {{Plant::plate_size_effect, Form::other}, {200, 0}},
      {{Plant::unload_reload, Form::model}, {200, 0}},     {{Plant::unload_reload, Form::other}, {200, 0}},
      {{Plant::outliers, Form::model}, {200, 0}},
  };
  return table.at({p, f});
}

// Plants `plant` in kSeeds data sets. Detection and exclusivity are counted and held to the bounds
// the 200-seed rates allow (a binomial bound, tests/common/binomial.hpp); the parameter and the
// gain are checked per data set for the form the detector models.
void planted(Plant plant, const std::string& id, Form form = Form::model) {
  Tally t;
  SynthOptions o;
  o.plant = plant;
  o.form = form;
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
    if (!right) {
      std::printf("[diagnose] %s (%s form) missed, seed %d, soil %s\n", id.c_str(), form_name(form), seed, s.soil.c_str());
      continue;
    }
    const dg::Effect& e = d.effect(id);
    bool rec = true;
    double rel = NAN;
    Errors err;
    switch (plant) {
      case Plant::seating_offset:
        // 0.5 mm: two stair steps of the real displacement sensor (0.2-0.3 mm, docs/diagnosis.md
        // thresholds); a finer recovery cannot be told from its quantisation
        rel = std::abs(param(e, "offset_mm") - 1e3 * s.offset_m);  // mm
        rec = rel <= 0.5;
        err = shape_errors(s, d, false);
        break;
      case Plant::layered_bed:
        // 15 %: 3-4.5 mm at the planted 20-30 mm, under the 10 mm sphere radius the two-layer DEM
        // extension builds its layers from; the hard two-segment fit of the smooth knee puts the
        // break 4-10 % shallow (measured), which this must admit
        rel = std::abs(param(e, "interface_depth_m") / s.interface_m - 1);
        rec = rel <= 0.15;
        err = shape_errors(s, d, false);
        break;
      case Plant::depth_gradient:
        // the model form's gradient per ln z is constant; the Gibson form's is not, its change over
        // the loaded range is the comparable number
        rel = form == Form::model
                  ? std::abs(param(e, "exponent_gradient_per_ln_depth") / (s.exponent_change / std::log(o.z_max_m / 0.002)) - 1)
                  : std::abs(param(e, "exponent_change_over_range") / s.exponent_change - 1);
        // 20 %: 0.12-0.2 in exponent change, under the 0.3 that makes a change reportable at all
        rec = rel <= 0.2;
        err = shape_errors(s, d, false);
        break;
      case Plant::plate_size_effect:
        // 0.1: half the smallest planted exponent (1 - n >= 0.2 for the n <= 0.8 soils of synth.cpp):
        // an error of 0.1 moves k by 15 % across the 4:1 plate range
        rel = std::abs(param(e, "size_exponent") - s.size_exponent);
        rec = rel <= 0.1;
        err = plate_errors(s, d, o);
        break;
      case Plant::unload_reload:
        // 10 %: half the +-20 % over which the generator draws k0 and Au around the KRC row, so
        // returning the published row instead of the data's values fails (measured: <= 4.5 %)
        rel = std::max(std::abs(param(e, "k0_kN_per_m3") * 1e3 / s.k0 - 1), std::abs(param(e, "Au_kN_per_m4") * 1e3 / s.au - 1));
        rec = rel <= 0.1;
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
    if (std::isfinite(rel)) t.rel_errors.push_back(rel);
    t.recovered += rec;
    const bool gain = err.after <= 0.5 * err.before;
    t.gained += gain;
    if (form == Form::model) {
      EXPECT_TRUE(rec) << id << " parameter off, seed " << seed << ": error " << rel;
      if (!gain) std::printf("[diagnose] %s seed %d: error %.4g -> %.4g (< 50 %% drop)\n", id.c_str(), seed, err.before, err.after);
    }
  }
  // The extension must halve the error in at least 95 % of data sets (the design target): with 20
  // seeds a detector that meets it gives fewer than `need_gain` only once in a thousand runs.
  const int need_gain = test::min_successes(kSeeds, 0.95);
  if (form == Form::model) {
    EXPECT_GE(t.gained, need_gain) << id << ": error drop >= 50 % in " << t.gained << "/" << kSeeds;
  }
  report(id + " (" + form_name(form) + ")", t);
  const Measured m = measured_rate(plant, form);
  const int need = test::min_successes(kSeeds, test::rate_lower_bound(m.detected, 200));
  const int allowed = test::max_false_alarms(kSeeds, test::rate_upper_bound(m.others, 200));
  EXPECT_GE(t.right, need) << id << " (" << form_name(form) << "): detected " << t.right << "/" << kSeeds
                           << "; the 200-seed rate " << m.detected << "/200 gives >= " << need;
  EXPECT_LE(t.others, allowed) << id << " (" << form_name(form) << "): another effect in " << t.others << "/"
                               << kSeeds << "; the 200-seed rate " << m.others << "/200 gives <= " << allowed;
}

// The spike rule (diagnose_prep.cpp) on hand-made traces: a 40 mm loading in 0.25 mm steps with an
// unload-reload excursion 12 mm deep in 0.5 mm steps (deeper than the rule's 4 mm threshold, 0.1 x
// span, as the curved branches of the other form reach) and a final 10 mm unload: neither is a spike;
// one reading jumping 60 mm and back inside the excursion, and one at the loading's start, are.
TEST(DiagnoseSpikes, GradualExcursionsAreNotSpikesJumpsAre) {
  std::vector<double> z;
  for (int i = 0; i <= 120; ++i) z.push_back(0.25e-3 * i);
  for (int u = 1; u <= 24; ++u) z.push_back(z[120] - 0.5e-3 * u);
  for (int u = 23; u >= 0; --u) z.push_back(z[120] - 0.5e-3 * u);
  for (int i = 121; i <= 160; ++i) z.push_back(0.25e-3 * i);
  for (int u = 1; u <= 20; ++u) z.push_back(0.04 - 0.5e-3 * u);
  EXPECT_TRUE(dg::find_spikes(z, 8.0, 0.1).empty());
  const size_t in_excursion = 121 + 10, at_start = 5;
  z[in_excursion] += 0.06;
  z[at_start] += 0.06;
  EXPECT_EQ(dg::find_spikes(z, 8.0, 0.1), (std::vector<size_t>{at_start, in_excursion}));
}

TEST(DiagnosePlanted, SeatingOffset) { planted(Plant::seating_offset, "seating_offset"); }
TEST(DiagnosePlanted, LayeredBed) { planted(Plant::layered_bed, "layered_bed"); }
TEST(DiagnosePlanted, DepthGradient) { planted(Plant::depth_gradient, "depth_gradient"); }
TEST(DiagnosePlanted, PlateSizeEffect) { planted(Plant::plate_size_effect, "plate_size_effect"); }
TEST(DiagnosePlanted, UnloadReload) { planted(Plant::unload_reload, "unload_reload"); }
TEST(DiagnosePlanted, SpikesAreOutliersOnly) { planted(Plant::outliers, "outliers"); }

// The same effects in forms the detectors do not fit (synth.hpp, Form::other).
TEST(DiagnoseOtherForm, SeatingAsASoftTopLayer) { planted(Plant::seating_offset, "seating_offset", Form::other); }
TEST(DiagnoseOtherForm, LayerAsAQuadraticStiffening) { planted(Plant::layered_bed, "layered_bed", Form::other); }
TEST(DiagnoseOtherForm, GibsonDepthGradient) { planted(Plant::depth_gradient, "depth_gradient", Form::other); }
TEST(DiagnoseOtherForm, ReeceWithCohesion) { planted(Plant::plate_size_effect, "plate_size_effect", Form::other); }
TEST(DiagnoseOtherForm, CurvedUnloadBranches) { planted(Plant::unload_reload, "unload_reload", Form::other); }

// Clean controls: noise and trial scatter only, in the sinkage scale (model) or in k (other form).
// docs/diagnosis.md: they report nothing, `outliers` included.
void clean(Form form) {
  Tally t;
  SynthOptions o;
  o.form = form;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Synth s = make_synthetic(o, static_cast<std::uint64_t>(1000 + seed));
    const dg::Diagnosis d = dg::diagnose_measured(s.trials);
    ++t.runs;
    const auto found = detected(d);
    for (const auto& f : found) {
      ++t.false_ids[f];
      ADD_FAILURE() << "clean control (" << form_name(form) << ") seed " << seed << " reported " << f;
    }
    t.others += !found.empty();
    EXPECT_FALSE(d.effect("particle_scale").evaluable);
    EXPECT_FALSE(d.effect("container_effect").evaluable);
  }
  report(std::string("clean control (") + form_name(form) + ")", t);
}
TEST(DiagnoseControl, NoiseAndScatterOnly) { clean(Form::model); }
TEST(DiagnoseControl, NoiseAndScatterInKOnly) { clean(Form::other); }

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
