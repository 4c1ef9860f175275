#pragma once
// A pressure-sinkage curve of one circular plate, SI units, the input of multi-plate laws.
#include <vector>

namespace soilsweep::fitting {

struct PlateCurve {
  double diameter_m = 0;
  std::vector<double> z_m;   // sinkage from first contact
  std::vector<double> p_pa;  // pressure
  // Optional, one per point: trial id (unique across all curves of a fit). Given, intervals
  // are cluster-robust over trials (see lsq.hpp).
  std::vector<int> trial;
};

}  // namespace soilsweep::fitting
