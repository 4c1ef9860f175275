#pragma once
// The bed library's file format (internal to dem/): a prepared bed is the SSWBED03 header, the
// measures the run had taken while preparing it, its stage reports (count, then per stage the name
// and its numbers), then the World's checkpoint (checkpoint.cpp). Used by run_bevameter
// (bevameter.cpp) to store and restore settled and pre-compressed beds.
#include <cstdint>
#include <string>
#include <vector>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {

struct BedMeta {
  double base_force_n, side_force_n, bed_mass_kg, fill_s, settle_s;
  std::int64_t cost_sphere_steps, save_counter, vtk_counter, stages;
};

// Header, measures and stage reports (m.stages is set from `stages`); the caller appends the World's state.
std::string encode_bed_header(BedMeta m, const std::vector<StageReport>& stages);
// Reads what encode_bed_header wrote; returns the offset of the World's state. Throws Error naming
// `what` for a file that is not a bed checkpoint or is truncated.
std::size_t decode_bed_header(const std::string& bytes, const std::string& what, BedMeta& m,
                              std::vector<StageReport>& stages);

}  // namespace soilsweep::dem
