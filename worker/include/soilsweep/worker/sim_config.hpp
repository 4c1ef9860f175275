#pragma once
// The one place where the DEM engine's Config is built from a SimSpec (DESIGN.md "Conventions").
#include "soilsweep/dem/config.hpp"
#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::worker {

// Maps every SimSpec field onto dem::Config. Unset (zero) proto fields that have no meaningful zero
// take the Config default (documented per field in dem/config.hpp); UNSPECIFIED enums take the
// recommended choice. Does not validate: dem::validate / run_bevameter do.
dem::Config to_dem_config(const soilsweep::v1::SimSpec& spec);

}  // namespace soilsweep::worker
