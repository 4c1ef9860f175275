// Coverage study of the measured-curve fits (issue 19, docs/fitting.md "Coverage"): synthetic
// bevameter files sampled like field instruments from the published Bekker soils
// (tests/fitting/field_synth.hpp), fitted as `soilsweep fit` fits them. Prints, per law and rule,
// the bias of n and of ln k and the fraction of 95% intervals that contain the truth.
//   fit_coverage [DRAWS=240]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "field_synth.hpp"
#include "soilsweep/fitting/bekker.hpp"
#include "soilsweep/fitting/measured_csv.hpp"
#include "soilsweep/fitting/preprocess.hpp"
#include "soilsweep/fitting/trials.hpp"

using namespace soilsweep::fitting;

namespace {

struct Tally {
  int n = 0, n_in = 0, lk_in = 0, kc_in = 0, kphi_in = 0, fail = 0;
  double n_bias = 0, n_bias2 = 0, lk_bias = 0, lk_bias2 = 0;
  void add(double n_err, bool n_cov, double lk_err, bool lk_cov) {
    ++n;
    n_bias += n_err;
    n_bias2 += n_err * n_err;
    lk_bias += lk_err;
    lk_bias2 += lk_err * lk_err;
    n_in += n_cov;
    lk_in += lk_cov;
  }
  static double se(double s, double s2, int m) { return m > 1 ? std::sqrt((s2 - s * s / m) / (m - 1) / m) : 0.0; }
};

std::vector<PlateCurve> curves_of(const std::vector<PlateData>& plates) {
  std::vector<PlateCurve> c;
  for (const auto& p : plates) c.push_back(PlateCurve{p.diameter_m, p.pooled.z_m, p.pooled.p_pa, p.pooled.trial});
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const int draws = argc > 1 ? std::atoi(argv[1]) : 240;
  const auto soils = soilsweep::fitting::test::load_soils();
  // rule -> law -> tally; rule: "estimate+trials" (the default), "estimate+pooled", "paper+pooled" (before).
  std::map<std::string, std::map<std::string, Tally>> T;
  std::map<std::string, Tally> by_start;  // the default rule, Bernstein, by start kind
  const char* start_name[] = {"free travel", "zero row", "begins loaded"};
  for (int i = 0; i < draws; ++i) {
    const auto d = soilsweep::fitting::test::field_draw(soils, static_cast<unsigned>(i));
    std::istringstream in(d.csv);
    const MeasuredData data = parse_measured_csv(in, "draw" + std::to_string(i));
    for (const char* rule : {"estimate+trials", "estimate+pooled", "paper+pooled"}) {
      PreprocessOptions pre;
      pre.zero = std::string(rule).rfind("paper", 0) == 0 ? ZeroRule::paper : ZeroRule::estimate;
      const auto plates = prepare_plates(data, pre);
      const bool trials = std::string(rule).find("trials") != std::string::npos;
      auto& bern = T[rule]["bernstein (per plate)"];
      auto& bek = T[rule]["bekker (joint)"];
      std::vector<CombinedFit> comb;
      for (const auto& p : plates) {
        const double lk_true = std::log(d.k_true(p.diameter_m));
        double n = NAN, nlo = NAN, nhi = NAN, lk = NAN, lklo = NAN, lkhi = NAN;
        if (trials) {
          comb.push_back(combine_trials(p.trials));
          const CombinedFit& c = comb.back();
          if (c.ok) {
            n = c.n.value, nlo = c.n.lo, nhi = c.n.hi;
            lk = std::log(c.k.value), lklo = std::log(c.k.lo), lkhi = std::log(c.k.hi);
          }
        } else {
          FitOptions o;
          o.clusters = p.pooled.trial;
          const PowerFit f = fit_bernstein(p.pooled.z_m, p.pooled.p_pa, o);
          if (f.ok) n = f.n, nlo = f.n_lo, nhi = f.n_hi, lk = std::log(f.k), lklo = std::log(f.k_lo), lkhi = std::log(f.k_hi);
        }
        if (!std::isfinite(n)) {
          ++bern.fail;
          continue;
        }
        bern.add(n - d.n, nlo <= d.n && d.n <= nhi, lk - lk_true, lklo <= lk_true && lk_true <= lkhi);
        if (trials) by_start[start_name[static_cast<int>(d.start)]].add(n - d.n, nlo <= d.n && d.n <= nhi, lk - lk_true,
                                                                        lklo <= lk_true && lk_true <= lkhi);
      }
      const BekkerFit b = trials ? combine_bekker(comb) : fit_bekker(curves_of(plates));
      if (!b.ok) {
        ++bek.fail;
        continue;
      }
      double lk_err = 0;
      bool lk_cov = true;
      for (double dia : d.diameters) {
        const double k = b.kc.value / (dia / 2) + b.kphi.value;
        lk_err += (k > 0 ? std::log(k) : NAN) - std::log(d.k_true(dia));
      }
      lk_err /= static_cast<double>(d.diameters.size());
      lk_cov = b.kphi.contains(d.kphi) && b.kc.contains(d.kc);
      bek.add(b.n.value - d.n, b.n.contains(d.n), lk_err, lk_cov);
      bek.kc_in += b.kc.contains(d.kc);
      bek.kphi_in += b.kphi.contains(d.kphi);
    }
  }
  std::printf("coverage study: %d synthetic soils (%zu published soils x start x units), 3 plates of 0.10-0.30 m, "
              "5-15 trials per plate, 1-3 mm spacing, 3-8%% pressure noise, 0.1 mm sinkage noise, 5-20%% trial "
              "scatter in sinkage, load cap at 30-80 mm of the mean curve (at least 20 kPa within 0.25 m)\n\n", draws, soils.size());
  std::printf("| rule | law | fits | bias n (se) | RMS n err | n coverage | bias ln k (se) | ln k coverage | "
              "kc / kphi coverage | failed |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [rule, laws] : T)
    for (const auto& [law, t] : laws) {
      const bool bek = law.rfind("bekker", 0) == 0;
      std::printf("| %s | %s | %d | %+.4f (%.4f) | %.4f | %.1f%% | %+.4f (%.4f) | ", rule.c_str(), law.c_str(), t.n,
                  t.n_bias / t.n, Tally::se(t.n_bias, t.n_bias2, t.n), std::sqrt(t.n_bias2 / t.n), 100.0 * t.n_in / t.n,
                  t.lk_bias / t.n, Tally::se(t.lk_bias, t.lk_bias2, t.n));
      if (bek) std::printf("- | ");
      else std::printf("%.1f%% | ", 100.0 * t.lk_in / t.n);
      if (bek) std::printf("%.1f%% / %.1f%% | %d |\n", 100.0 * t.kc_in / t.n, 100.0 * t.kphi_in / t.n, t.fail);
      else std::printf("- | %d |\n", t.fail);
    }
  std::printf("\nthe default rule (estimate+trials), Bernstein per plate, by how the file starts:\n\n"
              "| start | fits | bias n (se) | n coverage | bias ln k (se) | ln k coverage |\n|---|---|---|---|---|---|\n");
  for (const auto& [s, t] : by_start)
    std::printf("| %s | %d | %+.4f (%.4f) | %.1f%% | %+.4f (%.4f) | %.1f%% |\n", s.c_str(), t.n, t.n_bias / t.n,
                Tally::se(t.n_bias, t.n_bias2, t.n), 100.0 * t.n_in / t.n, t.lk_bias / t.n,
                Tally::se(t.lk_bias, t.lk_bias2, t.n), 100.0 * t.lk_in / t.n);
  return 0;
}
