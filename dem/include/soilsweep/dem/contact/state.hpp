#pragma once
// What the contact sub-models hand each other (docs/DESIGN.md "dem/", the contact slots): the
// geometry of one contact (input of every slot) and the normal model's results (input of the
// damping, tangential and Coulomb slots), as LAMMPS's GranularModel holds them for its sub-models.
#include "soilsweep/dem/vecmath.hpp"

namespace soilsweep::dem {

// Geometry of one contact: unit normal n pointing from j (or the wall) to i, overlap delta > 0,
// effective radius and mass, relative velocity of i with respect to j at the contact point.
struct ContactGeom {
  V3 n;
  double delta, rstar, mstar, ri, rj;  // rj = 0 for a wall
  V3 vrel;
};

namespace contact {

// The normal model's results for one contact. f: the elastic/plastic normal force (no damping, no
// pull-off); sn: the normal stiffness S_n = df/d(delta) that the damping and the tangential
// stiffness scale with. EEPA laws also give k1 and delta^(n-1) (dn1); Hertz leaves them 0.
struct NormalState {
  double f = 0, sn = 0;
  double k1 = 0, dn1 = 0;
  double a = 0;  // Hertz: sqrt(R* delta), reused by the Mindlin stiffness (contact_radius())
};

}  // namespace contact
}  // namespace soilsweep::dem
