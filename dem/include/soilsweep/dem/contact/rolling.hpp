#pragma once
// Rolling slot (PHYSICS.md 5): EDEM's standard rolling friction, a constant directional torque.
// Each contact adds the magnitude mu_r |F_n| |c - X| to each body it touches (the force loops,
// forces.cpp, when a pair has mu_r > 0); the body pass (world.cpp) turns the sum against the body's
// spin and limits it so that one step never reverses the spin.
#include <algorithm>

#include "soilsweep/dem/vecmath.hpp"

namespace soilsweep::dem::contact {

struct StandardRolling {
  // The torque magnitude one contact puts on a body: mu_r |F_n| |lever| (lever: body centre to the
  // contact point; fn: the |F_n| the contact law returned).
  static double torque(double mu_r, double fn, V3 lever) { return mu_r * fn * norm(lever); }
  // The summed magnitude m, at most what stops a spin |w| within one step dt (winv = w^T I^-1 w of
  // the unit spin axis).
  static double limited(double m, double w, double dt, double winv) { return std::min(m, w / (dt * winv)); }
};

}  // namespace soilsweep::dem::contact
