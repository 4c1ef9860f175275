// Calibration against the full grid (docs/calibration.md "Benchmark: calibration against the full
// grid"; bench/README.md "calibrate-replay"):
//   calibrate_replay [--db DB] [--sweep FILE] [--cdt CSV] [--slots N] [--budgets 10%,unlimited]
//                    [--grid-targets N] [--noise SD] [--noise-seed S] [--only TEXT] [--max-targets N]
//                    [--tolerance T] [--initial N] [--dump] [--no-roughness]
//
// The stored paper-coarse grid (data/paper-coarse.db, engine 1.1) plays the simulator: the search of
// analysis/calibrate.hpp runs unchanged, through a BatchRuns whose run() answers every job with the
// stored run of the same axis values (friction, pull-off, pre-compression, plate; the stored job keys
// are of engine 1.1 and are not used) and whose stored() holds nothing, so every soil it evaluates
// counts as a simulation. For each target the full grid's answer is every lattice soil evaluated with
// the same misfit (calibrate::plate_misfit of the replicate-mean curve, RMS over the target's plates);
// calibrate() then gets 10 % of the grid's runs (and, for the second table, no budget: where it stops
// by itself). Nothing here runs the DEM; `soilsweep calibrate` always does.
#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/fitting/surrogate.hpp"
#include "soilsweep/scheduler/expand.hpp"
#include "soilsweep/spec/spec.hpp"

using namespace soilsweep;
namespace cal = soilsweep::analysis::calibrate;

namespace {

constexpr double kMatch = 1e-9;  // axis values equal within this
bool g_dump = false;             // --dump: the search's steps and the library surrogate's hyperparameters

bool same(double a, double b) { return std::abs(a - b) <= kMatch; }

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The stored grid as the simulator of the search.
class ReplayRuns final : public cal::BatchRuns {
 public:
  ReplayRuns(const std::vector<analysis::StoredRun>& runs, int slots, std::string engine)
      : runs_(runs), slots_(slots), engine_(std::move(engine)) {}
  std::string engine_version() const override { return engine_; }
  int free_slots() override { return slots_; }
  // Nothing is free in the benchmark: no catalogue.
  analysis::Result<std::vector<cal::JobOutcome>> stored(const std::vector<analysis::RunRequest>& jobs) override {
    return std::vector<cal::JobOutcome>(jobs.size());
  }
  analysis::Result<std::vector<std::vector<cal::JobOutcome>>> run(const std::vector<cal::PointRequest>& pts,
                                                                  const std::function<void(int, int)>& waiting) override {
    std::vector<std::vector<cal::JobOutcome>> out;
    int total = 0, done = 0;
    for (const auto& p : pts) total += static_cast<int>(p.jobs.size());
    for (const auto& p : pts) {
      out.emplace_back();
      for (const auto& j : p.jobs) {
        out.back().push_back(answer(j.spec));
        ++ran;
        if (out.back().back().state != cal::JobOutcome::State::Done) ++failed;
        if (waiting) waiting(++done, total);
      }
    }
    return out;
  }

  // The stored run of these axis values (nullptr: not in the stored grid).
  const analysis::StoredRun* find(const v1::SimSpec& s) const {
    for (const auto& r : runs_)
      if (same(r.row.static_friction, s.material().static_friction()) &&
          same(r.row.pull_off_force_n, s.material().eepa().pull_off_force_n()) &&
          same(r.row.precompression_m, s.bed().precompression_m()) && same(r.row.diameter_m, s.bevameter().diameter_m()))
        return &r;
    return nullptr;
  }
  cal::JobOutcome answer(const v1::SimSpec& s) const {
    cal::JobOutcome o;
    const analysis::StoredRun* r = find(s);
    if (!r) {
      o.state = cal::JobOutcome::State::Failed;
      o.error = "not in the stored grid";
      return o;
    }
    o.state = cal::JobOutcome::State::Done;
    if (r->result) o.result = *r->result;
    o.result.clear_trace();
    for (const auto& t : r->trace) *o.result.add_trace() = t;
    if (!(o.result.fit().k_si() > 0)) {  // the fit as the results table holds it
      o.result.mutable_fit()->set_k_si(r->row.k_si);
      o.result.mutable_fit()->set_n(r->row.n);
    }
    return o;
  }

  int ran = 0, failed = 0;  // jobs submitted (all count as simulations) and those of them that failed

 private:
  const std::vector<analysis::StoredRun>& runs_;
  int slots_;
  std::string engine_;
};

// Mixed-radix index of a point, last axis fastest (as the library's lattice).
std::size_t flat(const cal::Space& s, const cal::Point& p) {
  std::size_t i = 0;
  for (size_t a = 0; a < s.axes.size(); ++a) i = i * s.axes[a].values.size() + static_cast<size_t>(p[a]);
  return i;
}
cal::Point unflat(const cal::Space& s, std::size_t i) {
  cal::Point p(s.axes.size());
  for (size_t a = s.axes.size(); a-- > 0;) {
    const size_t n = s.axes[a].values.size();
    p[a] = static_cast<int>(i % n);
    i /= n;
  }
  return p;
}
double unit_distance(const cal::Space& s, const cal::Point& a, const cal::Point& b) {
  double ss = 0;
  for (size_t k = 0; k < s.axes.size(); ++k) {
    const double d = s.axes[k].unit(static_cast<size_t>(a[k])) - s.axes[k].unit(static_cast<size_t>(b[k]));
    ss += d * d;
  }
  return std::sqrt(ss);
}
std::string soil_text(const cal::Space& s, const cal::Point& p) {
  std::string t;
  for (size_t a = 0; a < s.axes.size(); ++a) t += (a ? "/" : "") + s.axes[a].texts[static_cast<size_t>(p[a])];
  return t;
}

// Every lattice soil evaluated on the target's plates, the misfit of calibrate.cpp's record():
// the replicate mean of the soil's curves (here one seed: the curve as recorded), plate_misfit per
// plate, RMS over the plates; NaN when a plate is not stored or shares no depth with the target.
struct Grid {
  std::vector<double> misfit;  // by flat index
  int runs = 0;                // stored runs the grid needs (soils x plates present)
  int best = -1;
  double best_misfit = NAN;
};
Grid evaluate_grid(const cal::Space& s, const cal::Target& t, const ReplayRuns& replay) {
  Grid g;
  const std::size_t N = s.lattice_size();
  g.misfit.assign(N, NAN);
  for (std::size_t q = 0; q < N; ++q) {
    const cal::PointRequest pr = cal::point_request(s, t, unflat(s, q), replay.engine_version());
    const size_t per_plate = pr.jobs.size() / t.plates.size();
    double ss = 0;
    bool ok = true;
    for (size_t pl = 0; pl < t.plates.size(); ++pl) {
      std::vector<std::vector<double>> zs, ps;
      for (size_t r = 0; r < per_plate; ++r) {
        const analysis::StoredRun* run = replay.find(pr.jobs[pl * per_plate + r].spec);
        if (!run) {
          ok = false;
          continue;
        }
        ++g.runs;
        zs.push_back(analysis::sinkages(run->trace));
        ps.push_back(analysis::pressures(run->trace));
      }
      if (!ok || zs.size() != per_plate) {
        ok = false;
        continue;
      }
      std::vector<double> z, p;
      analysis::replicate_mean(zs, ps, z, p);
      const double m = cal::plate_misfit(t.plates[pl], z, p);
      ss += m * m;
    }
    const double m = std::sqrt(ss / static_cast<double>(t.plates.size()));
    if (ok && std::isfinite(m)) {
      g.misfit[q] = m;
      if (g.best < 0 || m < g.best_misfit) {
        g.best = static_cast<int>(q);
        g.best_misfit = m;
      }
    }
  }
  return g;
}

// ---- diagnosis: the search's surrogate at the grid's best soil -----------------------------------
// The library's own surrogate (calibrate::Surrogate), fitted to the evaluations of a finished search
// with its options: what the search believed, when it stopped, about the soil it did not find.
// The true features of a soil (one seed per plate here); empty if a plate is missing.
std::vector<double> soil_features(const cal::Space& s, const cal::Target& t, const cal::Surrogate& sur,
                                  const ReplayRuns& replay, const cal::Point& p) {
  const cal::PointRequest pr = cal::point_request(s, t, p, replay.engine_version());
  std::vector<std::vector<double>> zs, ps;
  std::vector<double> ks, ns;
  for (size_t pl = 0; pl < t.plates.size(); ++pl) {
    const cal::JobOutcome o = replay.answer(pr.jobs[pl].spec);
    if (o.state != cal::JobOutcome::State::Done) return {};
    zs.emplace_back();
    ps.emplace_back();
    analysis::replicate_mean({analysis::sinkages({o.result.trace().begin(), o.result.trace().end()})},
                             {analysis::pressures({o.result.trace().begin(), o.result.trace().end()})}, zs.back(),
                             ps.back());
    ks.push_back(std::max(o.result.fit().k_si(), 1e-300));
    ns.push_back(o.result.fit().n());
  }
  return sur.features(zs, ps, ks, ns);
}
struct SurrogateAt {
  bool ok = false;
  double mean = NAN, lower = NAN, ei = NAN, z_rms = NAN;  // at the soil: plug-in misfit, its -2 sd bound, EI, |true - mean|/sd
  double incumbent = NAN, max_ei = NAN;                   // the search's incumbent; the largest EI of any unevaluated soil
  bool in_region = false;                                 // lower <= the report's region threshold
};
SurrogateAt surrogate_at(const cal::Space& s, const cal::Target& t, const cal::Options& opt, const ReplayRuns& replay,
                         const cal::Report& r, const cal::Point& at) {
  SurrogateAt out;
  cal::Surrogate sur(s, t, opt);
  if (!sur.fit(r.evaluations)) return out;
  const size_t nf = sur.target_features().size();
  if (g_dump)
    for (size_t f = 0; f < sur.gps().size(); ++f) {
      std::fprintf(stderr, "  feature %2zu: length", f);
      for (double l : sur.gps()[f].hyper().length) std::fprintf(stderr, " %.3g", l);
      std::fprintf(stderr, "  signal var %.3g  linear var %.3g  noise sd %.3g\n", sur.gps()[f].hyper().signal_var,
                   sur.gps()[f].hyper().linear_var, sur.gps()[f].noise_sd());
    }
  out.incumbent = sur.incumbent();
  const cal::Surrogate::Prediction b = sur.predict(at, out.incumbent);
  const std::vector<double> truth = soil_features(s, t, sur, replay, at);
  out.ok = truth.size() == nf;
  out.mean = b.mean;
  out.lower = b.lower;
  out.ei = b.ei;
  out.in_region = b.lower <= r.region_threshold;
  if (out.ok) {
    double zz = 0;
    for (size_t f = 0; f < nf; ++f) zz += std::pow((truth[f] - b.feature_mean[f]) / std::max(b.feature_sd[f], 1e-12), 2);
    out.z_rms = std::sqrt(zz / static_cast<double>(nf));
  }
  out.max_ei = 0;
  for (std::size_t q = 0; q < s.lattice_size(); ++q) {
    const cal::Point p = unflat(s, q);
    if (std::any_of(r.evaluations.begin(), r.evaluations.end(), [&](const auto& e) { return e.point == p; })) continue;
    out.max_ei = std::max(out.max_ei, sur.predict(p, out.incumbent).ei);
  }
  return out;
}

// ---- diagnosis: how rough the grid is -------------------------------------------------------------
// ln p at a depth on one plate over every soil stored on it, against a GP of the three axes fitted
// to all of them: the fitted observation noise and the leave-one-out residuals (hyperparameters
// kept) measure what a smooth model of the axes cannot explain (one seed per soil: packing scatter,
// plus any outlier runs).
struct Roughness {
  double plate = 0, depth = 0, noise_sd = 0, loo_rms = 0, loo_median = 0;
  int soils = 0;
};
Roughness roughness(const cal::Space& s, const ReplayRuns& replay, double plate, const std::string& plate_text, double depth) {
  Roughness out{plate, depth, 0, 0, 0, 0};
  cal::Target one;
  one.plates.push_back({plate, plate_text, 1, 1, {}, {}, 0});
  std::vector<Eigen::VectorXd> xs;
  std::vector<double> ys;
  for (std::size_t q = 0; q < s.lattice_size(); ++q) {
    const cal::Point p = unflat(s, q);
    const cal::PointRequest pr = cal::point_request(s, one, p, replay.engine_version());
    const analysis::StoredRun* r = replay.find(pr.jobs[0].spec);
    if (!r) continue;
    const double lp = analysis::make_curve(analysis::sinkages(r->trace), analysis::pressures(r->trace)).ln_p(depth);
    if (!std::isfinite(lp)) continue;
    Eigen::VectorXd x(static_cast<Eigen::Index>(s.axes.size()));
    for (size_t a = 0; a < s.axes.size(); ++a) x[static_cast<Eigen::Index>(a)] = s.axes[a].unit(static_cast<size_t>(p[a]));
    xs.push_back(x);
    ys.push_back(lp);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(xs.size());
  out.soils = static_cast<int>(n);
  if (n < 5) return out;
  Eigen::MatrixXd X(n, static_cast<Eigen::Index>(s.axes.size()));
  for (Eigen::Index i = 0; i < n; ++i) X.row(i) = xs[static_cast<size_t>(i)].transpose();
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(ys.data(), n);
  fitting::GpOptions go;
  go.noise_var_min = 1e-6;
  const fitting::GaussianProcess gp = fitting::GaussianProcess::fit(X, y, go);
  out.noise_sd = gp.noise_sd();
  std::vector<double> res;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::MatrixXd Xi(n - 1, X.cols());
    Eigen::VectorXd yi(n - 1);
    for (Eigen::Index j = 0, k = 0; j < n; ++j)
      if (j != i) {
        Xi.row(k) = X.row(j);
        yi[k++] = y[j];
      }
    res.push_back(std::abs(y[i] - gp.condition(Xi, yi).predict(X.row(i).transpose()).mean));
  }
  double ss = 0;
  for (double r : res) ss += r * r;
  out.loo_rms = std::sqrt(ss / static_cast<double>(res.size()));
  std::sort(res.begin(), res.end());
  out.loo_median = res[res.size() / 2];
  return out;
}

// paper-cdt.csv: the first six comma-separated fields of each data row (the notes column is last).
struct CdtRow {
  std::string kind, name;
  double n = NAN, kc = NAN, kphi = NAN, k = NAN;
};
double field_num(const std::string& s) { return s.empty() ? NAN : std::strtod(s.c_str(), nullptr); }
std::vector<CdtRow> read_cdt(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<CdtRow> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (f.size() < 6 && std::getline(ss, x, ',')) f.push_back(x);
    f.resize(6);
    rows.push_back({f[0], f[1], field_num(f[2]), field_num(f[3]), field_num(f[4]), field_num(f[5])});
  }
  return rows;
}

struct NamedTarget {
  std::string name;
  cal::Target target;
  long self = -1;  // a stored grid soil's own curves (no noise): the flat index whose misfit must be 0
};

struct Outcome {
  std::string target;
  int plates = 0, grid_runs = 0, budget = 0;
  double grid_best = NAN, cal_best = NAN;
  int cal_runs = 0, cal_failed = 0, soils = 0;
  bool reached = false, within_budget = true;
  double distance = NAN;
  int rank = 0;
  std::string stop, grid_soil, cal_soil;
  bool grid_best_in_region = false;
  std::size_t region_points = 0;
  double noise_sd = 0, wall_s = 0, cal_s = 0;  // wall_s: the whole row; cal_s: calibrate() alone
  int near_best = 0;  // grid soils within the surrogate's noise sd of the grid's best
  int grid_soils = 0;  // soils the grid could evaluate (every target plate stored)
  int consistency_errors = 0;
  SurrogateAt at_grid_best;  // the search's surrogate, when it stopped, at the grid's best soil
  int second_gap_rank = 0;
  double runner_up = NAN;    // the grid's second-best misfit
};

std::string machine_text() {
  std::string model;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return (model.empty() ? std::string("unknown CPU") : model) + ", " + std::to_string(std::thread::hardware_concurrency()) +
         " cores (hardware threads)";
}

// A path as shown: relative to the source tree when it is inside it.
std::string shown(const std::string& path) {
  const std::string root = std::filesystem::weakly_canonical(SOILSWEEP_SOURCE_DIR).string() + "/";
  const std::string p = std::filesystem::weakly_canonical(path).string();
  return p.rfind(root, 0) == 0 ? p.substr(root.size()) : path;
}

void usage() {
  std::fprintf(stderr,
               "usage: calibrate_replay [--db DB] [--sweep FILE] [--cdt CSV] [--slots N (4)]\n"
               "         [--budgets LIST (10%%,unlimited): each N%% of the grid's runs, N runs or unlimited]\n"
               "         [--grid-targets N (7)] [--noise SD (0.05; 0: no noisy copies)] [--noise-seed S (1)]\n"
               "         [--only TEXT] [--max-targets N]\n"
               "       diagnosis: [--tolerance T (library default)] [--initial N (library default)] [--dump] [--no-roughness]\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string db_path = std::string(SOILSWEEP_SOURCE_DIR) + "/data/paper-coarse.db";
  std::string sweep_path = std::string(SOILSWEEP_SOURCE_DIR) + "/sweeps/paper-coarse.textproto";
  std::string cdt_path = std::string(SOILSWEEP_SHARED_DIR) + "/data/paper-cdt.csv";
  std::string budgets_text = "10%,20%", only;
  int slots = 4, grid_targets = 7, max_targets = -1;
  double noise = 0.05, tolerance = -1;
  int initial = 0;
  bool dump = false, rough = true;
  std::uint64_t noise_seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--db") db_path = next();
    else if (a == "--sweep") sweep_path = next();
    else if (a == "--cdt") cdt_path = next();
    else if (a == "--slots") slots = std::max(1, std::atoi(next().c_str()));
    else if (a == "--budgets" || a == "--budget") budgets_text = next();
    else if (a == "--grid-targets") grid_targets = std::max(0, std::atoi(next().c_str()));
    else if (a == "--noise") noise = std::strtod(next().c_str(), nullptr);
    else if (a == "--noise-seed") noise_seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--only") only = next();
    else if (a == "--max-targets") max_targets = std::atoi(next().c_str());
    else if (a == "--tolerance") tolerance = std::strtod(next().c_str(), nullptr);
    else if (a == "--initial") initial = std::atoi(next().c_str());
    else if (a == "--dump") dump = g_dump = true;
    else if (a == "--no-roughness") rough = false;
    else {
      usage();
      return 2;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // The design space, the sweep resolved as `soilsweep calibrate` resolves it (cli load_submission).
    v1::SweepSpec sweep = spec::load_sweep_spec(sweep_path);
    const std::string dir = std::filesystem::path(sweep_path).parent_path().string();
    const v1::SimSpec base = scheduler::resolve_base(sweep, sweep_path, dir);
    sweep.clear_base_preset();
    *sweep.mutable_base() = base;
    auto space_r = cal::make_space(sweep, sweep_path);
    if (!space_r) throw std::runtime_error(space_r.error().message);
    const cal::Space space = *space_r;
    std::vector<double> plates;
    for (const auto& p : space.plates) plates.push_back(std::strtod(p.c_str(), nullptr));
    const double z_max = cal::penetration_depth_m(space.base);

    // The stored grid.
    db::OpenOptions oo;
    oo.mode = db::OpenMode::ReadOnly;
    db::Database d = db::Database::open(db_path, oo);
    analysis::LoadOptions lo;
    lo.with_curve = true;
    lo.with_result = true;
    const std::vector<analysis::StoredRun> stored = analysis::load_runs(d, {}, lo);
    std::string engine = stored.empty() ? "?" : stored.front().row.engine_version;
    ReplayRuns probe(stored, slots, engine + " (replay)");

    std::printf("calibration against the full grid (bench/calibrate_replay)\n\n");
    std::printf("space: %s (%s): %zu axes, %zu lattice soils, plates", space.sweep_name.c_str(), shown(sweep_path).c_str(),
                space.axes.size(), space.lattice_size());
    for (const auto& p : space.plates) std::printf(" %s", p.c_str());
    std::printf(" m; target depth 0..%.3g m\n", z_max);
    std::printf("simulator: %zu stored fitted runs of %s (%s), replayed; stored() holds nothing; %d free slots\n",
                stored.size(), shown(db_path).c_str(), engine.c_str(), slots);

    // Targets.
    std::vector<NamedTarget> targets;
    for (const auto& row : read_cdt(cdt_path)) {
      if (row.kind == "table2") {
        auto t = cal::target_from_bekker(row.kc * 1e3, row.kphi * 1e3, row.n, plates, z_max);
        if (!t) {
          std::printf("note: skipped Table 2 '%s' (kc %g, kphi %g kN, n %g): %s\n", row.name.c_str(), row.kc, row.kphi, row.n,
                      t.error().message.c_str());
          continue;
        }
        targets.push_back({"Table 2: " + row.name + " (Bekker)", *t, -1});
      } else if (row.kind == "figure14" && row.name.find("field") != std::string::npos) {
        auto t = cal::target_from_law(row.k * 1e3, row.n, 0.4, z_max);
        if (!t) throw std::runtime_error("figure 14 target: " + t.error().message);
        targets.push_back({"Figure 14: " + row.name + " (law, 0.4 m)", *t, -1});
      }
    }
    // Soils of the grid itself: those stored on every plate, spread evenly over the lattice order.
    std::vector<std::size_t> complete;
    for (std::size_t q = 0; q < space.lattice_size(); ++q) {
      cal::Target both;
      for (size_t i = 0; i < plates.size(); ++i) both.plates.push_back({plates[i], space.plates[i], 1, 1, {}, {}, 0});
      const cal::PointRequest pr = cal::point_request(space, both, unflat(space, q), probe.engine_version());
      if (std::all_of(pr.jobs.begin(), pr.jobs.end(), [&](const auto& j) { return probe.find(j.spec) != nullptr; }))
        complete.push_back(q);
    }
    std::printf("grid: %zu of %zu soils stored on every plate\n", complete.size(), space.lattice_size());
    if (rough) std::printf("grid roughness (ln p at a depth, GP of the 3 axes over every stored soil of the plate):\n");
    for (size_t i = 0; i < plates.size() && rough; ++i)
      for (double z : {0.02, 0.05, 0.1}) {
        const Roughness rg = roughness(space, probe, plates[i], space.plates[i], z);
        std::printf("  plate %s m, z %.2f m: %d soils, fitted noise sd %.3f, leave-one-out |residual| RMS %.3f, median %.3f\n",
                    space.plates[i].c_str(), z, rg.soils, rg.noise_sd, rg.loo_rms, rg.loo_median);
      }
    std::vector<NamedTarget> noisy;
    for (int k = 0; k < grid_targets && !complete.empty(); ++k) {
      const std::size_t q = complete[static_cast<size_t>((k + 0.5) * static_cast<double>(complete.size()) / grid_targets)];
      const cal::Point p = unflat(space, q);
      cal::Target both;
      for (size_t i = 0; i < plates.size(); ++i) both.plates.push_back({plates[i], space.plates[i], 1, 1, {}, {}, 0});
      const cal::PointRequest pr = cal::point_request(space, both, p, probe.engine_version());
      cal::Target t;
      t.kind = "measured";
      t.source = "stored grid soil " + soil_text(space, p);
      for (size_t i = 0; i < pr.jobs.size(); ++i) {
        const analysis::StoredRun* r = probe.find(pr.jobs[i].spec);
        cal::TargetPlate tp;
        tp.diameter_m = plates[i];
        tp.diameter_text = space.plates[i];
        tp.k = r->row.k_si;
        tp.n = r->row.n;
        tp.z = analysis::sinkages(r->trace);
        tp.p = analysis::pressures(r->trace);
        tp.scatter = 0;
        t.plates.push_back(std::move(tp));
      }
      t.scatter = 0;
      targets.push_back({"grid soil " + soil_text(space, p), t, static_cast<long>(q)});
      if (noise > 0) {  // the same curves with a seeded measurement scatter: p * exp(noise * N(0,1)) per point
        fitting::SplitMix64 rng(noise_seed * 1000003ULL + q);
        cal::Target tn = t;
        tn.source += " + noise";
        for (auto& tp : tn.plates)
          for (auto& pp : tp.p) {
            const double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
            pp *= std::exp(noise * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2));
          }
        noisy.push_back({"grid soil " + soil_text(space, p) + " + noise " + fmt("%g", noise), tn, -1});
      }
    }
    for (auto& t : noisy) targets.push_back(std::move(t));
    if (!only.empty())
      targets.erase(std::remove_if(targets.begin(), targets.end(),
                                   [&](const auto& t) { return t.name.find(only) == std::string::npos; }),
                    targets.end());
    if (max_targets >= 0 && static_cast<int>(targets.size()) > max_targets) targets.resize(static_cast<size_t>(max_targets));
    std::printf("targets: %zu; axes (soil = ", targets.size());
    for (size_t a = 0; a < space.axes.size(); ++a) std::printf("%s%s", a ? " / " : "", space.axes[a].path.c_str());
    std::printf(")\n");

    // Budgets.
    std::vector<std::string> budgets;
    {
      std::stringstream ss(budgets_text);
      std::string b;
      while (std::getline(ss, b, ','))
        if (!b.empty()) budgets.push_back(b);
    }
    int exit_code = 0;
    for (const auto& btext : budgets) {
      std::vector<Outcome> outs;
      const bool unlimited = btext == "unlimited";
      const bool pct = !unlimited && btext.back() == '%';
      const double bval = unlimited ? 0 : std::strtod(btext.c_str(), nullptr);
      if (!unlimited && !(bval > 0)) throw std::runtime_error("--budgets " + btext + ": expected N%, N or unlimited");
      for (const auto& nt : targets) {
        const auto ts = std::chrono::steady_clock::now();
        const cal::Target& t = nt.target;
        Outcome o;
        o.target = nt.name;
        o.plates = static_cast<int>(t.plates.size());
        const Grid g = evaluate_grid(space, t, probe);
        o.grid_runs = g.runs;
        o.grid_best = g.best_misfit;
        for (double m : g.misfit) o.grid_soils += std::isfinite(m) ? 1 : 0;
        if (g.best >= 0) o.grid_soil = soil_text(space, unflat(space, static_cast<size_t>(g.best)));
        o.budget = unlimited ? INT_MAX / 2 : pct ? static_cast<int>(std::floor(bval / 100.0 * g.runs + 1e-9)) : static_cast<int>(bval);
        ReplayRuns replay(stored, slots, engine + " (replay)");
        cal::Options opt;
        opt.budget = o.budget;
        opt.tolerance = tolerance;
        opt.initial = initial;
        const auto tc = std::chrono::steady_clock::now();
        auto r = cal::calibrate(space, t, replay, opt);
        o.cal_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
        if (!r) throw std::runtime_error(nt.name + ": calibrate: " + r.error().message);
        o.cal_runs = replay.ran;
        o.cal_failed = replay.failed;
        o.soils = static_cast<int>(r->evaluations.size());
        o.stop = r->stop_reason;
        o.region_points = r->region_points;
        o.noise_sd = r->noise_sd;
        o.within_budget = unlimited || o.cal_runs <= o.budget;
        // The search's misfits are the grid's (the same soils, curves and misfit).
        for (const auto& e : r->evaluations)
          if (!e.failed && !(std::abs(e.misfit - g.misfit[flat(space, e.point)]) <= 1e-12)) ++o.consistency_errors;
        if (r->best >= 0 && g.best >= 0) {
          const cal::Evaluation& b = r->evaluations[static_cast<size_t>(r->best)];
          o.cal_best = b.misfit;
          o.cal_soil = soil_text(space, b.point);
          o.reached = o.cal_best <= o.grid_best + 1e-9;
          o.distance = unit_distance(space, b.point, unflat(space, static_cast<size_t>(g.best)));
          o.rank = 1;
          for (double m : g.misfit)
            if (std::isfinite(m) && m < o.cal_best - 1e-12) ++o.rank;
          const cal::Point gb = unflat(space, static_cast<size_t>(g.best));
          o.grid_best_in_region = !r->axes.empty();
          for (size_t a = 0; a < r->axes.size(); ++a) {
            const double v = space.axes[a].values[static_cast<size_t>(gb[a])];
            if (v < r->axes[a].lo - kMatch || v > r->axes[a].hi + kMatch) o.grid_best_in_region = false;
          }
        }
        for (double m : g.misfit)
          if (std::isfinite(m) && m <= g.best_misfit + o.noise_sd) ++o.near_best;
        {
          std::vector<double> sorted;
          for (double m : g.misfit)
            if (std::isfinite(m)) sorted.push_back(m);
          std::sort(sorted.begin(), sorted.end());
          if (sorted.size() > 1) o.runner_up = sorted[1];
        }
        if (g.best >= 0) o.at_grid_best = surrogate_at(space, t, opt, replay, *r, unflat(space, static_cast<size_t>(g.best)));
        if (dump) {
          std::fprintf(stderr, "== %s: search\n", nt.name.c_str());
          for (const auto& e : r->evaluations)
            std::fprintf(stderr, "  batch %d  %-16s misfit %.4f  ei %.4g  grid rank %d\n", e.batch,
                         soil_text(space, e.point).c_str(), e.misfit, e.expected_improvement, [&] {
                           int k = 1;
                           for (double m : g.misfit)
                             if (std::isfinite(m) && m < e.misfit - 1e-12) ++k;
                           return k;
                         }());
          std::vector<std::pair<double, std::size_t>> order;
          for (std::size_t q = 0; q < g.misfit.size(); ++q)
            if (std::isfinite(g.misfit[q])) order.emplace_back(g.misfit[q], q);
          std::sort(order.begin(), order.end());
          std::fprintf(stderr, "  grid soils by misfit:");
          for (size_t k = 0; k < order.size(); ++k)
            std::fprintf(stderr, " %s %.3f;", soil_text(space, unflat(space, order[k].second)).c_str(), order[k].first);
          std::fprintf(stderr, "\n");
        }
        o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
        // The replay is faithful: a stored soil's own curves are matched by that soil alone, exactly.
        if (nt.self >= 0 && !(g.best == nt.self && g.best_misfit < 1e-12)) {
          std::fprintf(stderr, "ERROR: %s: the grid's best is %s at misfit %g, not the soil itself at 0\n", nt.name.c_str(),
                       o.grid_soil.c_str(), g.best_misfit);
          exit_code = 1;
        }
        if (o.consistency_errors) exit_code = 1;
        std::fprintf(stderr, "[%s] %s: grid %.4f (%d runs), calibrate %.4f (%d runs), %.1f s\n", btext.c_str(),
                     nt.name.c_str(), o.grid_best, o.grid_runs, o.cal_best, o.cal_runs, o.wall_s);
        outs.push_back(o);
      }

      std::printf("\n### budget %s%s, default tolerance (the target's scatter in ln p; none for these targets)\n\n",
                  btext.c_str(), pct ? " of the grid's runs" : unlimited ? "" : " runs");
      std::printf("| target | plates | grid runs | grid best misfit | calibrate runs | calibrate best misfit | reached grid best "
                  "| distance (unit axes) | rank among grid soils | stop reason |\n");
      std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
      int reached_in = 0, over = 0, top3 = 0;
      for (const auto& o : outs) {
        std::string runs = std::to_string(o.cal_runs);
        if (!unlimited) runs += " / " + std::to_string(o.budget);
        if (o.cal_failed) runs += " (" + std::to_string(o.cal_failed) + " failed)";
        std::printf("| %s | %d | %d | %.4f | %s | %.4f | %s | %.3f | %d of %d | %s |\n", o.target.c_str(), o.plates,
                    o.grid_runs, o.grid_best, runs.c_str(), o.cal_best, o.reached ? "yes" : "no", o.distance, o.rank,
                    o.grid_soils, o.stop.c_str());
        reached_in += o.reached && o.within_budget;
        over += o.reached && !o.within_budget;
        top3 += o.rank <= 3 && o.within_budget;
      }
      std::printf("\ndiagnosis (soils are %s):\n\n", [&] {
        std::string a;
        for (size_t k = 0; k < space.axes.size(); ++k) a += (k ? " / " : "") + space.axes[k].path;
        return a;
      }().c_str());
      std::printf("| target | grid best soil | grid runner-up misfit | calibrate best soil | soils evaluated | surrogate noise sd "
                  "| grid soils within it of the grid best | consistent region (soils) | grid best in it (its axis ranges) "
                  "| surrogate at the grid best: predicted misfit (lower bound) | its EI / the largest EI / incumbent "
                  "| its features' RMS z | calibrate() s |\n");
      std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
      for (const auto& o : outs) {
        const SurrogateAt& a = o.at_grid_best;
        std::printf("| %s | %s | %.3f | %s | %d | %.3f | %d | %zu | %s (%s) | %.3f (%.3f) | %.2g / %.2g / %.3f | %.1f | %.1f |\n",
                    o.target.c_str(), o.grid_soil.c_str(), o.runner_up, o.cal_soil.c_str(), o.soils, o.noise_sd,
                    o.near_best, o.region_points, a.in_region ? "yes" : "no", o.grid_best_in_region ? "yes" : "no", a.mean,
                    a.lower, a.ei, a.max_ei,
                    a.incumbent, a.z_rms, o.cal_s);
      }
      int errors = 0;
      for (const auto& o : outs) errors += o.consistency_errors;
      if (errors)
        std::printf("\nERROR: %d evaluations of the search differ from the grid's misfit of the same soil\n", errors);
      if (pct) {
        std::printf("\nreached the grid's best in <= %s %% of its runs: %d of %zu targets\n", fmt("%g", bval).c_str(),
                    reached_in, outs.size());
        std::printf("one of the grid's 3 best soils in <= %s %% of its runs: %d of %zu targets\n", fmt("%g", bval).c_str(),
                    top3, outs.size());
        // The reference: as many soils drawn at random (without replacement) from those the grid evaluates.
        double p_best = 0, p_top3 = 0;
        for (const auto& o : outs) {
          const int m = std::min(o.budget / std::max(o.plates, 1), o.grid_soils), N = o.grid_soils;
          p_best += N > 0 ? static_cast<double>(m) / N : 0;
          double miss = 1;
          for (int i = 0; i < m; ++i) miss *= std::max(0.0, static_cast<double>(N - 3 - i) / (N - i));
          p_top3 += 1 - miss;
        }
        std::printf("a random search of as many soils: expected %.1f (grid's best) and %.1f (one of its 3 best) of %zu\n",
                    p_best, p_top3, outs.size());
        if (over)
          std::printf("(%d more reached it but ran more than the budget: failed jobs do not count against the budget)\n",
                      over);
      } else {
        int reached = 0;
        for (const auto& o : outs) reached += o.reached;
        std::printf("\nreached the grid's best: %d of %zu targets\n", reached, outs.size());
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("\nmachine: %s; wall time %.1f s\n", machine_text().c_str(), wall);
    return exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "calibrate_replay: %s\n", e.what());
    return 1;
  }
}
