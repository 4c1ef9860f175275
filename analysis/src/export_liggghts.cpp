// export-soil --format liggghts (export_soil.hpp, docs/export.md): the stored spec as a LIGGGHTS input
// fragment for `pair_style gran model edinburgh` (the EEPA law of LIGGGHTS-PUBLIC, src/normal_model_edinburgh.h;
// the property names are those of src/global_properties.cpp), the triple-sphere templates of the size
// distribution and the geometry as a second atom type. Values are the soil as the engine ran it (spec
// defaults as worker/sim_config.cpp reads them, coarse-graining applied as dem::coarse_grained does).
#include <cmath>
#include <string>
#include <vector>

#include "export_common.hpp"
#include "soilsweep/analysis/export_soil.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis {
namespace {

using exportfmt::appendf;
using exportfmt::num;
using exportfmt::num12;
using exportfmt::or_default;

// Contact properties of one pair of atom types.
struct PairProps {
  double restitution = 0, friction = 0, rolling_friction = 0;
  double pull_off_n = 0, surface_energy_j_m2 = 0;
  double unloading_ratio = 1;  // k2 / k1 = 1 / (1 - lambda_p) (LIGGGHTS UnloadingStiffness)
  bool operator==(const PairProps&) const = default;
};

// Everything the fragment states, resolved from the spec.
struct Soil {
  double scale = 1;  // coarse-graining scale the engine ran with
  double density = 0, youngs = 0, poisson = 0;
  double wall_youngs = 0, wall_poisson = 0;
  PairProps pp, pw;  // particle-particle, particle-geometry
  double overlap_exponent = 1.5, adhesion_exponent = 1.5;
  bool eepa = true, triple = true;
  double radius_m = 0, spacing_m = 0;  // component sphere radius and centre spacing at scale 1
  double size_mean = 1, size_sd = 0, size_min = 0, size_max = 0;
  bool two_types = false;  // geometry as atom type 2
};

Soil resolve(const v1::SimSpec& s) {
  Soil o;
  o.scale = exportfmt::cg_scale(s.coarse_graining_scale());
  const double s2 = o.scale * o.scale;
  const auto& m = s.material();
  const auto& e = m.eepa();
  o.eepa = m.contact_law() == v1::EEPA;
  o.density = m.density_kg_m3();
  o.poisson = m.poisson_ratio();
  o.youngs = 2 * m.shear_modulus_pa() * (1 + m.poisson_ratio());
  o.pp.restitution = m.restitution();
  o.pp.friction = m.static_friction();
  o.pp.rolling_friction = m.rolling_friction();
  if (o.eepa) {
    o.pp.pull_off_n = e.pull_off_force_n() * s2;
    o.pp.surface_energy_j_m2 = e.surface_energy_j_m2() * o.scale;
    o.pp.unloading_ratio = 1 / (1 - e.plasticity_ratio());
    o.overlap_exponent = or_default(e.slope_exponent(), 1.5);
    o.adhesion_exponent = or_default(e.tensile_exponent(), 1.5);
  }
  const auto& w = s.wall();
  o.wall_poisson = w.poisson_ratio();
  o.wall_youngs = 2 * w.shear_modulus_pa() * (1 + w.poisson_ratio());
  o.pw = o.pp;
  if (!w.same_as_particles()) {
    o.pw.restitution = w.restitution();
    o.pw.friction = w.static_friction();
    o.pw.rolling_friction = w.rolling_friction();
  }
  if (w.contact_law() == v1::WALL_HERTZ_MINDLIN) {
    o.pw.pull_off_n = o.pw.surface_energy_j_m2 = 0;
    o.pw.unloading_ratio = 1;
  } else if (!w.adhesion_same_as_particles()) {
    o.pw.pull_off_n = o.eepa ? w.pull_off_force_n() * s2 : 0;
    o.pw.surface_energy_j_m2 = 0;
  }
  o.two_types = !(o.pw == o.pp) || o.wall_youngs != o.youngs || o.wall_poisson != o.poisson;
  const auto& p = s.particle();
  o.triple = p.shape() != v1::SINGLE_SPHERE;
  o.radius_m = p.sphere_radius_m() * o.scale;
  o.spacing_m = or_default(p.sphere_spacing_m(), p.sphere_radius_m()) * o.scale;
  o.size_mean = or_default(p.size().mean(), 1.0);
  o.size_sd = p.size().sd();
  o.size_min = p.size().min();
  o.size_max = p.size().max();
  return o;
}

// One template of the discrete size distribution: a scale factor on all lengths and its share.
struct Bin {
  double scale = 1, number = 1, mass = 1;
};
constexpr int kSizeBins = 5;

// The truncated normal of the scale factor (PHYSICS.md 8.3: redrawn outside [min, max]) as kSizeBins
// equal-width bins at their centres: number fractions from the normal's probabilities, mass fractions
// (what fix particledistribution/discrete takes) with the cube of the scale.
std::vector<Bin> size_bins(const Soil& g) {
  if (!(g.size_sd > 0)) return {Bin{g.size_mean, 1, 1}};
  double lo = g.size_min, hi = g.size_max;
  if (!(hi > lo)) {
    lo = std::max(g.size_mean - 3 * g.size_sd, 0.1 * g.size_mean);
    hi = g.size_mean + 3 * g.size_sd;
  }
  auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - g.size_mean) / (g.size_sd * std::sqrt(2.0))); };
  std::vector<Bin> bins;
  double nsum = 0, msum = 0;
  const double w = (hi - lo) / kSizeBins;
  for (int i = 0; i < kSizeBins; ++i) {
    const double a = lo + i * w, b = a + w;
    Bin bin{(a + b) / 2, cdf(b) - cdf(a), 0};
    bin.mass = bin.number * bin.scale * bin.scale * bin.scale;
    nsum += bin.number;
    msum += bin.mass;
    bins.push_back(bin);
  }
  for (auto& b : bins) {
    b.number /= nsum;
    b.mass /= msum;
  }
  return bins;
}

// LIGGGHTS seeds are primes above 10000.
long prime_at_least(long n) {
  for (;; ++n) {
    bool prime = n > 1;
    for (long d = 2; d * d <= n && prime; ++d) prime = n % d != 0;
    if (prime) return n;
  }
}

// "v11 v12 v21 v22" of a per-type-pair property (one value when there is one type).
std::string pair_matrix(const Soil& g, double PairProps::*field) {
  if (!g.two_types) return "1 " + num12(g.pp.*field);
  const double a = g.pp.*field, b = g.pw.*field;
  return "2 " + num12(a) + " " + num12(b) + " " + num12(b) + " " + num12(b);
}
std::string per_type(const Soil& g, double particle, double wall) {
  return g.two_types ? num12(particle) + " " + num12(wall) : num12(particle);
}

void header(std::string& t, const StoredSoil& soil, const Soil& g, std::vector<std::string>& warnings) {
  const StoredRun& job = soil.job;
  const db::ResultView& r = job.row;
  appendf(t, "# soilsweep export-soil: LIGGGHTS input fragment of the DEM soil of job %lld (key %s)\n",
          static_cast<long long>(r.job_id), r.job_key.c_str());
  appendf(t, "# database %s; soilsweep %s, engine %s (the engine that ran the job)\n", soil.source.c_str(),
          SOILSWEEP_VERSION, r.engine_version.c_str());
  if (r.fit_ok)
    appendf(t, "# fitted p = k z^n on the %g m plate: k = %.6g kN/m^(n+2), n = %.4f, porosity %.4f (R^2 %.4f)\n",
            r.diameter_m, r.k_si * 1e-3, r.n, r.porosity, r.r2);
  else
    appendf(t, "# no usable p = k z^n fit stored (%s); porosity %.4f\n", r.fit_message.c_str(), r.porosity);
  appendf(t,
          "# soil: static friction %s, pull-off force %s N, pre-compression %s m, seed %llu; %zu stored run(s) of "
          "this soil in the database\n",
          num(r.static_friction).c_str(), num(r.pull_off_force_n).c_str(), num(r.precompression_m).c_str(),
          static_cast<unsigned long long>(r.seed), soil.runs.size());
  t += "#\n# Include it after your own set-up lines, e.g.\n"
       "#   units si                      (every value here is SI)\n"
       "#   atom_style granular\n#   atom_modify map array\n#   communicate single vel yes\n#   newton off\n";
  appendf(
      t, "#   create_box %d REGION          (%s)\n", g.two_types ? 2 : 1,
      g.two_types ? "atom type 1 = soil particles, 2 = plate and walls" : "one atom type: particles, plate and walls");
  t += "#   include soil.liggghts\n"
       "# then insert with the distribution soil_pdd, e.g.\n"
       "#   fix ins all insert/pack seed 100003 distributiontemplate soil_pdd insert_every once overlapcheck yes "
       "all_in yes particles_in_region N region R\n";
  if (g.triple)
    t += "# integrate the clumps with `fix ms all multisphere` (not fix nve/sphere),\n";
  else
    t += "# integrate with `fix integr all nve/sphere`,\n";
  appendf(t,
          "# and give plate and walls the same model, e.g.\n"
          "#   fix plate all wall/gran model edinburgh tangential history rolling_friction epsd2 mesh n_meshes 1 "
          "meshes PLATE%s\n",
          g.two_types ? "  (mesh of atom type 2: fix mesh/surface ... type 2)" : "");
  const v1::SimSpec& s = job.spec;
  appendf(
      t,
      "# The soilsweep run: timestep %.4g s (%s the Rayleigh time %.4g s of the smallest sphere), gravity %g m/s^2\n",
      spec::effective_time_step_s(s),
      s.numerics().time_step_s() > 0 ? "given; beside" : (num(s.numerics().rayleigh_fraction()) + " x").c_str(),
      spec::rayleigh_time_s(s), s.gravity_m_s2());
  t += "# model edinburgh is the EEPA law of LIGGGHTS-PUBLIC (in 3.8.0, the Debian liggghts package).\n";

  // Where LIGGGHTS computes this soil differently from the soilsweep engine (docs/PHYSICS.md).
  std::vector<std::string> diff;
  const auto& m = s.material();
  if (g.eepa && m.normal_damping() != v1::CONSTANT_K1)
    diff.push_back(
        "normal damping: LIGGGHTS c_n = 2|beta| sqrt(m* k1) (k1 constant, PHYSICS.md 3.6 A); the soil ran "
        "with the Hertz-Mindlin form 2 sqrt(5/6)|beta| sqrt(S_n m*) (B)");
  if (g.eepa && m.tangential_stiffness() != v1::MINDLIN)
    diff.push_back(
        "tangential stiffness: LIGGGHTS uses 8 G* sqrt(R* delta) and no multiplier; the soil ran with zeta = " +
        num(or_default(m.eepa().tangential_stiffness_multiplier(), 2.0 / 3.0)) +
        (m.tangential_stiffness() == v1::ZETA_SECANT ? " x k1 delta^(n-1)" : " x n k1 delta^(n-1)") +
        " (PHYSICS.md 4)");
  diff.push_back(
      "rolling friction: rolling_friction epsd2 (elastic-plastic spring, limit mu_r R* |F_n|); the soil ran "
      "with EDEM's standard constant directional torque mu_r |F_n| R_i (PHYSICS.md 5)");
  if (m.coulomb_limit() == v1::EXCLUDING_PULL_OFF)
    diff.push_back("Coulomb limit: LIGGGHTS |F_t| <= mu |F_n| with f0 in F_n; the soil ran with mu max(0, F_n - f0)");
  if (g.eepa && g.pp.surface_energy_j_m2 > 0 && m.eepa().delta_min_cap() != v1::HALF_DELTA_P)
    diff.push_back(
        "adhesion cap: LIGGGHTS delta_min = delta_p / 2; the soil ran with (1/2)^(1/n) delta_p (PHYSICS.md 3.4)");
  if (g.eepa && s.wall().contact_law() == v1::WALL_HERTZ_MINDLIN)
    diff.push_back(
        "geometry: the soil ran with elastic Hertz-Mindlin plates and walls; here model edinburgh with "
        "UnloadingStiffness 1 and no adhesion for them (the same elastic normal spring)");
  if (!g.eepa)
    diff.push_back(
        "the soil ran with Hertz-Mindlin contacts; here model edinburgh with UnloadingStiffness 1 and no "
        "adhesion (the same normal spring; LIGGGHTS' model hertz is the exact equivalent)");
  if (m.eepa().k1_user_n_m_pow_n() > 0) {
    diff.push_back("the soil ran with k1 = " + num(m.eepa().k1_user_n_m_pow_n()) +
                   " N/m^n given directly; LIGGGHTS derives k1 = 4/3 E* sqrt(R*) from youngsModulus");
    warnings.push_back(
        "liggghts: the spec sets material.eepa.k1_user_n_m_pow_n, which model edinburgh cannot take: "
        "its k1 comes from youngsModulus");
  }
  if (g.scale != 1)
    diff.push_back("coarse-grained run (scale " + num(g.scale) +
                   "): grains x s, pull-off forces x s^2, surface energy "
                   "x s as the engine ran them (the csv export has the nominal spec)" +
                   std::string(s.coarse_graining_keep_bond_number()
                                   ? "; the bed was filled at the fine bed's Bond "
                                     "number (pull-off x s^3), the values here hold from the trim on"
                                   : ""));
  bool layer_overrides = false;
  for (const auto& l : s.bed().layers()) layer_overrides |= l.has_material() || l.has_particle();
  if (layer_overrides) {
    diff.push_back("layered bed: the layers' own materials and grains are not in this fragment (the base ones are)");
    warnings.push_back("liggghts: the bed is layered; only the base material and grain are exported");
  }
  t += "# Differences from the soilsweep engine that ran this soil:\n";
  for (const auto& d : diff) t += "#   - " + d + "\n";
}

}  // namespace

SoilExport liggghts_fragment(const StoredSoil& soil) {
  SoilExport out;
  const Soil g = resolve(soil.job.spec);
  std::string& t = out.text;
  header(t, soil, g, out.warnings);
  t += "\n";
  if (g.youngs > 1e9 || (g.two_types && g.wall_youngs > 1e9))
    t += "hard_particles yes  # youngsModulus above 1e9 Pa (LIGGGHTS refuses it in SI units without this)\n";
  t += "pair_style gran model edinburgh tangential history rolling_friction epsd2\n";
  t += "pair_coeff * *\n\n";
  appendf(t, "fix soil_E all property/global youngsModulus peratomtype %s  # Pa, E = 2 G (1 + nu)\n",
          per_type(g, g.youngs, g.wall_youngs).c_str());
  appendf(t, "fix soil_nu all property/global poissonsRatio peratomtype %s\n",
          per_type(g, g.poisson, g.wall_poisson).c_str());
  appendf(t, "fix soil_e all property/global coefficientRestitution peratomtypepair %s\n",
          pair_matrix(g, &PairProps::restitution).c_str());
  appendf(t, "fix soil_mu all property/global coefficientFriction peratomtypepair %s\n",
          pair_matrix(g, &PairProps::friction).c_str());
  appendf(t, "fix soil_mur all property/global coefficientRollingFriction peratomtypepair %s\n",
          pair_matrix(g, &PairProps::rolling_friction).c_str());
  t += "# EEPA (model edinburgh): f0 (N, negative = attractive), surface energy (J/m^2), k2/k1 = 1/(1 - lambda_p),\n"
       "# slope exponent n (overlapExponent), tensile exponent chi (adhesionExponent)\n";
  appendf(t, "fix soil_f0 all property/global pullOffForce peratomtypepair %s\n",
          pair_matrix(g, &PairProps::pull_off_n).c_str());
  appendf(t, "fix soil_gamma all property/global surfaceEnergy peratomtypepair %s\n",
          pair_matrix(g, &PairProps::surface_energy_j_m2).c_str());
  appendf(t, "fix soil_k2k1 all property/global UnloadingStiffness peratomtypepair %s\n",
          pair_matrix(g, &PairProps::unloading_ratio).c_str());
  appendf(t,
          "fix soil_kadh all property/global coefficientAdhesionStiffness peratomtypepair %s  # used only with "
          "fixKc on\n",
          g.two_types ? "2 0 0 0 0" : "1 0");
  appendf(t, "fix soil_dex all property/global overlapExponent scalar %s\n", num(g.overlap_exponent).c_str());
  appendf(t, "fix soil_cex all property/global adhesionExponent scalar %s\n\n", num(g.adhesion_exponent).c_str());

  const std::vector<Bin> bins = size_bins(g);
  if (g.triple)
    appendf(t, "# Triple-sphere clump (PHYSICS.md 8.1): three spheres of radius %s m on a line, centres %s m apart;\n",
            num12(g.radius_m).c_str(), num12(g.spacing_m).c_str());
  else
    appendf(t, "# Single sphere of radius %s m;\n", num12(g.radius_m).c_str());
  if (g.size_sd > 0)
    appendf(t,
            "# all lengths scaled by s ~ normal(mean %s, sd %s) redrawn outside [%s, %s], as %d templates at the "
            "bin centres\n# (weights: mass fractions; number fractions in each line's comment)\n",
            num(g.size_mean).c_str(), num(g.size_sd).c_str(), num(g.size_min).c_str(), num(g.size_max).c_str(),
            kSizeBins);
  else
    appendf(t, "# all lengths scaled by %s (monodisperse)\n", num(g.size_mean).c_str());
  long seed = 10007;
  std::string dist;
  for (size_t i = 0; i < bins.size(); ++i) {
    const Bin& b = bins[i];
    seed = prime_at_least(seed + 1000);
    const double r = g.radius_m * b.scale, d = g.spacing_m * b.scale;
    const std::string id = "soil_pts" + std::to_string(i + 1);
    if (g.triple)
      appendf(t,
              "fix %s all particletemplate/multisphere %ld atom_type 1 density constant %s nspheres 3 ntry 1000000 "
              "spheres %s 0 0 %s 0 0 0 %s %s 0 0 %s type %zu  # s = %s, number fraction %s\n",
              id.c_str(), seed, num12(g.density).c_str(), num12(-d).c_str(), num12(r).c_str(), num12(r).c_str(),
              num12(d).c_str(), num12(r).c_str(), i + 1, num12(b.scale).c_str(), num12(b.number).c_str());
    else
      appendf(t,
              "fix %s all particletemplate/sphere %ld atom_type 1 density constant %s radius constant %s  # s = %s, "
              "number fraction %s\n",
              id.c_str(), seed, num12(g.density).c_str(), num12(r).c_str(), num12(b.scale).c_str(),
              num12(b.number).c_str());
    dist += " " + id + " " + num12(b.mass);
  }
  appendf(t, "fix soil_pdd all particledistribution/discrete %ld %zu%s\n", prime_at_least(seed + 1000), bins.size(),
          dist.c_str());
  return out;
}

}  // namespace soilsweep::analysis
