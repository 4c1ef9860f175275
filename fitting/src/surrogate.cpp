// Gaussian process, expected improvement and Latin hypercube (surrogate.hpp).
#include "soilsweep/fitting/surrogate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlopt.hpp>

namespace soilsweep::fitting {
namespace {

constexpr double kPi = 3.14159265358979323846;

double scaled_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::vector<double>& l) {
  double s = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double d = (a[i] - b[i]) / l[static_cast<size_t>(i)];
    s += d * d;
  }
  return std::sqrt(s);
}

Eigen::MatrixXd gram(const Eigen::MatrixXd& X, const GpHyper& h) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    K(i, i) = h.signal_var + h.noise_var + h.linear_var * (1.0 + X.row(i).squaredNorm());
    for (Eigen::Index j = 0; j < i; ++j) {
      const double k = h.signal_var * matern52(scaled_distance(X.row(i).transpose(), X.row(j).transpose(), h.length)) +
                       h.linear_var * (1.0 + X.row(i).dot(X.row(j)));
      K(i, j) = k;
      K(j, i) = k;
    }
  }
  return K;
}

// theta = (log l_1 .. log l_d, log signal_var, log noise_var[, log linear_var])
GpHyper unpack(const std::vector<double>& t, size_t d) {
  GpHyper h;
  h.length.resize(d);
  for (size_t i = 0; i < d; ++i) h.length[i] = std::exp(t[i]);
  h.signal_var = std::exp(t[d]);
  h.noise_var = std::exp(t[d + 1]);
  if (t.size() > d + 2) h.linear_var = std::exp(t[d + 2]);
  return h;
}

}  // namespace

double matern52(double r) {
  const double s = std::sqrt(5.0) * r;
  return (1.0 + s + s * s / 3.0) * std::exp(-s);
}

double gp_log_marginal_likelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& ys, const GpHyper& h) {
  const Eigen::LLT<Eigen::MatrixXd> llt(gram(X, h));
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd a = llt.solve(ys);
  const Eigen::MatrixXd L = llt.matrixL();
  double logdet = 0;
  for (Eigen::Index i = 0; i < L.rows(); ++i) logdet += std::log(L(i, i));
  const double n = static_cast<double>(ys.size());
  return -0.5 * ys.dot(a) - logdet - 0.5 * n * std::log(2 * kPi);
}

GaussianProcess GaussianProcess::fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GpOptions& o) {
  return fit_shared(X, {y}, o).front();
}

std::vector<GaussianProcess> GaussianProcess::fit_shared(const Eigen::MatrixXd& X, const std::vector<Eigen::VectorXd>& ys,
                                                         const GpOptions& o) {
  if (X.rows() < 2 || ys.empty()) throw std::invalid_argument("GaussianProcess::fit: need >= 2 points and an output");
  std::vector<GaussianProcess> gs(ys.size());
  std::vector<Eigen::VectorXd> std_ys;
  double noise_min = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < ys.size(); ++k) {
    const Eigen::VectorXd& y = ys[k];
    if (X.rows() != y.size()) throw std::invalid_argument("GaussianProcess::fit: rows of X and y differ");
    GaussianProcess& g = gs[k];
    g.X_ = X;
    g.y_ = y;
    const Eigen::VectorXd& r = y;
    g.mean_ = r.mean();
    const double var = (r.array() - g.mean_).square().sum() / static_cast<double>(r.size());
    g.scale_ = var > 1e-300 ? std::sqrt(var) : 1.0;
    std_ys.push_back((r.array() - g.mean_) / g.scale_);
    noise_min = std::min(noise_min, std::max(o.noise_var_min / (g.scale_ * g.scale_), 1e-10));
  }
  const size_t d = static_cast<size_t>(X.cols());
  const size_t np = d + 2 + (o.linear_trend ? 1 : 0);

  std::vector<double> lo(np), hi(np);
  for (size_t i = 0; i < d; ++i) {
    lo[i] = std::log(o.length_min);
    hi[i] = std::log(o.length_max);
  }
  lo[d] = std::log(0.05);
  hi[d] = std::log(20.0);
  lo[d + 1] = std::log(noise_min);
  hi[d + 1] = std::log(std::max(2.0, noise_min * 10));
  if (o.linear_trend) {
    lo[d + 2] = std::log(1e-4);
    hi[d + 2] = std::log(10.0);
  }

  struct Data {
    const Eigen::MatrixXd* X;
    const std::vector<Eigen::VectorXd>* ys;
    size_t d;
  } data{&X, &std_ys, d};
  auto objective = [](const std::vector<double>& t, std::vector<double>&, void* p) -> double {
    const auto* dd = static_cast<const Data*>(p);
    const GpHyper h = unpack(t, dd->d);
    const Eigen::LLT<Eigen::MatrixXd> llt(gram(*dd->X, h));
    if (llt.info() != Eigen::Success) return -1e300;
    const Eigen::MatrixXd L = llt.matrixL();
    double logdet = 0;
    for (Eigen::Index i = 0; i < L.rows(); ++i) logdet += std::log(L(i, i));
    const double n = static_cast<double>(dd->X->rows());
    double v = 0;
    for (const auto& y : *dd->ys) v += -0.5 * y.dot(llt.solve(y)) - logdet - 0.5 * n * std::log(2 * kPi);
    return std::isfinite(v) ? v : -1e300;
  };

  // Fixed starts: short and long length scales, little and much noise.
  const double starts_l[] = {0.2, 0.6, 2.0};
  const double starts_noise[] = {1e-3, 0.1};
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> best_t;
  for (double l0 : starts_l) {
    for (double nz0 : starts_noise) {
      std::vector<double> t(np);
      for (size_t i = 0; i < d; ++i) t[i] = std::log(l0);
      t[d] = 0.0;
      t[d + 1] = std::log(std::max(nz0, noise_min * 2));
      if (o.linear_trend) t[d + 2] = 0.0;
      for (size_t i = 0; i < t.size(); ++i) t[i] = std::clamp(t[i], lo[i], hi[i]);
      nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(np));
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
      opt.set_max_objective(objective, &data);
      opt.set_xtol_rel(1e-4);
      opt.set_maxeval(o.max_evals);
      double v = -std::numeric_limits<double>::infinity();
      try {
        opt.optimize(t, v);
      } catch (const std::exception&) {
        std::vector<double> unused;
        v = objective(t, unused, &data);  // keep where it stopped (roundoff-limited, etc.)
      }
      if (v > best) {
        best = v;
        best_t = t;
      }
    }
  }
  for (auto& g : gs) {
    g.hyper_ = unpack(best_t, d);
    g.factor();
  }
  return gs;
}

GaussianProcess GaussianProcess::condition(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) const {
  GaussianProcess g = *this;
  g.X_ = X;
  g.y_ = y;
  g.factor();
  return g;
}

void GaussianProcess::factor() {
  GpHyper h = hyper_;
  const Eigen::VectorXd ys = (y_.array() - mean_) / scale_;
  for (int attempt = 0; attempt < 8; ++attempt) {
    llt_.compute(gram(X_, h));
    if (llt_.info() == Eigen::Success) break;
    h.noise_var = std::max(h.noise_var * 10, 1e-8);  // coincident points: more jitter
  }
  hyper_ = h;
  alpha_ = llt_.solve(ys);
  lml_ = gp_log_marginal_likelihood(X_, ys, hyper_);
}

double GaussianProcess::kernel(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return hyper_.signal_var * matern52(scaled_distance(a, b, hyper_.length)) + hyper_.linear_var * (1.0 + a.dot(b));
}

GaussianProcess::Prediction GaussianProcess::predict(const Eigen::VectorXd& x) const {
  const Eigen::Index n = X_.rows();
  Eigen::VectorXd k(n);
  for (Eigen::Index i = 0; i < n; ++i) k[i] = kernel(X_.row(i).transpose(), x);
  Prediction p;
  p.mean = mean_ + scale_ * k.dot(alpha_);
  const Eigen::VectorXd v = llt_.matrixL().solve(k);
  const double var = std::max(hyper_.signal_var + hyper_.linear_var * (1.0 + x.squaredNorm()) - v.squaredNorm(), 0.0);
  p.sd = scale_ * std::sqrt(var);
  return p;
}

double GaussianProcess::noise_sd() const { return scale_ * std::sqrt(hyper_.noise_var); }

double expected_improvement(double mean, double sd, double best) {
  const double d = best - mean;
  if (!(sd > 0)) return std::max(d, 0.0);
  const double z = d / sd;
  const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2 * kPi);
  const double cdf = 0.5 * std::erfc(-z / std::sqrt(2.0));
  return std::max(d * cdf + sd * pdf, 0.0);
}

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double SplitMix64::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
std::uint64_t SplitMix64::below(std::uint64_t n) { return n == 0 ? 0 : next() % n; }

Eigen::MatrixXd latin_hypercube(int n, int d, std::uint64_t seed, int tries) {
  if (n < 1 || d < 1) throw std::invalid_argument("latin_hypercube: n and d must be >= 1");
  SplitMix64 rng(seed);
  Eigen::MatrixXd best;
  double best_score = -1;
  for (int t = 0; t < std::max(tries, 1); ++t) {
    Eigen::MatrixXd X(n, d);
    for (int j = 0; j < d; ++j) {
      std::vector<int> perm(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) perm[static_cast<size_t>(i)] = i;
      for (int i = n - 1; i > 0; --i)
        std::swap(perm[static_cast<size_t>(i)], perm[rng.below(static_cast<std::uint64_t>(i + 1))]);
      for (int i = 0; i < n; ++i) X(i, j) = (perm[static_cast<size_t>(i)] + rng.uniform()) / n;
    }
    double score = std::numeric_limits<double>::infinity();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < a; ++b) score = std::min(score, (X.row(a) - X.row(b)).norm());
    if (n == 1) score = 0;
    if (score > best_score) {
      best_score = score;
      best = X;
    }
  }
  return best;
}

}  // namespace soilsweep::fitting
