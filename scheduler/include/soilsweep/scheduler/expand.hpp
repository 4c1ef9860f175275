#pragma once
// Sweep expansion: a SweepSpec (base preset + overrides + axes) becomes the list of fully resolved,
// validated jobs, each keyed by the hash of its canonical spec (DESIGN.md, data flow step 2).
#include <string>
#include <vector>

#include "soilsweep/proto/soilsweep.pb.h"

namespace soilsweep::scheduler {

// The sweep's base SimSpec: the preset named by base_preset (a preset name, or a path relative to
// `sweep_dir`), then the fields set in `base` merged over it. Without base_preset, `base` alone.
v1::SimSpec resolve_base(const v1::SweepSpec& sweep, const std::string& where, const std::string& sweep_dir);

// Cartesian product of the axes (first axis varies slowest) times the seeds (empty = the base seed).
// Every axis path is checked before anything is expanded; every job spec is validated.
// Throws spec::SpecError naming `where`, the axis or job, and the field.
std::vector<v1::JobSpec> expand_sweep(const v1::SweepSpec& sweep, const std::string& where,
                                      const std::string& engine_version, const std::string& sweep_dir = "");

// Number of jobs the sweep expands to, without resolving them.
size_t job_count(const v1::SweepSpec& sweep);

// Loads a sweep file and expands it (sweep_dir = the file's directory).
std::vector<v1::JobSpec> expand_sweep_file(const std::string& path, const std::string& engine_version,
                                           v1::SweepSpec* sweep_out = nullptr);

}  // namespace soilsweep::scheduler
