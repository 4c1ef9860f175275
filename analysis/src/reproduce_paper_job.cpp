// The measured paper-fidelity job of the cost section (`soilsweep reproduce --paper-job FILE`): reads
// a `bench/paper_job --json` measurement and projects the paper's grid from it (analysis/reproduce.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "soilsweep/analysis/json.hpp"
#include "soilsweep/analysis/reproduce.hpp"

namespace soilsweep::analysis::reproduce {
namespace {

namespace fs = std::filesystem;
namespace paper = fitting::paper;

// A field of `o` of the JSON kind `want` ("number", "string", "boolean", "array", "integer"), or the
// one-line error naming the file and the field.
struct Reader {
  std::string path;
  std::string bad;  // the first error

  const Json* field(const Json& o, const std::string& where, const char* key, const char* want) {
    if (!bad.empty()) return nullptr;
    const auto it = o.find(key);
    const std::string name = where.empty() ? key : where + "." + key;
    if (it == o.end()) {
      bad = path + ": field '" + name + "' is missing (expected " + want + "; write it with bench/paper_job --json)";
      return nullptr;
    }
    const std::string w = want;
    const bool ok = w == "number" ? it->is_number() : w == "integer" ? it->is_number_integer()
                  : w == "string" ? it->is_string() : w == "boolean" ? it->is_boolean() : it->is_array();
    if (!ok) {
      bad = path + ": field '" + name + "' is " + std::string(it->type_name()) + ", expected " + want;
      return nullptr;
    }
    return &*it;
  }
  double number(const Json& o, const std::string& where, const char* key, bool positive = false) {
    const Json* v = field(o, where, key, "number");
    if (!v) return 0;
    const double x = v->get<double>();
    if (!std::isfinite(x) || x < 0 || (positive && x == 0)) {
      bad = path + ": field '" + (where.empty() ? key : where + "." + key) + "' is " + v->dump() + ", expected a " +
            (positive ? "positive" : "non-negative") + " number of seconds or a count";
      return 0;
    }
    return x;
  }
  std::string text(const Json& o, const std::string& where, const char* key) {
    const Json* v = field(o, where, key, "string");
    return v ? v->get<std::string>() : "";
  }
  bool flag(const Json& o, const std::string& where, const char* key) {
    const Json* v = field(o, where, key, "boolean");
    return v && v->get<bool>();
  }
};

}  // namespace

Result<PaperJob> load_paper_job(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"--paper-job " + path + ": cannot read the file (expected bench/paper_job --json output)"};
  std::stringstream ss;
  ss << in.rdbuf();
  Json doc;
  try {
    doc = Json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    return Error{"--paper-job " + path + ": not JSON (byte " + std::to_string(e.byte) + "): expected bench/paper_job --json output"};
  }
  if (!doc.is_object()) return Error{"--paper-job " + path + ": expected a JSON object (bench/paper_job --json output)"};
  Reader r{"--paper-job " + path, ""};
  PaperJob j;
  j.path = path;
  j.preset = r.text(doc, "", "preset");
  j.engine = r.text(doc, "", "engine");
  j.measured_at = r.text(doc, "", "measured_at");
  j.threads = static_cast<int>(r.number(doc, "", "threads", true));
  j.cores = static_cast<int>(r.number(doc, "", "cores", true));
  j.complete = r.flag(doc, "", "complete");
  j.library_bed_s = r.number(doc, "", "library_bed_s", true);
  j.precompression_s = r.number(doc, "", "precompression_s");
  j.job_s = r.number(doc, "", "job_s", true);
  if (const Json* plates = r.field(doc, "", "plates", "array")) {
    for (std::size_t k = 0; k < plates->size(); ++k) {
      const std::string w = "plates[" + std::to_string(k) + "]";
      const Json& p = (*plates)[k];
      PaperJob::Plate q;
      q.diameter_m = r.number(p, w, "diameter_m", true);
      q.penetration_s = r.number(p, w, "penetration_s", true);
      q.sphere_steps = r.number(p, w, "sphere_steps", true);
      q.rate = r.number(p, w, "sphere_steps_per_s", true);
      q.spheres = static_cast<std::int64_t>(r.number(p, w, "spheres", true));
      q.k_kn = r.number(p, w, "k_kn");
      q.n = r.number(p, w, "n");
      q.reused_bed = r.text(p, w, "reused_bed");
      j.plates.push_back(q);
    }
  }
  if (const Json* stages = r.field(doc, "", "stages", "array")) {
    for (std::size_t k = 0; k < stages->size(); ++k) {
      const std::string w = "stages[" + std::to_string(k) + "]";
      const Json& p = (*stages)[k];
      PaperJob::Stage st;
      st.plate_m = r.number(p, w, "plate_m", true);
      st.name = r.text(p, w, "name");
      st.sim_s = r.number(p, w, "sim_s");
      st.steps = static_cast<std::int64_t>(r.number(p, w, "steps"));
      st.wall_s = r.number(p, w, "wall_s");
      st.rest_stage = r.flag(p, w, "rest_stage");
      st.at_rest = r.flag(p, w, "at_rest");
      j.stages.push_back(st);
    }
  }
  if (!r.bad.empty()) return Error{r.bad};
  if (j.plates.empty()) return Error{"--paper-job " + path + ": field 'plates' is empty (expected one plate at least)"};
  return j;
}

std::string render_paper_job(const Inputs& in) {
  if (!in.paper_job) return "";
  const PaperJob& j = *in.paper_job;
  std::string md = "### Measured: one paper-fidelity job (`bench/paper_job`)\n\n";
  md += f("`bench/paper_job --preset %s --threads %d --json %s` (bench/README.md \"paper-job\"; engine %s, measured %s, "
          "%d threads on a %d-core machine): one grid point run the way a worker runs the sweep's jobs, the settled bed "
          "made for the bed library, pre-compressed once, and every plate started from that pre-compressed bed.%s%s\n\n",
          j.preset.c_str(), j.threads, fs::path(j.path).filename().string().c_str(), j.engine.c_str(),
          j.measured_at.c_str(), j.threads, j.cores,
          j.preset != in.paper_preset_name ? (" Its preset is `" + j.preset + "`, not `" + in.paper_preset_name +
                                               "`: the numerical speed-ups it states in its header, each validated there.")
                                                 .c_str()
                                           : "",
          j.complete ? "" : " **The run was stopped before its last plate**: only the plates below were measured.");
  md += "| stage | plate | simulated | steps | wall | at rest |\n|---|---|---|---|---|---|\n";
  // A later plate's run lists the stages of the bed it reused at their original cost: shown once.
  double shown_plate = -1;
  bool first = true;
  for (const auto& st : j.stages) {
    if (st.plate_m != shown_plate && shown_plate >= 0) first = false;
    shown_plate = st.plate_m;
    if (!first && st.name != "penetrate") continue;
    md += f("| %s | %.3g m | %.3g s | %lld | %s | %s |\n", st.name.c_str(), st.plate_m, st.sim_s,
            static_cast<long long>(st.steps), hours(st.wall_s).c_str(),
            st.rest_stage ? (st.at_rest ? "yes" : "**no** (time limit)") : "-");
  }
  md += "\n| plate | spheres | plate stage: sphere-steps | sphere-steps/s | k | n |\n|---|---|---|---|---|---|\n";
  double pen = 0;
  for (const auto& p : j.plates) {
    std::int64_t steps = 0;  // the plate's own penetration stage (the last of its run)
    for (const auto& st : j.stages)
      if (st.plate_m == p.diameter_m && st.name == "penetrate") steps = st.steps;
    const double ss = static_cast<double>(steps) * static_cast<double>(p.spheres);
    const double rate = p.penetration_s > 0 ? ss / p.penetration_s : 0;
    md += f("| %.3g m | %lld | %.3g | %.3g (%.3g per thread) | %.5g kN/m^(n+2) | %.3f |\n", p.diameter_m,
            static_cast<long long>(p.spheres), ss, rate, rate / j.threads, p.k_kn, p.n);
    pen += p.penetration_s;
  }
  const double job = j.precompression_s + pen;
  md += f("\nOne job (pre-compression + %zu penetration%s, the settled bed from the library): **%s** wall on %d threads "
          "(issue goal: 20 min on 2 cores); the settled bed itself: %s, once per static friction x pull-off force.\n\n",
          j.plates.size(), j.plates.size() == 1 ? "" : "s", hours(job).c_str(), j.threads,
          hours(j.library_bed_s).c_str());
  // The grid at these costs: one library bed per friction x pull-off, one pre-compression per
  // non-zero level of each, one penetration per plate diameter of each pre-compressed bed.
  const int beds = paper::kFrictionLevels * paper::kPullOffLevels;
  const int precompressed = beds * paper::kPrecompressionLevels;
  const int compressions = beds * (paper::kPrecompressionLevels - 1);
  const double per_plate = pen / static_cast<double>(j.plates.size());
  const double plates_s = per_plate * paper::kPlateLevels;
  const double total_s = beds * j.library_bed_s + compressions * j.precompression_s + precompressed * plates_s;
  const double core_h = total_s * j.threads / 3600.0;
  md += f("Projected onto the paper's grid (%d soils): %d settled beds, %d pre-compressions (the %d non-zero levels of "
          "each bed, each counted at the measured %s: deeper levels take longer, shallower ones less) and %d "
          "penetrations at the measured mean of %s per plate: **%.3g core-hours** at %d threads per job.\n\n",
          paper::kSoils, beds, compressions, paper::kPrecompressionLevels - 1, hours(j.precompression_s).c_str(),
          paper::kSoils, hours(per_plate).c_str(), core_h, j.threads);
  md += "| nodes x cores | jobs at once | wall time (beds first, then the jobs, in waves) |\n|---|---|---|\n";
  for (int nodes : {1, 3, 9}) {
    const int slots = std::max(1, nodes * kNodeCores / j.threads);
    const int bed_waves = (beds + slots - 1) / slots, job_waves = (precompressed + slots - 1) / slots;
    const double wall = bed_waves * j.library_bed_s + job_waves * (j.precompression_s + plates_s);
    md += f("| %d x %d | %d | %.3g h |\n", nodes, kNodeCores, slots, wall / 3600);
  }
  md += "\n";
  return md;
}

}  // namespace soilsweep::analysis::reproduce
