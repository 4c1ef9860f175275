#pragma once
// Rigid multi-sphere particle templates and their exact mass properties (PHYSICS.md 8).
#include <cstdint>
#include <vector>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/vecmath.hpp"

namespace soilsweep::dem {

// A clump at scale 1: sphere centres in the body frame (principal axes, centre of mass at the
// origin), radii, and the mass properties of the UNION of the spheres (overlaps counted once).
struct ClumpTemplate {
  std::vector<V3> offsets;
  std::vector<double> radii;
  double volume_m3 = 0;
  double mass_kg = 0;
  V3 inertia_kg_m2;          // principal moments about the centre of mass
  double bounding_radius_m = 0;  // max |offset| + radius
};

// Coaxial spheres along the body x axis: exact union volume and inertia by piecewise Gauss
// quadrature of the disc cross-sections (the integrands are polynomials on each piece).
// `centres_x` are the sphere centres on the axis (shifted so the centre of mass is at 0).
ClumpTemplate make_coaxial_template(std::vector<double> centres_x, std::vector<double> radii, double density);

// The engine's templates: one sphere, or three spheres in a line with centre spacing
// `spacing` (0 = radius).
ClumpTemplate make_template(Shape shape, double radius, double spacing, double density);

// Mass properties of the union of arbitrary spheres by Monte-Carlo sampling of the bounding box
// (the general method of LIGGGHTS fix particletemplate/multisphere), with the standard error of
// the volume. Used to verify make_coaxial_template and for the porosity probe's method.
struct MonteCarloMassProps {
  double volume_m3, volume_stderr_m3, mass_kg;
  V3 centre_of_mass;
  double inertia[3][3];  // about the centre of mass, kg m^2
};
MonteCarloMassProps monte_carlo_mass_properties(const std::vector<V3>& centres, const std::vector<double>& radii,
                                                double density, std::int64_t samples, std::uint64_t seed);

// Symmetric 3x3 eigenvalues (ascending) by Jacobi rotations.
V3 symmetric_eigenvalues(const double a[3][3]);

}  // namespace soilsweep::dem
