// Material-pair parameters of the contact laws (PHYSICS.md 1, 3.2, 6).
#include "soilsweep/dem/contact/params.hpp"

#include <cmath>

namespace soilsweep::dem {
namespace {

double young(double g, double nu) { return 2.0 * g * (1.0 + nu); }
double beta_abs(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return std::abs(l) / std::sqrt(l * l + M_PI * M_PI);
}

PairParams combine(double gi, double nui, double gj, double nuj, double e, double mu_s, double mu_r,
                   const Material& a, const EepaParams& ep) {
  PairParams p;
  const double Ei = young(gi, nui), Ej = young(gj, nuj);
  p.e_star = 1.0 / ((1 - nui * nui) / Ei + (1 - nuj * nuj) / Ej);
  p.g_star = 1.0 / (2 * (2 - nui) * (1 + nui) / Ei + 2 * (2 - nuj) * (1 + nuj) / Ej);
  p.beta_abs = beta_abs(e);
  p.mu_s = mu_s;
  p.mu_r = mu_r;
  p.cn_coef = 2.0 * std::sqrt(5.0 / 6.0) * p.beta_abs;
  p.ct_over_cn = std::sqrt(4.0 * p.g_star / p.e_star);
  p.f0 = ep.pull_off_force_n;
  p.lambda_p = ep.plasticity_ratio;
  p.k2_over_k1 = 1.0 / (1.0 - ep.plasticity_ratio);
  p.n = ep.slope_exponent;
  p.n_is_15 = ep.slope_exponent == 1.5;
  p.chi = ep.tensile_exponent;
  p.zeta = ep.tangential_stiffness_multiplier;
  p.dgamma = ep.surface_energy_j_m2;
  p.k1_rule = ep.k1_rule;
  p.k1_user = ep.k1_user;
  p.damping = a.normal_damping;
  p.tangential = a.tangential_stiffness;
  p.coulomb = a.coulomb_limit;
  p.cap = ep.delta_min_cap;
  return p;
}

}  // namespace

PairParams make_pair_params(const Material& a, const Material& b) {
  EepaParams ep = a.eepa;
  auto avg = [](double x, double y) { return 0.5 * (x + y); };
  ep.pull_off_force_n = avg(a.eepa.pull_off_force_n, b.eepa.pull_off_force_n);
  ep.surface_energy_j_m2 = avg(a.eepa.surface_energy_j_m2, b.eepa.surface_energy_j_m2);
  ep.plasticity_ratio = avg(a.eepa.plasticity_ratio, b.eepa.plasticity_ratio);
  ep.tangential_stiffness_multiplier =
      avg(a.eepa.tangential_stiffness_multiplier, b.eepa.tangential_stiffness_multiplier);
  return combine(a.shear_modulus_pa, a.poisson_ratio, b.shear_modulus_pa, b.poisson_ratio,
                 avg(a.restitution, b.restitution), avg(a.static_friction, b.static_friction),
                 avg(a.rolling_friction, b.rolling_friction), a, ep);
}

PairParams make_wall_params(const Material& p, const WallMaterial& w) {
  const double e = w.same_as_particles ? p.restitution : w.restitution;
  const double mu = w.same_as_particles ? p.static_friction : w.static_friction;
  const double mr = w.same_as_particles ? p.rolling_friction : w.rolling_friction;
  // PHYSICS.md 14#14: the particle-geometry interaction has its own adhesion (none by default).
  EepaParams ep = p.eepa;
  Material m = p;
  if (!w.adhesion_same_as_particles) {
    ep.pull_off_force_n = w.pull_off_force_n;
    ep.surface_energy_j_m2 = 0;
  }
  if (w.law == WallLaw::HertzMindlin) {
    // Hertz-Mindlin through the EEPA kernel: lambda_p = 0 makes k2 = k1 and the loading line the only
    // branch, k1 = (4/3)E* sqrt(R*) at n = 1.5, HM damping and Mindlin tangential stiffness; no adhesion.
    ep = EepaParams{};
    ep.plasticity_ratio = 0;
    m.normal_damping = NormalDamping::HmStiffness;
    m.tangential_stiffness = TangentialStiffness::Mindlin;
    m.coulomb_limit = CoulombLimit::TotalNormal;
  }
  return combine(p.shear_modulus_pa, p.poisson_ratio, w.shear_modulus_pa, w.poisson_ratio, e, mu, mr, m, ep);
}

}  // namespace soilsweep::dem
