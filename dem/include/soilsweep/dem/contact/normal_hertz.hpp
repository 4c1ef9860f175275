#pragma once
// Normal slot: Hertz elastic normal force (PHYSICS.md 6), f = (4/3) E* sqrt(R* delta) delta.
#include <cmath>

#include "soilsweep/dem/contact/params.hpp"
#include "soilsweep/dem/contact/state.hpp"

namespace soilsweep::dem::contact {

// A normal model: `history` doubles of contact history after the tangential spring's, force() fills
// the NormalState, contact_radius() gives sqrt(R* delta) to the Mindlin tangential stiffness.
struct HertzNormal {
  static constexpr int history = 0;
  static NormalState force(const PairParams& p, double* /*h*/, const ContactGeom& g) {
    NormalState s;
    s.a = std::sqrt(g.rstar * g.delta);
    s.sn = 2.0 * p.e_star * s.a;             // S_n
    s.f = (2.0 / 3.0) * s.sn * g.delta;      // (4/3) E* sqrt(R* d) d
    return s;
  }
  static double contact_radius(const ContactGeom& /*g*/, const NormalState& s) { return s.a; }
};

}  // namespace soilsweep::dem::contact
