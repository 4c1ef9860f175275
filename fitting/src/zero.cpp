// Paper section 6 preprocessing: z = 0 at the first sample with non-zero pressure.
#include <algorithm>

#include "soilsweep/fitting/bernstein.hpp"

namespace soilsweep::fitting {

Zeroed zero_at_first_contact(std::span<const double> travel_m, std::span<const double> p_pa,
                             double threshold_pa) {
  Zeroed out;
  const size_t n = std::min(travel_m.size(), p_pa.size());
  out.p_pa.assign(p_pa.begin(), p_pa.begin() + static_cast<long>(n));
  out.z_m.assign(travel_m.begin(), travel_m.begin() + static_cast<long>(n));
  for (size_t i = 0; i < n; ++i)
    if (p_pa[i] > threshold_pa) {
      out.first_contact = static_cast<long>(i);
      break;
    }
  const double z0 = out.first_contact >= 0 ? travel_m[static_cast<size_t>(out.first_contact)] : 0.0;
  for (double& z : out.z_m) z -= z0;
  return out;
}

}  // namespace soilsweep::fitting
