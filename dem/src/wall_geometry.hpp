#pragma once
// Contact geometry of one sphere with one analytic geometry (PHYSICS.md 10): the plane, and the
// finite solid disc (face, side and rim by one closest-point formula). Shared by the force loop
// and the overlap statistics so that both see the same overlap.
#include <algorithm>
#include <cmath>

#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem::detail {

struct WallContact {
  V3 n, c;       // unit normal (geometry -> sphere), contact point
  double delta;  // overlap, > 0 in contact
};

inline WallContact wall_contact(const Geometry& G, const V3& x, double r) {
  WallContact w;
  if (G.kind == Geometry::Kind::Plane) {
    const double hgt = dot(x - G.point, G.normal);
    w.delta = r - hgt;
    w.n = G.normal;
    w.c = x - hgt * w.n;
    return w;
  }
  const V3 d = x - G.point;
  const double z = dot(d, G.normal);
  const V3 rho = d - z * G.normal;
  const double rr = norm(rho), ht = 0.5 * G.thickness;
  const V3 rhat = rr > 0 ? rho * (1.0 / rr) : V3{};
  const double zc = std::clamp(z, -ht, ht), rc = std::min(rr, G.radius);
  w.c = G.point + zc * G.normal + rc * rhat;
  const V3 e = x - w.c;
  const double dd = norm(e);
  if (dd > 0) {
    w.n = e * (1.0 / dd);
    w.delta = r - dd;
  } else {  // centre inside the solid: push out through the nearest face
    const double dface = ht - std::abs(z), dside = G.radius - rr;
    if (dface <= dside) {
      w.n = (z >= 0 ? 1.0 : -1.0) * G.normal;
      w.c = x + dface * w.n;
      w.delta = r + dface;
    } else {
      w.n = rhat;
      w.c = x + dside * w.n;
      w.delta = r + dside;
    }
  }
  return w;
}

}  // namespace soilsweep::dem::detail
