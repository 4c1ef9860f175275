// Overlap statistics of the active contacts (PHYSICS.md 3.8): large overlaps of a soft bed under load
// are physics, so the engine reports their distribution per stage instead of stopping on them.
#include <algorithm>
#include <cmath>

#include "soilsweep/dem/world.hpp"
#include "wall_geometry.hpp"

namespace soilsweep::dem {

void World::contact_overlap_fractions(std::vector<double>& out) const {
  const bool periodic = s_.periodic_x || s_.periodic_y;
  for (std::size_t i = 0; i + 1 < row_.size(); ++i) {
    const SphereState& a = st_[i];
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (!pact_[uk]) continue;
      const SphereState& b = st_[static_cast<std::size_t>(pj_[uk])];
      double dx = a.x - b.x, dy = a.y - b.y;
      if (periodic) {
        const int c = pimg_[uk];
        dx -= (c % 5 - 2) * s_.period_x;
        dy -= (c / 5 - 2) * s_.period_y;
      }
      const double d = a.r + b.r - std::sqrt(dx * dx + dy * dy + (a.z - b.z) * (a.z - b.z));
      if (d > 0) out.push_back(d / std::min(a.r, b.r));
    }
  }
  for (std::size_t k = 0; k < wi_.size(); ++k) {
    if (!wact_[k]) continue;
    const Geometry& G = geoms_[wg_[k]];
    if (!G.active) continue;
    const SphereState& a = st_[static_cast<std::size_t>(wi_[k])];
    const double d = detail::wall_contact(G, V3{a.x, a.y, a.z}, a.r).delta;
    if (d > 0) out.push_back(d / a.r);
  }
}

}  // namespace soilsweep::dem
