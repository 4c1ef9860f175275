// The fidelity study of `soilsweep reproduce --fidelity-db DB`: grid points of the reproduced sweep
// rerun with one coarsening of its preset put back to the paper's value (sweeps/fidelity/*.textproto,
// bench/study/run-fidelity-study.sh). Each variant is compared with the sweep `fidelity-reference`
// at the same grid point: k, n, porosity and the fitted pressure at one sinkage, and what the variant
// cost. The reference runs are also checked against the reproduced sweep's own results for the same
// job keys: they must be equal bit for bit (same spec, seed and thread count).
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>

#include "soilsweep/analysis/reproduce.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"

namespace soilsweep::analysis::reproduce {
namespace {

namespace fs = std::filesystem;
constexpr const char* kPrefix = "fidelity-";
constexpr const char* kReference = "reference";

// Leaf fields of a stored spec (text format) by dotted path ("bevameter.speed_m_s" -> "0.025");
// elements of repeated fields get "[i]". Unparseable text gives one entry "(spec)".
void leaves(const google::protobuf::Message& m, const std::string& prefix, std::map<std::string, std::string>& out) {
  const auto* refl = m.GetReflection();
  std::vector<const google::protobuf::FieldDescriptor*> fields;
  refl->ListFields(m, &fields);
  for (const auto* fd : fields) {
    const std::string path = prefix + fd->name();
    const int count = fd->is_repeated() ? refl->FieldSize(m, fd) : 1;
    for (int i = 0; i < count; ++i) {
      std::string at = path;
      if (fd->is_repeated()) at.append("[").append(std::to_string(i)).append("]");
      if (fd->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
        leaves(fd->is_repeated() ? refl->GetRepeatedMessage(m, fd, i) : refl->GetMessage(m, fd), at + ".", out);
      } else {
        std::string v;
        google::protobuf::TextFormat::PrintFieldValueToString(m, fd, fd->is_repeated() ? i : -1, &v);
        out[at] = v;
      }
    }
  }
}

std::map<std::string, std::string> leaf_fields(const std::string& text) {
  std::map<std::string, std::string> out;
  v1::SimSpec spec;
  if (!google::protobuf::TextFormat::ParseFromString(text, &spec)) out["(spec)"] = text;
  else leaves(spec, "", out);
  return out;
}

bool eq(double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y)); }
// Same soil (friction, pull-off force, pre-compression); same_point also on the same plate.
bool same_soil(const FidelityPoint& a, const FidelityPoint& b) {
  return eq(a.friction, b.friction) && eq(a.pull_off, b.pull_off) && eq(a.precompression, b.precompression);
}
bool same_point(const FidelityPoint& a, const FidelityPoint& b) { return same_soil(a, b) && eq(a.diameter, b.diameter); }

// "bevameter.speed_m_s 0.025 (reference 0.1)" for every leaf the variant changes, but not the
// fields every sweep job has of its own (name).
std::string changes(const FidelityPoint& v, const FidelityPoint& ref) {
  std::string out;
  std::set<std::string> keys;
  for (const auto& [k, _] : v.fields) keys.insert(k);
  for (const auto& [k, _] : ref.fields) keys.insert(k);
  for (const auto& k : keys) {
    if (k == "name") continue;
    const auto a = v.fields.find(k), b = ref.fields.find(k);
    const std::string va = a == v.fields.end() ? "(unset)" : a->second;
    const std::string vb = b == ref.fields.end() ? "(unset)" : b->second;
    if (va != vb) out += (out.empty() ? "" : "; ") + ("`" + k + "` " + va + " (reference " + vb + ")");
  }
  return out.empty() ? "nothing" : out;
}

std::string pct(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b != 0 ? f("%+.1f %%", 100.0 * (a / b - 1.0)) : std::string("n/a");
}

// The largest changes of one variant against the reference over the grid points both have.
struct Worst {
  double dp = 0, dk = 0, dn = 0, dphi = 0, cost = 0;
  int n = 0, failed = 0;
};
Worst summarize(const FidelityStudy& st, const std::string& variant) {
  Worst w;
  for (const auto& r : st.points) {
    if (r.variant != kReference) continue;
    for (const auto& p : st.points) {
      if (p.variant != variant || !same_point(p, r)) continue;
      if (!p.fit_ok || !r.fit_ok) {
        ++w.failed;
        continue;
      }
      ++w.n;
      w.dp = std::max(w.dp, std::abs(p.p_ref_pa / r.p_ref_pa - 1.0));
      w.dk = std::max(w.dk, std::abs(p.k_si / r.k_si - 1.0));
      w.dn = std::max(w.dn, std::abs(p.n - r.n));
      w.dphi = std::max(w.dphi, std::abs(p.porosity - r.porosity));
      if (r.sphere_steps > 0) w.cost += p.sphere_steps / r.sphere_steps;
    }
  }
  return w;
}

}  // namespace

Result<FidelityStudy> load_fidelity_study(const std::string& db_path) {
  FidelityStudy st;
  st.db_path = db_path;
  if (!fs::exists(db_path))
    return Error{"--fidelity-db " + db_path + ": no such file (bench/study/run-fidelity-study.sh writes it)"};
  try {
    auto d = db::Database::open(db_path, {db::OpenMode::ReadOnly});
    db::ReadTransaction snapshot(d);
    bool any = false;
    for (const auto& sw : db::sweep_counts(d)) {
      if (sw.name.rfind(kPrefix, 0) != 0) continue;
      any = true;
      db::ResultFilter flt;
      flt.sweep = sw.name;
      LoadOptions lo;
      lo.fitted_only = false;
      lo.with_result = true;
      lo.with_curve = false;
      const auto runs = load_runs(d, flt, lo);
      for (const auto& j : db::jobs_of_sweep(d, sw.name)) {
        FidelityPoint p;
        p.variant = sw.name.substr(std::string(kPrefix).size());
        p.job_key = j.job_key;
        p.friction = j.static_friction;
        p.pull_off = j.pull_off_force_n;
        p.precompression = j.precompression_m;
        p.diameter = j.diameter_m;
        p.fields = leaf_fields(j.spec_text);
        p.failure = j.last_error;
        const auto run = std::find_if(runs.begin(), runs.end(), [&](const StoredRun& v) { return v.row.job_id == j.id; });
        if (run != runs.end()) {
          const db::ResultView* r = &run->row;
          p.done = true;
          p.fit_ok = r->fit_ok;
          if (!r->fit_ok) p.failure = "fit: " + r->fit_message;
          p.k_si = r->k_si, p.k_lo_si = r->k_lo_si, p.k_hi_si = r->k_hi_si, p.n = r->n;
          p.porosity = r->porosity, p.r2 = r->r2, p.wall_s = r->wall_s, p.spheres = r->spheres;
          if (const auto& res = run->result) {
            p.sphere_steps = res->sphere_steps() > 0 ? static_cast<double>(res->sphere_steps() + res->sphere_steps_reused())
                                                     : static_cast<double>(r->spheres) * static_cast<double>(r->steps);
          }
          if (p.fit_ok) p.p_ref_pa = p.k_si * std::pow(st.z_ref_m, p.n);
        }
        st.points.push_back(std::move(p));
      }
    }
    if (!any) return Error{"--fidelity-db " + db_path + ": no sweep named fidelity-* (sweeps/fidelity/)"};
  } catch (const db::Error& e) {
    return Error{"--fidelity-db " + db_path + ": " + e.what()};
  }
  return st;
}

std::string render_fidelity_study(const Inputs& in) {
  const FidelityStudy& st = in.study;
  if (st.points.empty()) return {};
  std::vector<const FidelityPoint*> refs;
  std::vector<std::string> variants;
  for (const auto& p : st.points) {
    if (p.variant == kReference) refs.push_back(&p);
    else if (std::find(variants.begin(), variants.end(), p.variant) == variants.end()) variants.push_back(p.variant);
  }
  std::string md = "## 8. Coarse against higher fidelity\n\n";
  md += "Grid points of this sweep rerun with one coarsening of its preset put back to the paper's value at a time "
        "(`" + fs::path(st.db_path).filename().string() + "`, sweeps `fidelity-*`: sweeps/fidelity/, run by "
        "bench/study/run-fidelity-study.sh). A full `paper` run costs hours per job on this machine (section 7), so "
        "the coarsenings are undone one by one; each row says what it changes, read from the stored specs. p(z) is "
        "the fitted law at z = " + f("%g", st.z_ref_m) + " m (k and n trade off against each other; the pressure "
        "they predict does not). Sphere-steps are those of the run from scratch (bed reuse counted in); wall is the "
        "job's own wall time, which includes waiting for a core where the study shared the machine.\n\n";
  if (refs.empty()) return md + "*No `fidelity-reference` sweep: nothing to compare with.*\n\n";
  // The reference runs against this sweep's own results with the same job key.
  int same = 0, compared = 0;
  std::string diffs;
  for (const auto* r : refs) {
    const auto j = std::find_if(in.jobs.begin(), in.jobs.end(), [&](const Job& x) { return x.job_key == r->job_key; });
    if (j == in.jobs.end() || !r->fit_ok) continue;
    ++compared;
    if (j->soil.k_si == r->k_si && j->soil.n == r->n && j->soil.porosity == r->porosity) ++same;
    else diffs += f(" job %s: k %.17g vs %.17g, n %.17g vs %.17g;", r->job_key.substr(0, 12).c_str(), j->soil.k_si, r->k_si,
                    j->soil.n, r->n);
  }
  md += compared == 0 ? std::string("The reference runs have no counterpart in this sweep (other job keys).\n\n")
                      : f("The %d reference runs have the job keys of this sweep's own runs: %d of %d equal them bit for "
                          "bit in k, n and porosity (runs made independently, in another database, from other "
                          "beds' checkpoints or from scratch).",
                          compared, same, compared) + diffs + "\n\n";
  md += "| grid point | variant | changes | k, kN/m^(n+2) [95 %] | n | porosity | p(z), kPa | p(z) vs reference | "
        "k vs ref. | n - n_ref | spheres | sphere-steps | wall |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto* r : refs) {
    const std::string at = f("SF %g, POF %g N, PC %g m, D %g m", r->friction, r->pull_off, r->precompression, r->diameter);
    auto row = [&](const FidelityPoint& p, const std::string& what) {
      if (!p.fit_ok) {
        const std::string why = p.done ? p.failure : p.failure.empty() ? std::string("not run") : "failed: " + p.failure;
        md += "| " + at + " | " + p.variant + " | " + what + " | " + why + " | | | | | | | | | |\n";
        return;
      }
      md += "| " + at + " | " + p.variant + " | " + what + " | " +
            f("%.4g [%.4g, %.4g]", p.k_si / 1e3, p.k_lo_si / 1e3, p.k_hi_si / 1e3) + " | " + f("%.3f", p.n) + " | " +
            f("%.4f", p.porosity) + " | " + f("%.4g", p.p_ref_pa / 1e3) + " | " +
            (&p == r ? std::string("") : pct(p.p_ref_pa, r->p_ref_pa)) + " | " + (&p == r ? std::string("") : pct(p.k_si, r->k_si)) +
            " | " + (&p == r || !r->fit_ok ? std::string("") : f("%+.3f", p.n - r->n)) + " | " +
            f("%lld", static_cast<long long>(p.spheres)) + " | " + f("%.3g", p.sphere_steps) + " | " + hours(p.wall_s) + " |\n";
    };
    row(*r, "nothing");
    for (const auto& v : variants)
      for (const auto& p : st.points)
        if (p.variant == v && same_point(p, *r)) row(p, changes(p, *r));
  }
  md += "\n| variant | points | largest change of p(z) | of k | of n | of porosity | cost vs reference |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const auto& v : variants) {
    const Worst w = summarize(st, v);
    md += "| " + v + " | " + f("%d", w.n) + (w.failed ? f(" (+%d without a fit)", w.failed) : std::string()) + " | ";
    if (w.n == 0) md += "n/a | n/a | n/a | n/a | n/a |\n";
    else md += f("%.1f %%", 100 * w.dp) + " | " + f("%.1f %%", 100 * w.dk) + " | " + f("%.3f", w.dn) + " | " +
               f("%.4f", w.dphi) + " | " + f("%.2gx", w.cost / w.n) + " |\n";
  }
  md += "\nThe plate-size trend at these points (p(z) of the 0.2 m plate over the 0.4 m plate, same soil):\n\n"
        "| soil | variant | p(z) 0.2 m / 0.4 m |\n|---|---|---|\n";
  std::vector<std::string> all = {kReference};
  all.insert(all.end(), variants.begin(), variants.end());
  for (const auto* small : refs) {
    if (!eq(small->diameter, 0.2)) continue;
    for (const auto& v : all) {
      const FidelityPoint *a = nullptr, *b = nullptr;
      for (const auto& p : st.points) {
        if (p.variant != v || !same_soil(p, *small)) continue;
        if (eq(p.diameter, 0.2)) a = &p;
        if (eq(p.diameter, 0.4)) b = &p;
      }
      if (!a || !b || !a->fit_ok || !b->fit_ok) continue;
      md += f("| SF %g, POF %g N, PC %g m | %s | %.3f |\n", small->friction, small->pull_off, small->precompression,
              v.c_str(), a->p_ref_pa / b->p_ref_pa);
    }
  }
  return md + "\n";
}

std::string fidelity_evidence(const Inputs& in, const std::string& field) {
  const FidelityStudy& st = in.study;
  const FidelityPoint* ref = nullptr;
  for (const auto& p : st.points)
    if (p.variant == kReference) ref = &p;
  if (!ref) return {};
  std::vector<std::string> done;
  std::string out;
  for (const auto& p : st.points) {
    if (p.variant == kReference || std::find(done.begin(), done.end(), p.variant) != done.end()) continue;
    const auto a = p.fields.find(field), b = ref->fields.find(field);
    const std::string va = a == p.fields.end() ? "" : a->second, vb = b == ref->fields.end() ? "" : b->second;
    if (va == vb) continue;
    done.push_back(p.variant);
    const Worst w = summarize(st, p.variant);
    out += out.empty() ? " **Measured** (section 8): " : "; ";
    out += "`" + field + "` " + va + " instead of " + vb + " (variant " + p.variant + ") ";
    if (w.n == 0) out += f("gave no fit (%d run(s) failed)", w.failed);
    else out += f("changes p(%g m) by at most %.1f %%, k %.1f %%, n %.3f over %d point(s)", st.z_ref_m, 100 * w.dp,
                  100 * w.dk, w.dn, w.n);
  }
  return out.empty() ? out : out + ".";
}

}  // namespace soilsweep::analysis::reproduce
