#pragma once
// Interaction parameters of one material pair, shared by every contact sub-model (dem/src/contact/params.cpp).
#include "soilsweep/dem/config.hpp"

namespace soilsweep::dem {

// Interaction parameters of one material pair (particle-particle or particle-wall), computed
// once before the first step.
struct PairParams {
  double e_star = 0;       // Pa, 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double g_star = 0;       // Pa, 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j
  double beta_abs = 0;     // |ln e| / sqrt(ln^2 e + pi^2)
  double mu_s = 0, mu_r = 0;
  // derived for Hertz-Mindlin: c_n = cn_coef sqrt(S_n m*), c_t = ct_over_cn c_n
  double cn_coef = 0;      // 2 sqrt(5/6) |beta|
  double ct_over_cn = 0;   // sqrt(S_t / S_n) = sqrt(4 G*/E*)
  // EEPA
  double f0 = 0, lambda_p = 0, k2_over_k1 = 1, n = 1.5, chi = 1.5, zeta = 2.0 / 3.0, dgamma = 0;
  bool n_is_15 = true;
  K1Rule k1_rule = K1Rule::Elastic;
  double k1_user = 0;
  NormalDamping damping = NormalDamping::HmStiffness;
  TangentialStiffness tangential = TangentialStiffness::ZetaTangent;
  CoulombLimit coulomb = CoulombLimit::TotalNormal;
  DeltaMinCap cap = DeltaMinCap::SelfConsistent;
};

// Particle-particle parameters. Different materials: restitution, frictions and the EEPA
// numbers are averaged, the choices (enums) come from `a`.
PairParams make_pair_params(const Material& a, const Material& b);
// Particle-wall parameters: elastic constants of the wall material, interaction values from the
// wall material or (same_as_particles) from the particle material.
PairParams make_wall_params(const Material& p, const WallMaterial& w);

}  // namespace soilsweep::dem
