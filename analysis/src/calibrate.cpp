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

using fitting::GaussianProcess;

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
      : s_(s), t_(t), runs_(runs), o_(o), progress_(progress) {
    rep_.target = t;
    for (const auto& a : s.axes) rep_.axis_paths.push_back(a.path);
    rep_.lattice_points = s.lattice_size();
    rep_.tolerance = o.tolerance >= 0 ? o.tolerance : t.scatter;
    for (const auto& tp : t.plates) {  // the surrogate's depths: midpoints of the target's range
      const Curve c = make_curve(tp.z, tp.p);
      const double lo = c.z.empty() ? 0 : c.z.front(), hi = c.z.empty() ? 0.1 : c.z.back();
      std::vector<double> d;
      for (int j = 0; j < kSurrogateDepths; ++j) {
        const double zz = lo + (hi - lo) * (j + 0.5) / kSurrogateDepths;
        d.push_back(zz);
        double lp = c.ln_p(zz);
        if (!std::isfinite(lp)) lp = std::log(tp.k) + tp.n * std::log(zz);
        target_lp_.push_back(lp);
      }
      depths_.push_back(d);
    }
    fitting::SplitMix64 rng(0x5eed);  // common random numbers of the misfit distribution
    draws_.resize(kDraws * target_lp_.size());
    for (auto& v : draws_) {
      const double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
      v = std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    }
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
        const Curve c = make_curve(z, p);
        for (double zz : depths_[pl]) {
          double lp = c.ln_p(zz);
          if (!std::isfinite(lp)) lp = std::log(e.plate_k.back()) + e.plate_n.back() * std::log(zz);  // beyond the curve: its law
          e.features.push_back(lp);
        }
        e.plate_z.push_back(z);
        e.plate_p.push_back(p);
        ss += m * m;
      }
      e.misfit = std::sqrt(ss / static_cast<double>(t_.plates.size()));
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

  // One GP per feature over the successfully evaluated soils; xs receives their unit coordinates.
  struct Model {
    std::vector<GaussianProcess> gps;
    std::vector<Eigen::VectorXd> xs;
    std::vector<std::vector<double>> ys;  // per feature
  };
  Model surrogate() const {
    Model m;
    const size_t nf = target_lp_.size();
    m.ys.resize(nf);
    for (const auto& e : evals_)
      if (!e.failed) {
        m.xs.push_back(unit(s_, e.point));
        for (size_t f = 0; f < nf; ++f) m.ys[f].push_back(e.features[f]);
      }
    fitting::GpOptions go;
    // The noise floor: the simulation's seed scatter (Options::sim_noise), over the replicates'
    // square root when soils run with several seeds; above it the scatter is fitted.
    const double reps = static_cast<double>(std::max<size_t>(1, s_.seeds.size()));
    go.noise_var_min = std::max(o_.sim_noise * o_.sim_noise / reps, 1e-8);
    std::vector<Eigen::VectorXd> ys;
    for (size_t f = 0; f < nf; ++f) ys.push_back(vec(m.ys[f]));
    m.gps = GaussianProcess::fit_shared(matrix(m.xs), ys, go);
    return m;
  }
  static Eigen::MatrixXd matrix(const std::vector<Eigen::VectorXd>& xs) {
    Eigen::MatrixXd X(static_cast<Eigen::Index>(xs.size()), xs.empty() ? 0 : xs[0].size());
    for (size_t i = 0; i < xs.size(); ++i) X.row(static_cast<Eigen::Index>(i)) = xs[i].transpose();
    return X;
  }
  static Eigen::VectorXd vec(const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  // The misfit of features f against the target (RMS over plates and depths).
  double misfit_of(const std::vector<double>& f) const {
    double ss = 0;
    for (size_t i = 0; i < f.size(); ++i) ss += (f[i] - target_lp_[i]) * (f[i] - target_lp_[i]);
    return std::sqrt(ss / static_cast<double>(f.size()));
  }
  struct Predicted {
    double mean = 0, lower = 0, ei = 0;  // plug-in misfit, its lower bound (features -2 sd), EI
  };
  Predicted predict(const Model& m, const Eigen::VectorXd& x, double best) const {
    const size_t nf = m.gps.size();
    std::vector<double> mu(nf), sd(nf);
    double ss = 0, sl = 0;
    for (size_t f = 0; f < nf; ++f) {
      const auto pr = m.gps[f].predict(x);
      mu[f] = pr.mean;
      sd[f] = pr.sd;
      const double r = pr.mean - target_lp_[f];
      ss += r * r;
      const double lo = std::max(std::abs(r) - 2 * pr.sd, 0.0);
      sl += lo * lo;
    }
    Predicted p;
    p.mean = std::sqrt(ss / static_cast<double>(nf));
    p.lower = std::sqrt(sl / static_cast<double>(nf));
    double ei = 0;
    for (int d = 0; d < kDraws; ++d) {
      double s2 = 0;
      for (size_t f = 0; f < nf; ++f) {
        const double r = mu[f] + sd[f] * draws_[static_cast<size_t>(d) * nf + f] - target_lp_[f];
        s2 += r * r;
      }
      ei += std::max(best - std::sqrt(s2 / static_cast<double>(nf)), 0.0);
    }
    p.ei = ei / kDraws;
    return p;
  }
  // The incumbent: the best plug-in misfit at an evaluated soil (robust to a lucky noisy run).
  double incumbent(const Model& m) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& x : m.xs) best = std::min(best, predict(m, x, 0).mean);
    return best;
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
    Model m = surrogate();
    const double best = incumbent(m);
    for (int k = 0; k < want && !cand.empty(); ++k) {
      size_t bi = 0;
      double bei = -1;
      for (size_t c = 0; c < cand.size(); ++c) {
        const double ei = predict(m, unit(s_, unflat(s_, cand[c])), best).ei;
        if (ei > bei) {
          bei = ei;
          bi = c;
        }
      }
      const Point p = unflat(s_, cand[bi]);
      picks.push_back(p);
      eis.push_back(bei);
      cand.erase(cand.begin() + static_cast<long>(bi));
      const Eigen::VectorXd x = unit(s_, p);
      m.xs.push_back(x);
      for (size_t f = 0; f < m.gps.size(); ++f) {
        m.ys[f].push_back(m.gps[f].predict(x).mean);  // the kriging believer
        m.gps[f] = m.gps[f].condition(matrix(m.xs), vec(m.ys[f]));
      }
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
    const Model m = surrogate();
    double nv = 0;
    for (const auto& g : m.gps) nv += g.noise_sd() * g.noise_sd();
    rep_.noise_sd = std::sqrt(nv / static_cast<double>(m.gps.size()));
    const double best_mean = incumbent(m);
    // Consistent with the data: the surrogate cannot exclude (every feature moved up to 2 sd toward
    // the target) that the soil is within twice the data's noise (target scatter and simulation
    // noise together) of the best.
    rep_.region_threshold = best_mean + 2 * std::hypot(rep_.tolerance, rep_.noise_sd);
    std::vector<double> lo(s_.axes.size(), std::numeric_limits<double>::infinity()), hi(s_.axes.size(), -lo[0]);
    const std::size_t N = s_.lattice_size();
    for (std::size_t q = 0; q < N; ++q) {
      const Point p = unflat(s_, q);
      if (predict(m, unit(s_, p), 0).lower > rep_.region_threshold) continue;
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
        const double pm = predict(m, unit(s_, q), 0).mean;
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
  std::vector<std::vector<double>> depths_;  // per plate
  std::vector<double> target_lp_;            // target ln p at the depths, plate by plate
  static constexpr int kDraws = 64;
  std::vector<double> draws_;                // kDraws x features standard normals
};

}  // namespace

Result<Report> calibrate(const Space& s, const Target& t, BatchRuns& runs, const Options& o,
                         const std::function<void(const Progress&)>& progress) {
  if (t.plates.empty()) return Error{"calibrate: the target has no plate"};
  Search search(s, t, runs, o, progress);
  return search.run();
}

}  // namespace soilsweep::analysis::calibrate
