#pragma once
// The canonical verification cases of the engine (issue 3, "soilsweep verify"): each compares a
// measured quantity with its analytic value. Used by `soilsweep verify` and by tests/dem.
#include <string>
#include <vector>

#include "soilsweep/dem/config.hpp"

namespace soilsweep::dem {

struct Check {
  std::string case_name;   // e.g. "1 sphere-sphere Hertz impact"
  std::string quantity;    // e.g. "coefficient of restitution"
  double measured = 0, analytic = 0;
  double rel_error = 0;    // |measured - analytic| / |scale| (scale = analytic unless noted)
  double tolerance = 0;    // pass when rel_error <= tolerance
  bool pass = false;
  std::string note;        // what was compared, in a few words
};

// `precision`: the engine's storage precision (numerics.precision) the cases run in; the analytic
// values and tolerances are the same in both (case 7 has no dynamics). Case 3 drives the contact law
// directly and stores its history between calls as a World of that precision does.
std::vector<Check> verify_sphere_sphere_impact(Precision precision = Precision::Double);  // 1
std::vector<Check> verify_sphere_wall_impact(Precision precision = Precision::Double);    // 2
std::vector<Check> verify_eepa_loop(Precision precision = Precision::Double);             // 3
std::vector<Check> verify_inclined_clump(Precision precision = Precision::Double);        // 4
std::vector<Check> verify_rolling_friction(Precision precision = Precision::Double);      // 5
std::vector<Check> verify_energy_conservation(int threads = 1, Precision precision = Precision::Double);  // 6
std::vector<Check> verify_clump_mass_properties();                                        // 7
std::vector<Check> verify_bed_at_rest(int threads = 1, Precision precision = Precision::Double);          // 8

// All cases in order.
std::vector<Check> verify_all(int threads = 1, Precision precision = Precision::Double);

// Helper: fills rel_error and pass.
Check make_check(std::string case_name, std::string quantity, double measured, double analytic, double tolerance,
                 std::string note = {}, double scale = 0);

}  // namespace soilsweep::dem
