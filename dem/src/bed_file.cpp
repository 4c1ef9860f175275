// The bed library's file framing (bed_file.hpp): header, measures and stage reports.
#include "bed_file.hpp"

#include <cstring>

namespace soilsweep::dem {
namespace {

struct StageNumbers {
  std::int64_t layer, steps, rest_stage, at_rest;
  double sim_time_s, wall_s, mean_ke_j, floor_force_n, side_walls_force_n, bed_weight_n, balance, max_ov, p99_ov,
      plate_lowest_z_m, withdraw_m;
};
constexpr char kBedMagic[8] = {'S', 'S', 'W', 'B', 'E', 'D', '0', '3'};

}  // namespace

std::string encode_bed_header(BedMeta m, const std::vector<StageReport>& stages) {
  m.stages = static_cast<std::int64_t>(stages.size());
  std::string out(kBedMagic, sizeof kBedMagic);
  out.append(reinterpret_cast<const char*>(&m), sizeof m);
  for (const StageReport& r : stages) {
    const StageNumbers n{r.layer, r.steps, r.rest_stage, r.at_rest, r.sim_time_s, r.wall_s, r.mean_ke_j,
                         r.floor_force_n, r.side_walls_force_n, r.bed_weight_n, r.balance, r.max_overlap_fraction,
                         r.p99_overlap_fraction, r.plate_lowest_z_m, r.withdraw_m};
    const std::uint32_t len = static_cast<std::uint32_t>(r.name.size());
    out.append(reinterpret_cast<const char*>(&len), sizeof len);
    out += r.name;
    out.append(reinterpret_cast<const char*>(&n), sizeof n);
  }
  return out;
}

std::size_t decode_bed_header(const std::string& bytes, const std::string& what, BedMeta& m,
                              std::vector<StageReport>& stages) {
  if (bytes.size() < sizeof kBedMagic + sizeof(BedMeta) || bytes.compare(0, sizeof kBedMagic, kBedMagic, sizeof kBedMagic) != 0)
    throw Error(what + ": not a soilsweep bed checkpoint (expected the SSWBED03 header)");
  std::size_t at = sizeof kBedMagic;
  std::memcpy(&m, bytes.data() + at, sizeof m);
  at += sizeof m;
  stages.clear();
  for (std::int64_t k = 0; k < m.stages; ++k) {
    std::uint32_t len = 0;
    if (bytes.size() < at + sizeof len) throw Error(what + ": truncated stage reports");
    std::memcpy(&len, bytes.data() + at, sizeof len);
    at += sizeof len;
    StageNumbers n;
    if (len > 64 || bytes.size() < at + len + sizeof n) throw Error(what + ": truncated stage reports");
    StageReport r;
    r.name.assign(bytes.data() + at, len);
    at += len;
    std::memcpy(&n, bytes.data() + at, sizeof n);
    at += sizeof n;
    r.layer = static_cast<int>(n.layer);
    r.steps = n.steps;
    r.rest_stage = n.rest_stage != 0;
    r.at_rest = n.at_rest != 0;
    r.sim_time_s = n.sim_time_s;
    r.wall_s = n.wall_s;
    r.mean_ke_j = n.mean_ke_j;
    r.floor_force_n = n.floor_force_n;
    r.side_walls_force_n = n.side_walls_force_n;
    r.bed_weight_n = n.bed_weight_n;
    r.balance = n.balance;
    r.max_overlap_fraction = n.max_ov;
    r.p99_overlap_fraction = n.p99_ov;
    r.plate_lowest_z_m = n.plate_lowest_z_m;
    r.withdraw_m = n.withdraw_m;
    stages.push_back(std::move(r));
  }
  return at;
}

}  // namespace soilsweep::dem
