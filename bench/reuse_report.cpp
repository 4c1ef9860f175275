// Bed reuse of a finished sweep, from its own database (issue 8 item 4):
//   reuse_report DB [SWEEP]
// Sums, over the sweep's stored results, the sphere-steps each run computed and those of the bed it
// started from, and prints what the sweep cost with reuse against what the same runs cost
// independently (computed + reused: an independent run recomputes its bed).
#include <cstdio>
#include <map>
#include <string>

#include "soilsweep/db/database.hpp"
#include "soilsweep/db/results.hpp"

using namespace soilsweep;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: reuse_report DB [SWEEP]\n");
    return 2;
  }
  try {
    db::OpenOptions o;
    o.mode = db::OpenMode::ReadOnly;
    db::Database d = db::Database::open(argv[1], o);
    db::ResultFilter f;
    if (argc > 2) f.sweep = argv[2];
    const auto rows = db::query_results(d, f);
    std::map<std::string, int> from;
    double computed = 0, reused = 0, wall = 0;
    int missing = 0;
    for (const auto& r : rows) {
      const auto jr = db::stored_result(d, r.job_id);
      if (!jr) continue;
      if (jr->sphere_steps() == 0) ++missing;  // stored by an engine without bed-reuse accounting
      computed += static_cast<double>(jr->sphere_steps());
      reused += static_cast<double>(jr->sphere_steps_reused());
      wall += jr->timings().wall_s();
      ++from[jr->reused_bed().empty() ? "none" : jr->reused_bed()];
    }
    std::printf("%zu results", rows.size());
    for (const auto& [k, n] : from) std::printf(", %d from %s", n, k == "none" ? "scratch" : (k + " bed").c_str());
    std::printf("\nsphere-steps with reuse %.4g, independent runs %.4g: %.1f %% fewer; job wall time sum %.0f s\n",
                computed, computed + reused, computed + reused > 0 ? 100.0 * reused / (computed + reused) : 0.0, wall);
    if (missing) std::printf("(%d results carry no sphere-step count)\n", missing);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reuse_report: %s\n", e.what());
    return 1;
  }
  return 0;
}
