#pragma once
// Seeded generator of synthetic measured bevameter data for the diagnosis tests: a known soil
// of shared/data/soils.csv on several plate sizes, several noisy trials per plate with trial
// scatter, and at most ONE planted effect with a magnitude drawn from the range seen in real
// data (docs/diagnosis.md, "Tests"). The truth is returned next to the data; the tests use it
// only to score the diagnosis, never to steer it.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "soilsweep/fitting/diagnose.hpp"

namespace soilsweep::diagnose_test {

enum class Plant { none, seating_offset, layered_bed, depth_gradient, plate_size_effect, unload_reload, outliers };
const char* plant_name(Plant p);

// How the effect is planted. `model`: the form the detector fits (the tests of detection power).
// `other`: a physically different form of the same effect that no detector models exactly (the
// tests that the diagnosis is not circular):
//   none               trial scatter in k (ln p) instead of in the sinkage scale
//   seating_offset     a thin soft top layer that compresses under a small pressure (springs in
//                      series), not a pure zero shift
//   layered_bed        a stiffer layer below H that adds a quadratic term, no exponent knee
//   depth_gradient     Gibson-type stiffness k (1 + z / z_g): the exponent rises and saturates, not
//                      linear in ln z
//   plate_size_effect  Reece's law p = (c k'c + gamma b k'phi) (z / b)^n with a cohesive part, so the
//                      size exponent changes with b
//   unload_reload      curved unload branches p = p_u ((z - z_p) / (z_u - z_p))^m, m in [1.5, 2.5]
//   outliers           (same as `model`)
enum class Form { model, other };
const char* form_name(Form f);

struct SynthOptions {
  Plant plant = Plant::none;
  Form form = Form::model;
  std::vector<double> diameters_m = {0.04, 0.08, 0.16};  // three sizes, ratio 4
  int trials_per_plate = 6;
  double z_max_m = 0.04;       // loading to this recorded sinkage
  int points = 120;            // loading points per trial (uniform in sinkage)
  double noise_p_rel = 0.02;   // multiplicative pressure noise (sd)
  double noise_p_abs_pa = 10;  // load-cell noise (sd), Pa
  double noise_z_m = 3e-5;     // displacement-sensor noise (sd), m
  double scatter_ln_z = 0.1;   // trial-to-trial scatter of the sinkage scale (sd of ln):
                               // +-20% in sinkage at a given pressure (2 sd), as in the real data
};

struct TrialTruth {
  std::function<double(double)> p_virgin;  // noise-free virgin loading curve p(z) of this trial, Pa
  std::vector<double> p_true;               // noise-free pressure at every recorded point
  std::vector<bool> on_unload;              // point lies on an unload-reload excursion
  std::vector<bool> spike;                  // planted sinkage spike
};

struct Synth {
  std::string soil;
  double n = 0;
  Plant plant = Plant::none;
  // The planted magnitude (SI): offset z0 (m), interface depth (m), exponent change over the
  // range, Reece size exponent, k0 (N/m^3) and Au (N/m^4), spike fraction.
  double offset_m = 0, interface_m = 0, exponent_change = 0, size_exponent = 0, k0 = 0, au = 0,
         spike_fraction = 0;
  Form form = Form::model;
  std::vector<double> unload_at_m;  // recorded sinkages at which the unload excursions start
  std::vector<fitting::diagnose::Trial> trials;
  std::vector<TrialTruth> truth;
  // Population (no trial scatter) virgin curve of a plate: p(z, diameter).
  std::function<double(double, double)> population;
};

Synth make_synthetic(const SynthOptions& opt, std::uint64_t seed);

// A simulated size series for the database-side detectors (particle_scale: sphere radii 0.01, 0.0075,
// 0.005 m at a 0.08 m plate; container_effect: box sides 0.2, 0.3, 0.4 m). The true ln p at z_ref of
// the two most converged soils (finest grains / largest boxes) differs by `change` (0: converged; the
// least converged soil then differs by 0.5, so the series is not flat); each soil is the mean of
// `replicates` seeds whose ln p scatters by `sd_replicate` (the DEM's seed scatter), with its standard
// error (NaN with one seed, as the database reports it). Returned with the context of a measurement
// of `trials` trials scattering by `measured_sd` in ln p.
struct SizeDraw {
  fitting::diagnose::SizeSeries series;
  fitting::diagnose::SizeContext ctx;
};
SizeDraw make_size_series(bool grain, double change, double sd_replicate, int replicates, double measured_sd,
                          int trials, std::uint64_t seed);

// Writes the data in the measured-CSV format of shared/data/README.md (sinkage_mm, pressure_kPa).
void write_csv(const Synth& s, const std::string& path);

}  // namespace soilsweep::diagnose_test
