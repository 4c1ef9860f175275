#pragma once
// The Rayleigh time (docs/PHYSICS.md section 7) and the stability limit on the time step: the one
// implementation of the formula. Header-only and dependent on <cmath> alone (CMake target
// soilsweep_physics, dem/CMakeLists.txt), so that the spec library (proto/spec), which may not link the
// engine, computes the same number bit for bit: dem::rayleigh_time (config.hpp) and
// spec::rayleigh_time_s (spec.hpp) both call rayleigh_time_s below.
#include <cmath>

namespace soilsweep::dem {

// Stability limit used by the engine and the spec validator: dt <= kMaxRayleighFraction x Rayleigh
// time of the smallest sphere.
inline constexpr double kMaxRayleighFraction = 0.5;

// Rayleigh time of a sphere of radius r: pi r sqrt(rho / G) / (0.1631 nu + 0.8766), s.
inline double rayleigh_time_s(double radius_m, double density_kg_m3, double shear_modulus_pa, double poisson_ratio) {
  return M_PI * radius_m * std::sqrt(density_kg_m3 / shear_modulus_pa) / (0.1631 * poisson_ratio + 0.8766);
}

}  // namespace soilsweep::dem
