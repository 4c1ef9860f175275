// The composite surrogate of the calibration search (calibrate.hpp, class Surrogate).
#include <algorithm>
#include <cmath>
#include <limits>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/analysis/soils.hpp"

namespace soilsweep::analysis::calibrate {
namespace {

Eigen::MatrixXd matrix(const std::vector<Eigen::VectorXd>& xs) {
  Eigen::MatrixXd X(static_cast<Eigen::Index>(xs.size()), xs.empty() ? 0 : xs[0].size());
  for (size_t i = 0; i < xs.size(); ++i) X.row(static_cast<Eigen::Index>(i)) = xs[i].transpose();
  return X;
}
Eigen::VectorXd vec(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

Surrogate::Surrogate(const Space& s, const Target& t, const Options& o) : s_(&s) {
  // The noise floor: the simulation's seed scatter (Options::sim_noise), over the replicates'
  // square root when soils run with several seeds; above it the scatter is fitted.
  const double reps = static_cast<double>(std::max<size_t>(1, s.seeds.size()));
  noise_floor_var_ = std::max(o.sim_noise * o.sim_noise / reps, 1e-8);
  for (const auto& tp : t.plates) {  // the depths: midpoints of the target's range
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

std::vector<double> Surrogate::features(const std::vector<std::vector<double>>& z,
                                        const std::vector<std::vector<double>>& p, const std::vector<double>& k,
                                        const std::vector<double>& n) const {
  std::vector<double> out;
  for (size_t pl = 0; pl < depths_.size() && pl < z.size(); ++pl) {
    const Curve c = make_curve(z[pl], p[pl]);
    for (double zz : depths_[pl]) {
      double lp = c.ln_p(zz);
      if (!std::isfinite(lp)) lp = std::log(k[pl]) + n[pl] * std::log(zz);  // beyond the curve: its law
      out.push_back(lp);
    }
  }
  return out;
}

Eigen::VectorXd Surrogate::unit(const Point& p) const {
  Eigen::VectorXd x(static_cast<Eigen::Index>(s_->axes.size()));
  for (size_t a = 0; a < s_->axes.size(); ++a) x[static_cast<Eigen::Index>(a)] = s_->axes[a].unit(static_cast<size_t>(p[a]));
  return x;
}

bool Surrogate::fit(const std::vector<Evaluation>& evals) {
  const size_t nf = target_lp_.size();
  xs_.clear();
  ys_.assign(nf, {});
  gps_.clear();
  for (const auto& e : evals)
    if (!e.failed && e.features.size() == nf) {
      xs_.push_back(unit(e.point));
      for (size_t f = 0; f < nf; ++f) ys_[f].push_back(e.features[f]);
    }
  if (xs_.size() < 3) return false;
  fitting::GpOptions go;
  go.noise_var_min = noise_floor_var_;
  std::vector<Eigen::VectorXd> ys;
  for (size_t f = 0; f < nf; ++f) ys.push_back(vec(ys_[f]));
  gps_ = fitting::GaussianProcess::fit_shared(matrix(xs_), ys, go);
  return true;
}

Surrogate::Prediction Surrogate::predict(const Point& pt, double best) const {
  const Eigen::VectorXd x = unit(pt);
  const size_t nf = gps_.size();
  Prediction p;
  p.feature_mean.resize(nf);
  p.feature_sd.resize(nf);
  double ss = 0, sl = 0;
  for (size_t f = 0; f < nf; ++f) {
    const auto pr = gps_[f].predict(x);
    p.feature_mean[f] = pr.mean;
    p.feature_sd[f] = pr.sd;
    const double r = pr.mean - target_lp_[f];
    ss += r * r;
    const double lo = std::max(std::abs(r) - 2 * pr.sd, 0.0);
    sl += lo * lo;
  }
  p.mean = std::sqrt(ss / static_cast<double>(nf));
  p.lower = std::sqrt(sl / static_cast<double>(nf));
  double ei = 0;
  for (int d = 0; d < kDraws; ++d) {
    double s2 = 0;
    for (size_t f = 0; f < nf; ++f) {
      const double r = p.feature_mean[f] + p.feature_sd[f] * draws_[static_cast<size_t>(d) * nf + f] - target_lp_[f];
      s2 += r * r;
    }
    ei += std::max(best - std::sqrt(s2 / static_cast<double>(nf)), 0.0);
  }
  p.ei = ei / kDraws;
  return p;
}

double Surrogate::incumbent() const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& x : xs_) {
    double ss = 0;
    for (size_t f = 0; f < gps_.size(); ++f) {
      const double r = gps_[f].predict(x).mean - target_lp_[f];
      ss += r * r;
    }
    best = std::min(best, std::sqrt(ss / static_cast<double>(gps_.size())));
  }
  return best;
}

void Surrogate::believe(const Point& pt) {
  const Eigen::VectorXd x = unit(pt);
  xs_.push_back(x);
  for (size_t f = 0; f < gps_.size(); ++f) ys_[f].push_back(gps_[f].predict(x).mean);
  const Eigen::MatrixXd X = matrix(xs_);
  for (size_t f = 0; f < gps_.size(); ++f) gps_[f] = gps_[f].condition(X, vec(ys_[f]));
}

double Surrogate::noise_sd() const {
  double nv = 0;
  for (const auto& g : gps_) nv += g.noise_sd() * g.noise_sd();
  return gps_.empty() ? 0.0 : std::sqrt(nv / static_cast<double>(gps_.size()));
}

}  // namespace soilsweep::analysis::calibrate
