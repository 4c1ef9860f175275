#pragma once
// The report of one bevameter stage while it runs (PHYSICS.md 13, 3.8): simulated and wall time,
// steps, the largest overlap / radius (from the engine) and its 99th percentile (sampled by the
// stage), logged at the end with the stage's list statistics (debug). The procedure in bevameter.cpp
// fills the rest criterion's fields of `cur` (KE, forces, balance) and keeps the finished reports.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct StageRecorder {

  explicit StageRecorder(World& world) : w(world) {}

  World& w;
  StageReport cur;  // the running stage's report

  void begin(const char* name, int layer, bool rest_stage) {
    cur = StageReport{};
    cur.name = name;
    cur.layer = layer;
    cur.rest_stage = rest_stage;
    t0_ = w.time();
    steps0_ = w.steps();
    rebuilds0_ = w.stats().rebuilds;
    wall0_ = Clock::now();
    w.reset_peak_overlap();
  }
  // 99th percentile of overlap / radius over the active contacts now; the stage keeps the largest.
  void sample_overlaps() {
    buf_.clear();
    w.contact_overlap_fractions(buf_);
    if (buf_.empty()) return;
    const auto k = static_cast<std::ptrdiff_t>(std::floor(0.99 * static_cast<double>(buf_.size() - 1)));
    std::nth_element(buf_.begin(), buf_.begin() + k, buf_.end());
    cur.p99_overlap_fraction = std::max(cur.p99_overlap_fraction, buf_[static_cast<std::size_t>(k)]);
  }
  // The finished report (also logged).
  const StageReport& end() {
    sample_overlaps();
    cur.sim_time_s = w.time() - t0_;
    cur.wall_s = seconds_since(wall0_);
    cur.steps = w.steps() - steps0_;
    cur.max_overlap_fraction = w.stats().peak_overlap_fraction;
    spdlog::info("stage {} (layer {}): {:.4f} s simulated, {} steps, {:.1f} s wall; overlap/r max {:.3f}, p99 {:.3f}{}",
                 cur.name, cur.layer, cur.sim_time_s, cur.steps, cur.wall_s, cur.max_overlap_fraction,
                 cur.p99_overlap_fraction, cur.rest_stage ? (cur.at_rest ? "; at rest" : "; NOT at rest") : "");
    // what a step of this stage costs: the list rebuilds and, at its end, contacts and list entries
    const double ns = static_cast<double>(std::max<std::size_t>(1, w.num_spheres()));
    spdlog::debug("stage {}: {} list rebuild(s); at the end per sphere {:.2f} contacts (sphere-sphere), {:.2f} wall "
                  "contacts, {:.2f} half-list entries",
                  cur.name, w.stats().rebuilds - rebuilds0_, 2.0 * static_cast<double>(w.stats().contacts) / ns,
                  static_cast<double>(w.stats().wall_contacts) / ns, static_cast<double>(w.stats().pairs) / ns);
    return cur;
  }

 private:
  double t0_ = 0;
  std::int64_t steps0_ = 0, rebuilds0_ = 0;
  Clock::time_point wall0_;
  std::vector<double> buf_;
};

}  // namespace soilsweep::dem
