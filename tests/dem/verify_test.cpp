// The eight canonical verification cases (the same functions `soilsweep verify` runs).
#include <gtest/gtest.h>

#include "soilsweep/dem/verify.hpp"

namespace soilsweep::dem {
namespace {

// Bounds tighter than `soilsweep verify`'s own tolerances (dem/src/verify_*.cpp), where the method
// says how close the engine must come; matched on the start of the check's quantity. Measured
// errors (this machine, engine 1.1) in brackets.
struct Bound {
  const char* quantity;
  double rel_error;
  const char* why;
};
const Bound kBounds[] = {
    {"coefficient of restitution (e = 0.5)", 2e-3,
     "dt = t_c / 1000: contact onset and release each fall within one step, so the damped contact is "
     "integrated over a duration off by <= 2 dt / t_c [1.2e-4 wall, 2.7e-4 sphere]"},
    {"contact duration, elastic", 2e-3, "counted in whole steps of t_c / 1000, <= 2 steps off [1.0e-3]"},
    {"coefficient of restitution (e = 1)", 1e-6,
     "no damping: velocity Verlet's energy error is O((dt / t_c)^2) = 1e-6 [9.4e-9]"},
    {"loading branch", 1e-12, "closed-form branch evaluated in double: round-off only [7e-16]"},
    {"unloading branch", 1e-12, "closed-form branch: round-off only [1e-15]"},
    {"reload line", 1e-12, "closed-form branch: round-off only [1.8e-16]"},
    {"virgin loading", 1e-12, "closed-form branch: round-off only [7e-16]"},
    {"union volume vs 19 pi r^3 / 6", 1e-12, "exact formula for spacing = r: round-off only [3.4e-16]"},
    {"union volume, engine vs Monte Carlo", 1.6e-3, "4 standard errors of the 4e6-point Monte Carlo (0.039 %) [1.2e-5]"},
    {"acceleration above tan = mu", 1e-6, "constant acceleration: Verlet is exact up to round-off [2.2e-7]"},
    {"deceleration", 1e-9, "constant deceleration: exact up to round-off [1.2e-12]"},
};

void expect_all(const std::vector<Check>& checks) {
  ASSERT_FALSE(checks.empty());
  for (const auto& c : checks) {
    EXPECT_TRUE(c.pass) << c.case_name << ": " << c.quantity << " measured " << c.measured << " analytic "
                        << c.analytic << " rel.err " << c.rel_error << " > tol " << c.tolerance << " (" << c.note
                        << ")";
    for (const Bound& b : kBounds)
      if (c.quantity.rfind(b.quantity, 0) == 0)
        EXPECT_LE(c.rel_error, b.rel_error) << c.case_name << ": " << c.quantity << ": " << b.why;
  }
}

TEST(Verify, SphereSphereHertzImpact) { expect_all(verify_sphere_sphere_impact()); }
TEST(Verify, SphereWallHertzImpact) { expect_all(verify_sphere_wall_impact()); }
TEST(Verify, EepaForceOverlapLoop) { expect_all(verify_eepa_loop()); }
TEST(Verify, ClumpOnInclinedWall) { expect_all(verify_inclined_clump()); }
TEST(Verify, RollingFriction) { expect_all(verify_rolling_friction()); }
TEST(Verify, EnergyConservationClosedBox) { expect_all(verify_energy_conservation(2)); }
TEST(Verify, TripleSphereMassProperties) { expect_all(verify_clump_mass_properties()); }
TEST(Verify, SettledBedWeightOnWalls) { expect_all(verify_bed_at_rest(2)); }

}  // namespace
}  // namespace soilsweep::dem
