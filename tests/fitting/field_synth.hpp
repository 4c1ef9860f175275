#pragma once
// Synthetic bevameter files sampled like field instruments, from published Bekker soils
// (shared/data/soils.csv): for the coverage study (bench/fit_coverage.cpp) and its 20-draw CI
// version (test_coverage.cpp). Each draw: 3 plates of 0.10-0.30 m, 5-15 trials per plate whose
// sinkage scatters by a per-soil 5-20% (ln s ~ N(0, sigma), so E ln k_trial = ln k), every trial
// ending at one load cap (the mean curve's pressure at 30-80 mm, at least 20 kPa within 0.25 m); points every 1-3 mm of travel, 3-8% pressure noise, 0.1 mm sinkage
// noise; one of three starts (free travel before contact, a logged zero row at the surface, or the
// first row already loaded); written as CSV text in kPa/mm or in N/m and read back by the real
// reader. Truth: n, and k = kc/b + kphi (b = radius) per plate.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../common/draws.hpp"
#include "support.hpp"

namespace soilsweep::fitting::test {

enum class Start { free_travel, zero_row, loaded };

struct FieldDraw {
  std::string csv;                 // the file text
  double n = 0, kc = 0, kphi = 0;  // truth (SI)
  std::vector<double> diameters;   // ascending
  std::string soil;
  Start start = Start::free_travel;
  bool newton_metre = false;       // sinkage_m,force_N instead of sinkage_mm,pressure_kPa
  double spacing_m = 0, noise = 0, scatter = 0;
  int trials_min = 0, trials_max = 0;
  std::vector<double> contact_m;   // true contact of each trial in file sinkage, in file order
  double k_true(double d) const { return kc / (d / 2) + kphi; }
};

// Draw number `i` (deterministic: its own seeded generator; uniforms, normals and the plate
// shuffle by the fixed algorithms of tests/common/draws.hpp, not the standard library's
// distributions or std::shuffle, so a draw is the same file with every standard library).
inline FieldDraw field_draw(const std::vector<Soil>& soils, unsigned i) {
  std::mt19937_64 rng(0x5eed0000ULL + i);
  auto U = [&rng] { return ::soilsweep::test::open_unit(rng); };  // (0, 1)
  ::soilsweep::test::Normal N;
  FieldDraw d;
  const Soil& s = soils[i % soils.size()];
  d.soil = s.name;
  d.n = s.n;
  d.kc = s.kc;
  d.kphi = s.kphi;
  d.start = static_cast<Start>(i / soils.size() % 3);
  d.newton_metre = (i / soils.size() / 3) % 2 == 1;
  d.spacing_m = (1.0 + 2.0 * U()) * 1e-3;
  d.noise = 0.03 + 0.05 * U();
  d.scatter = 0.05 + 0.15 * U();
  const double z_cap = 0.03 + 0.05 * U();  // depth of the mean curve at the load cap
  std::vector<double> pool{0.10, 0.15, 0.20, 0.25, 0.30};
  for (size_t j = pool.size() - 1; j > 0; --j)  // Fisher-Yates
    std::swap(pool[j], pool[static_cast<size_t>(U() * static_cast<double>(j + 1))]);
  d.diameters.assign(pool.begin(), pool.begin() + 3);
  std::sort(d.diameters.begin(), d.diameters.end());
  d.trials_min = 99;
  std::string out = d.newton_metre ? "trial,plate_diameter_m,sinkage_m,force_N\n"
                                   : "trial,plate_diameter_m,sinkage_mm,pressure_kPa\n";
  char line[160];
  for (double dia : d.diameters) {
    const double k = d.k_true(dia);
    // The load cap: the mean curve's pressure at z_cap, but at least 20 kPa (a field test of a
    // soft soil goes deeper, to 0.25 m at most, rather than stop at a few kPa).
    const double p_cap = std::max(k * std::pow(z_cap, d.n), std::min(20e3, k * std::pow(0.25, d.n)));
    const double area = M_PI * dia * dia / 4;
    const int trials = 5 + static_cast<int>(U() * 11);
    d.trials_min = std::min(d.trials_min, trials);
    d.trials_max = std::max(d.trials_max, trials);
    for (int t = 0; t < trials; ++t) {
      const double scale = std::exp(d.scatter * N(rng));  // sinkage of this trial = scale x mean
      const double travel = d.start == Start::free_travel ? 2e-3 + 8e-3 * U() : 0.0;
      const double phase = d.spacing_m * U();
      d.contact_m.push_back(travel);
      // Recorded sinkage x = travel-from-start; true sinkage from contact z = x - travel.
      for (int j = 0;; ++j) {
        double x = j * d.spacing_m;
        if (d.start != Start::free_travel) x = d.start == Start::zero_row ? (j ? phase + (j - 1) * d.spacing_m : 0.0)
                                                                         : phase + j * d.spacing_m;
        else x += phase;
        const double z = x - travel;
        double p = z > 0 ? k * std::pow(z / scale, d.n) : 0.0;
        if (p >= p_cap) break;
        p *= 1 + d.noise * N(rng);
        p += 10.0 * N(rng);  // load-cell noise, 0.01 kPa (what LHS-1 reads at zero load)
        const double xr = x + 1e-4 * N(rng) * (z > 0 || d.start == Start::free_travel ? 1.0 : 0.0);
        char name[32];
        std::snprintf(name, sizeof name, "d%.2f-T%d", dia, t);
        if (d.newton_metre)
          std::snprintf(line, sizeof line, "%s,%.3f,%.7g,%.7g\n", name, dia, xr, p * area);
        else
          std::snprintf(line, sizeof line, "%s,%.3f,%.6g,%.6g\n", name, dia, xr * 1e3, p * 1e-3);
        out += line;
        if (j > 100000) break;
      }
    }
  }
  d.csv = std::move(out);
  return d;
}

}  // namespace soilsweep::fitting::test
