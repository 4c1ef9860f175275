// Synthetic measured data with one planted effect (see synth.hpp).
#include "synth.hpp"

#include "draws.hpp"
#include "../fitting/support.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace soilsweep::diagnose_test {
namespace {

using SoilRow = fitting::test::Soil;

// The published soils of soils.csv (one reader for the fitting and diagnose tests).
const std::vector<SoilRow>& soils() {
  static const std::vector<SoilRow> rows = fitting::test::load_soils();
  return rows;
}

// Soils for the generator: positive moduli and an exponent in [n_lo, n_hi].
std::vector<SoilRow> eligible(double n_lo, double n_hi) {
  std::vector<SoilRow> out;
  for (const auto& s : soils())
    if (s.n >= n_lo && s.n <= n_hi && s.kc >= 0 && s.kphi > 0) out.push_back(s);
  return out;
}

double number_after(const std::string& text, const std::string& key) {
  std::smatch m;
  const std::regex re(key + "=(-?[0-9.]+)");
  if (!std::regex_search(text, m, re)) throw std::runtime_error("soils.csv: no " + key + " in " + text);
  return std::stod(m[1]);
}

}  // namespace

const char* plant_name(Plant p) {
  switch (p) {
    case Plant::none: return "none";
    case Plant::seating_offset: return "seating_offset";
    case Plant::layered_bed: return "layered_bed";
    case Plant::depth_gradient: return "depth_gradient";
    case Plant::plate_size_effect: return "plate_size_effect";
    case Plant::unload_reload: return "unload_reload";
    case Plant::outliers: return "outliers";
  }
  return "?";
}

const char* form_name(Form f) { return f == Form::model ? "model" : "other"; }

Synth make_synthetic(const SynthOptions& opt, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(opt.plant) +
                      (opt.form == Form::other ? 0x5bd1e995ULL : 0));
  test::Normal normal;  // fixed algorithms: the same data sets under every standard library
  auto gauss = [&] { return normal(rng); };
  auto uni = [&](double a, double b) { return test::uniform(rng, a, b); };
  const bool other = opt.form == Form::other;
  Synth s;
  s.plant = opt.plant;
  s.form = opt.form;

  // The soil: unload cycles use the KRC coarse pit, whose k0/Au were fitted with it; the
  // Reece size effect needs n < 1 to show (k ~ b^(1-n)); otherwise 0.5 <= n <= 1.2.
  SoilRow soil;
  if (opt.plant == Plant::unload_reload) {
    for (const auto& r : soils())
      if (r.name.rfind("KRC coarse", 0) == 0) soil = r;
    if (soil.name.empty()) throw std::runtime_error("soils.csv: no KRC coarse pit row");
    s.k0 = number_after(soil.source, "k0") * 1e3 * uni(0.8, 1.2);
    s.au = number_after(soil.source, "Au") * 1e3 * uni(0.8, 1.2);
  } else {
    const auto pool = opt.plant == Plant::plate_size_effect ? eligible(0.5, 0.8) : eligible(0.5, 1.2);
    soil = pool[static_cast<size_t>(rng() % pool.size())];
  }
  s.soil = soil.name;
  s.n = soil.n;
  const double n = soil.n;
  const double b_ref = 0.03;  // m, radius at which the Bekker k is evaluated (no size effect)
  const double k_ref = soil.kc / b_ref + soil.kphi;
  const double r_min = 0.5 * *std::min_element(opt.diameters_m.begin(), opt.diameters_m.end());

  // Planted magnitudes, drawn from the ranges of the real data (docs/diagnosis.md).
  double z0 = 0, H = 0, dn = 0, g = 0, beta = 0;
  // the other forms (synth.hpp): soft-layer thickness and its pressure scale (relative to k z^n at
  // its depth), the layer's quadratic gain, Gibson depth, Reece's cohesive share, unload curvature
  double soft_h = 0, soft_f = 0, quad = 0, z_gibson = 0, reece_ratio = 0, curve_m = 0, sd_ln_k = 0;
  const double z_c = std::sqrt(0.002 * opt.z_max_m);  // centre (log) of the loaded range
  const double d_lo = *std::min_element(opt.diameters_m.begin(), opt.diameters_m.end());
  const double d_hi = *std::max_element(opt.diameters_m.begin(), opt.diameters_m.end());
  switch (opt.plant) {
    case Plant::none:
      if (other) sd_ln_k = opt.scatter_ln_z;  // the same ln p scatter as ln z scatter gives at n = 1
      break;
    case Plant::seating_offset:
      if (other) {
        soft_h = uni(1.5e-3, 4e-3);
        soft_f = uni(0.05, 0.2);
        s.offset_m = soft_h;
      } else {
        z0 = s.offset_m = uni(1.5e-3, 4e-3);
      }
      break;
    case Plant::layered_bed:
      H = s.interface_m = uni(1.0, 1.5) * r_min;
      if (other) quad = uni(2.0, 5.0);
      else dn = uni(1.0, 2.0);
      break;
    case Plant::depth_gradient:
      if (other) {
        z_gibson = uni(5e-3, 15e-3);
        s.exponent_change = opt.z_max_m / (opt.z_max_m + z_gibson) - 0.002 / (0.002 + z_gibson);
      } else {
        s.exponent_change = uni(0.6, 1.0);
        g = s.exponent_change / std::log(opt.z_max_m / 0.002);
      }
      break;
    case Plant::plate_size_effect:
      if (other) {
        // gamma b k'phi / (c k'c) at b_ref: cohesion dominates, so p falls with b (exponent ~ -n)
        reece_ratio = uni(0.05, 0.2);
        s.size_exponent = std::log((1 + reece_ratio * 0.5 * d_hi / b_ref) / (1 + reece_ratio * 0.5 * d_lo / b_ref)) /
                              std::log(d_hi / d_lo) - n;
      } else {
        beta = s.size_exponent = 1.0 - n;
      }
      break;
    case Plant::unload_reload:
      if (other) curve_m = uni(1.5, 2.5);
      break;
    case Plant::outliers: s.spike_fraction = uni(0.01, 0.03); break;
  }
  const double m_sharp = 8.0;  // sharpness of the layer's knee

  // The soil alone (no soft top layer).
  auto soil_curve = [=](double z, double diameter, double scale, double off) {
    const double t = z - off;
    if (!(t > 0)) return 0.0;
    double kb = k_ref * std::pow(0.5 * diameter / b_ref, beta);
    if (reece_ratio > 0) {  // Reece: (c k'c + gamma b k'phi) (z / b)^n, equal to k_ref z^n at b_ref
      const double b = 0.5 * diameter;
      kb = k_ref * (1 + reece_ratio * b / b_ref) / (1 + reece_ratio) * std::pow(b / b_ref, -n);
    }
    double lp = std::log(kb) + n * std::log(t / scale);
    if (H > 0 && dn > 0) lp += dn / m_sharp * std::log1p(std::pow(t / H, m_sharp));
    if (quad > 0 && t > H) lp += std::log1p(quad * std::pow((t - H) / H, 2));
    if (g != 0) lp += 0.5 * g * std::pow(std::log(t / z_c), 2);
    if (z_gibson > 0) lp += std::log1p(t / z_gibson);
    return std::exp(lp);
  };
  // With a soft top layer of thickness h in series: the recorded sinkage is the soil's plus the
  // layer's compression h (1 - exp(-p / p_s)); p(z) is found by bisection (z(p) is increasing).
  auto curve = [=](double z, double diameter, double scale, double off) {
    if (soft_h <= 0) return soil_curve(z, diameter, scale, off);
    const double p_s = soft_f * soil_curve(soft_h, diameter, scale, 0.0);
    auto z_of = [&](double p) {
      const double kz = soil_curve(1.0, diameter, scale, 0.0);  // k of this plate and trial (z = 1 m)
      return std::pow(p / kz, 1.0 / n) + soft_h * (1 - std::exp(-p / p_s));
    };
    double lo = 0, hi = soil_curve(z, diameter, scale, 0.0);  // z_of(hi) >= z
    for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (z_of(mid) < z ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  s.population = [=](double z, double diameter) { return curve(z, diameter, 1.0, z0); };

  int trial_no = 0;
  for (double D : opt.diameters_m) {
    for (int j = 0; j < opt.trials_per_plate; ++j, ++trial_no) {
      fitting::diagnose::Trial tr;
      TrialTruth tt;
      tr.id = std::string("synthetic-") + plant_name(opt.plant) + "-" + std::to_string(trial_no);
      tr.plate_diameter_m = D;
      // trial scatter: in the sinkage scale, or (Plant::none, other form) in k
      const double scale = sd_ln_k > 0 ? std::exp(-gauss() * sd_ln_k / n) : std::exp(opt.scatter_ln_z * gauss());
      const double off = z0 > 0 ? std::max(0.0, z0 + 1.5e-4 * gauss()) : 0.0;
      tt.p_virgin = [=](double z) { return curve(z, D, scale, off); };
      const double p_peak = curve(opt.z_max_m, D, scale, off);
      auto push = [&](double z, double p, bool unload) {
        tr.z_m.push_back(z + opt.noise_z_m * gauss());
        tr.p_pa.push_back(p * (1 + opt.noise_p_rel * gauss()) + opt.noise_p_abs_pa * gauss());
        tt.p_true.push_back(p);
        tt.on_unload.push_back(unload);
        tt.spike.push_back(false);
      };
      for (int i = 0; i < 3; ++i) push(0.0, 0.0, false);  // before contact
      std::vector<double> z_unload;
      if (opt.plant == Plant::unload_reload)
        z_unload = {0.3 * opt.z_max_m, 0.55 * opt.z_max_m, 0.8 * opt.z_max_m};
      size_t next_unload = 0;
      for (int i = 1; i <= opt.points; ++i) {
        const double z = opt.z_max_m * i / opt.points;
        // Seating: the plate sinks to the offset under near-zero load.
        const double p = z <= off ? uni(0.0, 0.005) * p_peak : curve(z, D, scale, off);
        push(z, p, false);
        if (next_unload < z_unload.size() && z >= z_unload[next_unload]) {
          if (trial_no == 0) s.unload_at_m.push_back(z);
          const double ku = s.k0 + s.au * z;  // Wong: unload slope grows with unload sinkage
          if (curve_m > 0) {
            // curved: p = p_u s^m on z = z_p + s (z_u - z_p), initial slope ku, down to 10 % of p_u
            const double span = curve_m * p / ku, s_end = std::pow(0.1, 1 / curve_m);
            auto at = [&](int u) { return 1 - (1 - s_end) * u / 8.0; };
            for (int u = 1; u <= 8; ++u) push(z - span * (1 - at(u)), p * std::pow(at(u), curve_m), true);
            for (int u = 7; u >= 1; --u) push(z - span * (1 - at(u)), p * std::pow(at(u), curve_m), true);
          } else {
            const double dz = 0.9 * p / ku;
            for (int u = 1; u <= 8; ++u) push(z - dz * u / 8, p - ku * dz * u / 8, true);
            for (int u = 7; u >= 1; --u) push(z - dz * u / 8, p - ku * dz * u / 8, true);
          }
          ++next_unload;
        }
      }
      if (opt.plant == Plant::outliers) {
        const size_t first = 3, count = tr.z_m.size() - first;
        const auto spikes = static_cast<size_t>(std::llround(s.spike_fraction * static_cast<double>(count)));
        for (size_t c = 0; c < std::max<size_t>(1, spikes); ++c) {
          const size_t i = first + static_cast<size_t>(rng() % count);
          if (tt.spike[i]) continue;
          tt.spike[i] = true;
          const bool down = tr.z_m[i] > 0.015 && uni(0, 1) < 0.2;
          tr.z_m[i] = down ? tr.z_m[i] * uni(0.0, 0.3) : tr.z_m[i] + uni(0.01, 0.3);
        }
      }
      s.trials.push_back(std::move(tr));
      s.truth.push_back(std::move(tt));
    }
  }
  return s;
}

void write_csv(const Synth& s, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "# synthetic measured data (tests/common/synth.cpp): soil '" << s.soil
      << "', planted effect: hidden from the analysis\n";
  out << "trial,plate_diameter_m,point,sinkage_mm,pressure_kPa\n";
  out.precision(10);
  for (const auto& t : s.trials)
    for (size_t i = 0; i < t.z_m.size(); ++i)
      out << t.id << ',' << t.plate_diameter_m << ',' << i << ',' << t.z_m[i] * 1e3 << ','
          << t.p_pa[i] * 1e-3 << '\n';
}

SizeDraw make_size_series(bool grain, double change, double sd_replicate, int replicates, double measured_sd,
                          int trials, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + (grain ? 11u : 13u));
  test::Normal normal;
  auto gauss = [&](std::mt19937_64& r) { return normal(r); };
  SizeDraw d;
  d.series.label = grain ? "synthetic grain series" : "synthetic box series";
  d.series.plate_diameter_m = 0.08;
  d.series.contains_best_match = true;
  // least converged first
  const std::vector<double> sizes = grain ? std::vector<double>{0.01, 0.0075, 0.005} : std::vector<double>{0.2, 0.3, 0.4};
  const std::vector<double> truth = {10.0 + change + 0.5, 10.0 + change, 10.0};
  for (size_t i = 0; i < sizes.size(); ++i) {
    double sum = 0, sq = 0;
    for (int r = 0; r < replicates; ++r) {
      const double v = truth[i] + sd_replicate * gauss(rng);
      sum += v;
      sq += v * v;
    }
    fitting::diagnose::SizePoint p;
    p.job = std::to_string(i + 1);
    p.size_m = sizes[i];
    p.ratio = grain ? 0.08 / (2 * sizes[i]) : sizes[i] / 0.08;
    p.ln_p_ref = sum / replicates;
    p.replicates = replicates;
    p.se_ln_p_ref = replicates >= 2
                        ? std::sqrt(std::max(0.0, (sq - sum * sum / replicates) / (replicates - 1)) / replicates)
                        : std::numeric_limits<double>::quiet_NaN();
    p.rmse_lnp = 0.1 * static_cast<double>(sizes.size() - i);
    d.series.points.push_back(p);
  }
  d.ctx.z_ref_m = 0.01;
  d.ctx.measured_sd_ln_p = measured_sd;
  d.ctx.measured_trials = trials;
  d.ctx.soils = static_cast<long>(sizes.size());
  d.ctx.sizes_m = sizes;
  return d;
}

}  // namespace soilsweep::diagnose_test
