// The eight canonical verification cases (the same functions `soilsweep verify` runs).
#include <gtest/gtest.h>

#include "soilsweep/dem/verify.hpp"

namespace soilsweep::dem {
namespace {

void expect_all(const std::vector<Check>& checks) {
  ASSERT_FALSE(checks.empty());
  for (const auto& c : checks)
    EXPECT_TRUE(c.pass) << c.case_name << ": " << c.quantity << " measured " << c.measured << " analytic "
                        << c.analytic << " rel.err " << c.rel_error << " > tol " << c.tolerance << " (" << c.note
                        << ")";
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
