// The adaptive search of a calibration (calibrate.hpp): catalogue, Latin hypercube, batches of
// expected improvement on a Gaussian-process surrogate, the stopping rules and the consistent region.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/fitting/surrogate.hpp"

namespace soilsweep::analysis::calibrate {
namespace {


// Mixed-radix index of a point (last axis fastest) and back.
std::size_t flat(const Space& s, const Point& p) {
  std::size_t i = 0;
  for (size_t a = 0; a < s.axes.size(); ++a) i = i * s.axes[a].values.size() + static_cast<size_t>(p[a]);
  return i;
}
Point unflat(const Space& s, std::size_t i) {
  Point p(s.axes.size());
  for (size_t a = s.axes.size(); a-- > 0;) {
    const size_t n = s.axes[a].values.size();
    p[a] = static_cast<int>(i % n);
    i /= n;
  }
  return p;
}
Eigen::VectorXd unit(const Space& s, const Point& p) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(s.axes.size()));
  for (size_t a = 0; a < s.axes.size(); ++a) x[static_cast<Eigen::Index>(a)] = s.axes[a].unit(static_cast<size_t>(p[a]));
  return x;
}
// The lattice point nearest to x in the unit cube, axis by axis.
Point snap(const Space& s, const Eigen::VectorXd& x) {
  Point p(s.axes.size());
  for (size_t a = 0; a < s.axes.size(); ++a) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < s.axes[a].values.size(); ++i) {
      const double d = std::abs(s.axes[a].unit(i) - x[static_cast<Eigen::Index>(a)]);
      if (d < best) {
        best = d;
        p[a] = static_cast<int>(i);
      }
    }
  }
  return p;
}

class Search {
 public:
  Search(const Space& s, const Target& t, BatchRuns& runs, const Options& o,
         const std::function<void(const Progress&)>& progress)
      : s_(s), t_(t), runs_(runs), o_(o), progress_(progress), sur_(s, t, o) {
    rep_.target = t;
    for (const auto& a : s.axes) rep_.axis_paths.push_back(a.path);
    rep_.lattice_points = s.lattice_size();
    rep_.tolerance = o.tolerance >= 0 ? o.tolerance : t.scatter;
  }

  Result<Report> run() {
    const std::size_t N = s_.lattice_size();
    if (N > o_.max_lattice)
      return Error{s_.where + ": the lattice has " + std::to_string(N) + " points; expected at most " +
                   std::to_string(o_.max_lattice) + " (fewer values per axis)"};
    const std::string ev = runs_.engine_version();
    const PointRequest probe = point_request(s_, t_, unflat(s_, 0), ev);
    rep_.jobs_per_point = static_cast<int>(probe.jobs.size());

    // 1. The catalogue: stored results of lattice points.
    {
      std::vector<RunRequest> all;
      std::vector<PointRequest> pts;
      for (std::size_t i = 0; i < N; ++i) {
        pts.push_back(point_request(s_, t_, unflat(s_, i), ev));
        for (const auto& j : pts.back().jobs) all.push_back(j);
      }
      auto st = runs_.stored(all);
      if (!st) return st.error();
      size_t k = 0;
      for (const auto& pr : pts) {
        std::vector<JobOutcome> out(st->begin() + static_cast<long>(k), st->begin() + static_cast<long>(k + pr.jobs.size()));
        k += pr.jobs.size();
        if (std::all_of(out.begin(), out.end(), [](const auto& o) { return o.state == JobOutcome::State::Done; })) {
          for (auto& o : out) o.reused = true;
          record(pr, out, 0, 0);
        }
      }
      report_progress("catalogue");
    }

    // 2. The Latin hypercube (points already known cost nothing).
    const int d = static_cast<int>(s_.axes.size());
    const int n_init = std::min<int>(o_.initial > 0 ? o_.initial : d + 3, static_cast<int>(N));
    if (static_cast<int>(evals_.size()) < n_init) {
      const Eigen::MatrixXd X = fitting::latin_hypercube(n_init, d, o_.seed);
      std::vector<Point> design;
      std::set<std::size_t> taken;
      for (int i = 0; i < n_init; ++i) {
        Point p = snap(s_, X.row(i).transpose());
        if (taken.count(flat(s_, p))) {  // two strata snapped to one lattice point: the nearest free one
          double best = std::numeric_limits<double>::infinity();
          for (std::size_t q = 0; q < N; ++q) {
            if (taken.count(q)) continue;
            const double dd = (unit(s_, unflat(s_, q)) - X.row(i).transpose()).norm();
            if (dd < best) {
              best = dd;
              p = unflat(s_, q);
            }
          }
        }
        taken.insert(flat(s_, p));
        if (!known_.count(flat(s_, p))) design.push_back(p);
      }
      const int per_point = std::max(rep_.jobs_per_point, 1);
      const int left = o_.budget - (rep_.runs_new + rep_.runs_reused_own + rep_.runs_failed);
      if (static_cast<int>(design.size()) * per_point > left) design.resize(static_cast<size_t>(std::max(left, 0) / per_point));
      auto st = evaluate(design, 1, {});
      if (st) return *st;
    }

    // 3. Batches of expected improvement.
    for (int batch = 2;; ++batch) {
      if (known_.size() >= N) {
        rep_.stop_reason = "every lattice point has been evaluated";
        break;
      }
      const int per_point = std::max(rep_.jobs_per_point, 1);
      const int used = rep_.runs_new + rep_.runs_reused_own + rep_.runs_failed;
      const int left = o_.budget - used;
      if (left < per_point) {
        rep_.stop_reason = "run budget spent (" + std::to_string(used) + " of " + std::to_string(o_.budget) +
                           " simulations" + (rep_.runs_reused_own > 0 ? ", " + std::to_string(rep_.runs_reused_own) +
                           " of them by an earlier run of this calibration" : std::string()) + ")";
        break;
      }
      int want = std::max(1, runs_.free_slots() / per_point);
      if (o_.max_batch > 0) want = std::min(want, o_.max_batch);
      want = std::min(want, left / per_point);
      std::vector<double> eis;
      const std::vector<Point> picks = propose(want, eis);
      if (picks.empty()) {
        rep_.stop_reason = "no lattice point left to propose";
        break;
      }
      rep_.last_expected_improvement = eis.front();
      // The surrogate's own confidence is trusted only with enough soils behind it (a GP of a few
      // points in d dimensions is overconfident: its fitted length scales are guesses).
      int good = 0;
      for (const auto& e : evals_) good += e.failed ? 0 : 1;
      // A function of the stored soils alone, so that a rerun on the same data stops where this did.
      if (rep_.tolerance > 0 && eis.front() < rep_.tolerance && good >= std::max(n_init, 2 * d + 2)) {
        rep_.stop_reason = "expected improvement " + num(eis.front()) + " below the tolerance " + num(rep_.tolerance) +
                           (o_.tolerance >= 0 ? " (--tolerance)" : " (the target's scatter in ln p)");
        break;
      }
      auto st = evaluate(picks, batch, eis);
      if (st) return *st;
    }
    return finish();
  }

 private:
  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
  }

  void record(const PointRequest& pr, const std::vector<JobOutcome>& out, int batch, double ei) {
    Evaluation e;
    e.point = pr.point;
    for (size_t a = 0; a < s_.axes.size(); ++a) e.values.push_back(s_.axes[a].values[static_cast<size_t>(pr.point[a])]);
    for (const auto& j : pr.jobs) e.job_keys.push_back(j.job_key);
    e.batch = batch;
    e.expected_improvement = ei;
    e.reused = std::all_of(out.begin(), out.end(), [](const auto& o) { return o.reused; });
    for (const auto& o : out) {
      if (o.state != JobOutcome::State::Done) {
        e.failed = true;
        e.error = o.error.empty() ? "not run" : o.error;
        ++rep_.runs_failed;
      } else if (o.reused) {
        ++rep_.runs_reused;
        if (o.own) ++rep_.runs_reused_own;
      } else {
        ++rep_.runs_new;
      }
    }
    if (!e.failed) {
      const size_t per_plate = pr.jobs.size() / t_.plates.size();
      double ss = 0;
      for (size_t pl = 0; pl < t_.plates.size(); ++pl) {
        std::vector<std::vector<double>> zs, ps;
        double lk = 0, nn = 0;
        for (size_t r = 0; r < per_plate; ++r) {
          const auto& res = out[pl * per_plate + r].result;
          zs.push_back(sinkages({res.trace().begin(), res.trace().end()}));
          ps.push_back(pressures({res.trace().begin(), res.trace().end()}));
          lk += std::log(std::max(res.fit().k_si(), 1e-300));
          nn += res.fit().n();
        }
        std::vector<double> z, p;
        replicate_mean(zs, ps, z, p);
        const double m = plate_misfit(t_.plates[pl], z, p);
        e.plate_misfits.push_back(m);
        e.plate_k.push_back(std::exp(lk / static_cast<double>(per_plate)));
        e.plate_n.push_back(nn / static_cast<double>(per_plate));
        e.plate_z.push_back(z);
        e.plate_p.push_back(p);
        ss += m * m;
      }
      e.misfit = std::sqrt(ss / static_cast<double>(t_.plates.size()));
      e.features = sur_.features(e.plate_z, e.plate_p, e.plate_k, e.plate_n);
      if (!std::isfinite(e.misfit)) {
        e.failed = true;
        e.error = "the simulated curve shares no depth range with the target";
      }
    }
    if (e.failed) e.misfit = NAN;
    known_.insert(flat(s_, e.point));
    evals_.push_back(std::move(e));
  }

  int best_index() const {
    int b = -1;
    for (size_t i = 0; i < evals_.size(); ++i)
      if (!evals_[i].failed && (b < 0 || evals_[i].misfit < evals_[static_cast<size_t>(b)].misfit)) b = static_cast<int>(i);
    return b;
  }

  void report_progress(const std::string& phase, int wd = 0, int wt = 0) {
    if (!progress_) return;
    Progress p;
    p.phase = phase;
    p.runs_new = rep_.runs_new;
    p.runs_reused = rep_.runs_reused;
    p.runs_failed = rep_.runs_failed;
    p.points = static_cast<int>(evals_.size());
    const int b = best_index();
    p.best_misfit = b >= 0 ? evals_[static_cast<size_t>(b)].misfit : NAN;
    p.expected_improvement = rep_.last_expected_improvement;
    p.waiting_done = wd;
    p.waiting_total = wt;
    progress_(p);
  }

  // Runs the points; an Error ends the search (interrupted: code 130; a rerun resumes from the store).
  std::optional<Error> evaluate(const std::vector<Point>& pts, int batch, const std::vector<double>& eis) {
    if (pts.empty()) return std::nullopt;
    std::vector<PointRequest> reqs;
    for (const auto& p : pts) reqs.push_back(point_request(s_, t_, p, runs_.engine_version()));
    const std::string phase = batch == 1 ? "initial design" : "batch " + std::to_string(batch - 1);
    auto out = runs_.run(reqs, [&](int done, int total) { report_progress(phase + " (waiting)", done, total); });
    if (!out) return out.error();
    for (size_t i = 0; i < reqs.size(); ++i) record(reqs[i], (*out)[i], batch, i < eis.size() ? eis[i] : 0.0);
    report_progress(phase);
    return std::nullopt;
  }

  // The next `want` points by expected improvement, each added at its predicted features before
  // the next is chosen (the kriging believer); eis receives each pick's expected improvement.
  std::vector<Point> propose(int want, std::vector<double>& eis) {
    std::vector<Point> picks;
    int good = 0;
    for (const auto& e : evals_) good += e.failed ? 0 : 1;
    const std::size_t N = s_.lattice_size();
    std::vector<std::size_t> cand;
    for (std::size_t q = 0; q < N; ++q)
      if (!known_.count(q)) cand.push_back(q);
    if (good < 3) {  // too few for a surrogate: spread out (farthest from what is known)
      for (int k = 0; k < want && !cand.empty(); ++k) {
        size_t bi = 0;
        double bd = -1;
        for (size_t c = 0; c < cand.size(); ++c) {
          double dmin = std::numeric_limits<double>::infinity();
          const Eigen::VectorXd x = unit(s_, unflat(s_, cand[c]));
          for (const auto& e : evals_) dmin = std::min(dmin, (unit(s_, e.point) - x).norm());
          for (const auto& p : picks) dmin = std::min(dmin, (unit(s_, p) - x).norm());
          if (dmin > bd) {
            bd = dmin;
            bi = c;
          }
        }
        picks.push_back(unflat(s_, cand[bi]));
        eis.push_back(std::numeric_limits<double>::infinity());
        cand.erase(cand.begin() + static_cast<long>(bi));
      }
      return picks;
    }
    sur_.fit(evals_);
    const double best = sur_.incumbent();
    for (int k = 0; k < want && !cand.empty(); ++k) {
      size_t bi = 0;
      double bei = -1;
      for (size_t c = 0; c < cand.size(); ++c) {
        const double ei = sur_.predict(unflat(s_, cand[c]), best).ei;
        if (ei > bei) {
          bei = ei;
          bi = c;
        }
      }
      const Point p = unflat(s_, cand[bi]);
      picks.push_back(p);
      eis.push_back(bei);
      cand.erase(cand.begin() + static_cast<long>(bi));
      sur_.believe(p);
    }
    return picks;
  }

  Result<Report> finish() {
    rep_.best = best_index();
    rep_.evaluations = evals_;
    if (rep_.best < 0) {
      rep_.warnings.push_back("no lattice point was simulated successfully");
      return rep_;
    }
    const Evaluation& b = evals_[static_cast<size_t>(rep_.best)];
    int good = 0;
    for (const auto& e : evals_) good += e.failed ? 0 : 1;
    for (size_t a = 0; a < s_.axes.size(); ++a) {
      AxisVerdict v;
      v.path = s_.axes[a].path;
      v.best = b.values[a];
      v.lo = s_.axes[a].lo;
      v.hi = s_.axes[a].hi;
      rep_.axes.push_back(v);
    }
    if (good < 3) {
      rep_.warnings.push_back("fewer than 3 soils simulated: no surrogate, the consistent region is the whole lattice");
      rep_.region_points = rep_.lattice_points;
      return rep_;
    }
    sur_.fit(evals_);
    rep_.noise_sd = sur_.noise_sd();
    const double best_mean = sur_.incumbent();
    // Consistent with the data: the surrogate cannot exclude (every feature moved up to 2 sd toward
    // the target) that the soil is within twice the data's noise (target scatter and simulation
    // noise together) of the best.
    rep_.region_threshold = best_mean + 2 * std::hypot(rep_.tolerance, rep_.noise_sd);
    std::vector<double> lo(s_.axes.size(), std::numeric_limits<double>::infinity()), hi(s_.axes.size(), -lo[0]);
    const std::size_t N = s_.lattice_size();
    for (std::size_t q = 0; q < N; ++q) {
      const Point p = unflat(s_, q);
      if (sur_.predict(p, 0).lower > rep_.region_threshold) continue;
      ++rep_.region_points;
      for (size_t a = 0; a < s_.axes.size(); ++a) {
        lo[a] = std::min(lo[a], s_.axes[a].values[static_cast<size_t>(p[a])]);
        hi[a] = std::max(hi[a], s_.axes[a].values[static_cast<size_t>(p[a])]);
      }
    }
    for (size_t a = 0; a < s_.axes.size(); ++a) {
      AxisVerdict& v = rep_.axes[a];
      if (rep_.region_points > 0) {
        v.lo = lo[a];
        v.hi = hi[a];
      }
      const double span = s_.axes[a].hi - s_.axes[a].lo;
      v.determined = span > 0 && (v.hi - v.lo) < 0.75 * span;
      double mlo = std::numeric_limits<double>::infinity(), mhi = -mlo;
      Point q = b.point;
      for (size_t i = 0; i < s_.axes[a].values.size(); ++i) {
        q[a] = static_cast<int>(i);
        const double pm = sur_.predict(q, 0).mean;
        mlo = std::min(mlo, pm);
        mhi = std::max(mhi, pm);
      }
      v.sensitivity = mhi - mlo;
    }
    return rep_;
  }

  const Space& s_;
  const Target& t_;
  BatchRuns& runs_;
  const Options& o_;
  const std::function<void(const Progress&)>& progress_;
  Report rep_;
  std::vector<Evaluation> evals_;
  std::set<std::size_t> known_;
  Surrogate sur_;
};

}  // namespace

Result<Report> calibrate(const Space& s, const Target& t, BatchRuns& runs, const Options& o,
                         const std::function<void(const Progress&)>& progress) {
  if (t.plates.empty()) return Error{"calibrate: the target has no plate"};
  Search search(s, t, runs, o, progress);
  return search.run();
}

}  // namespace soilsweep::analysis::calibrate
