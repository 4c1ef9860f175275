#pragma once
// Sweeps and results for the state-machine tests (no sockets, real SQLite files).
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "soilsweep/proto/protocol.pb.h"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::test {

// A resolved submission: the tiny preset with one axis of static friction values.
inline v1::SubmitRequest tiny_submission(const std::string& name, const std::vector<std::string>& frictions) {
  setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 1);
  v1::SubmitRequest r;
  auto* s = r.mutable_sweep();
  s->set_name(name);
  *s->mutable_base() = spec::load_sim_spec("tiny");
  auto* ax = s->add_axes();
  ax->set_path("material.static_friction");
  for (const auto& f : frictions) ax->add_values(f);
  r.set_source_text("# test sweep " + name);
  r.set_source_path(name + ".textproto");
  return r;
}

// A result as a worker would send it for this lease (the state machine does not look inside).
inline v1::WorkerResult result_for(const std::string& key, std::uint64_t token, double k = 2.5e5, double n = 1.1) {
  v1::WorkerResult w;
  w.set_job_key(key);
  w.set_lease_token(token);
  auto* r = w.mutable_result();
  r->set_job_key(key);
  for (int i = 0; i < 5; ++i) {
    auto* t = r->add_trace();
    t->set_t_s(0.01 * i);
    t->set_sinkage_m(0.001 * i);
    t->set_pressure_pa(k * std::pow(0.001 * i, n));
  }
  r->set_porosity(0.42);
  r->set_spheres(300);
  r->set_particles(100);
  r->set_steps(1000);
  r->set_engine_version("test");
  auto* f = r->mutable_fit();
  f->set_k_si(k);
  f->set_n(n);
  f->set_r2(0.99);
  f->set_points(4);
  return w;
}

}  // namespace soilsweep::test
