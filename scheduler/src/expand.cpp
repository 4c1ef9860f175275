// Sweep expansion (see expand.hpp).
#include "soilsweep/scheduler/expand.hpp"

#include <filesystem>

#include "soilsweep/spec/spec.hpp"

namespace soilsweep::scheduler {
namespace fs = std::filesystem;

v1::SimSpec resolve_base(const v1::SweepSpec& sweep, const std::string& where, const std::string& sweep_dir) {
  v1::SimSpec base;
  if (!sweep.base_preset().empty()) {
    std::string ref = sweep.base_preset();
    const bool is_path = ref.find('/') != std::string::npos || ref.find('.') != std::string::npos;
    if (is_path && !sweep_dir.empty() && fs::path(ref).is_relative()) ref = (fs::path(sweep_dir) / ref).string();
    try {
      base = spec::load_sim_spec(ref);
    } catch (const spec::SpecError& e) {
      throw spec::SpecError(where + ": field 'base_preset': " + e.what());
    }
  } else if (!sweep.has_base()) {
    throw spec::SpecError(where + ": field 'base_preset': expected a preset name or a 'base' SimSpec");
  }
  base.MergeFrom(sweep.base());
  return base;
}

size_t job_count(const v1::SweepSpec& sweep) {
  size_t n = 1;
  for (const auto& a : sweep.axes()) n *= static_cast<size_t>(a.values_size());
  return n * static_cast<size_t>(std::max(1, sweep.seeds_size()));
}

std::vector<v1::JobSpec> expand_sweep(const v1::SweepSpec& sweep, const std::string& where,
                                      const std::string& engine_version, const std::string& sweep_dir) {
  if (sweep.name().empty()) throw spec::SpecError(where + ": field 'name': expected a non-empty sweep name");
  const v1::SimSpec base = resolve_base(sweep, where, sweep_dir);
  for (int a = 0; a < sweep.axes_size(); ++a) {
    const auto& axis = sweep.axes(a);
    const std::string aw = where + ": axes[" + std::to_string(a) + "]";
    spec::check_field_path(*v1::SimSpec::descriptor(), axis.path(), aw);
    if (axis.values_size() == 0)
      throw spec::SpecError(aw + ": field 'values' of '" + axis.path() + "': expected at least one value");
    // Check each value parses for the field's type before anything is expanded.
    v1::SimSpec probe = base;
    for (const auto& v : axis.values()) spec::set_field(probe, axis.path(), v, aw);
  }
  std::vector<v1::JobSpec> jobs;
  const size_t n = job_count(sweep);
  jobs.reserve(n);
  const int n_seeds = std::max(1, sweep.seeds_size());
  std::vector<int> idx(static_cast<size_t>(sweep.axes_size()), 0);
  for (size_t j = 0; j < n / static_cast<size_t>(n_seeds); ++j) {
    // idx = mixed-radix digits of j, last axis fastest.
    size_t rem = j;
    for (int a = sweep.axes_size() - 1; a >= 0; --a) {
      const size_t size = static_cast<size_t>(sweep.axes(a).values_size());
      idx[static_cast<size_t>(a)] = static_cast<int>(rem % size);
      rem /= size;
    }
    for (int s = 0; s < n_seeds; ++s) {
      v1::JobSpec job;
      job.set_sweep_name(sweep.name());
      v1::SimSpec* sim = job.mutable_spec();
      *sim = base;
      std::string label;
      for (int a = 0; a < sweep.axes_size(); ++a) {
        const auto& axis = sweep.axes(a);
        const std::string& v = axis.values(idx[static_cast<size_t>(a)]);
        spec::set_field(*sim, axis.path(), v, where);
        job.add_axis_values(v);
        label += (label.empty() ? "" : ", ") + axis.path() + "=" + v;
      }
      if (sweep.seeds_size() > 0) {
        sim->mutable_numerics()->set_seed(sweep.seeds(s));
        label += (label.empty() ? "" : ", ") + std::string("seed=") + std::to_string(sweep.seeds(s));
      }
      spec::validate(*sim, where + ": job " + std::to_string(jobs.size()) + (label.empty() ? "" : " (" + label + ")"));
      job.set_job_key(spec::job_key(*sim, engine_version));
      jobs.push_back(std::move(job));
    }
  }
  return jobs;
}

std::vector<v1::JobSpec> expand_sweep_file(const std::string& path, const std::string& engine_version,
                                           v1::SweepSpec* sweep_out) {
  v1::SweepSpec sweep = spec::load_sweep_spec(path);
  auto jobs = expand_sweep(sweep, path, engine_version, fs::path(path).parent_path().string());
  if (sweep_out) *sweep_out = std::move(sweep);
  return jobs;
}

}  // namespace soilsweep::scheduler
