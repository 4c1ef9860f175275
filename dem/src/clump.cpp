// Clump templates: exact union mass properties of coaxial spheres, Monte-Carlo for any union.
#include "soilsweep/dem/clump.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {
namespace {

// 5-point Gauss-Legendre on [a, b]: exact for polynomials up to degree 9.
template <class F>
double gauss5(F f, double a, double b) {
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  const double h = 0.5 * (b - a), c = 0.5 * (a + b);
  double s = 0;
  for (int k = 0; k < 5; ++k) s += wg[k] * f(c + h * xg[k]);
  return s * h;
}

}  // namespace

ClumpTemplate make_coaxial_template(std::vector<double> cx, std::vector<double> r, double density) {
  const std::size_t n = cx.size();
  if (n == 0 || r.size() != n) throw Error("clump template: need one radius per sphere");
  // Breakpoints: sphere ends and every pairwise switch of the maximal cross-section.
  std::vector<double> br;
  for (std::size_t i = 0; i < n; ++i) {
    br.push_back(cx[i] - r[i]);
    br.push_back(cx[i] + r[i]);
    for (std::size_t j = i + 1; j < n; ++j) {
      if (cx[j] != cx[i]) br.push_back((cx[j] * cx[j] - cx[i] * cx[i] + r[i] * r[i] - r[j] * r[j]) / (2 * (cx[j] - cx[i])));
    }
  }
  std::sort(br.begin(), br.end());
  auto rho2 = [&](double x, std::size_t k) { return r[k] * r[k] - (x - cx[k]) * (x - cx[k]); };
  double V = 0, Mx = 0, I4 = 0, I2x2 = 0;  // integrals of rho^2, rho^2 x, rho^4, rho^2 x^2
  for (std::size_t s = 0; s + 1 < br.size(); ++s) {
    const double a = br[s], b = br[s + 1];
    if (b - a <= 0) continue;
    const double mid = 0.5 * (a + b);
    int best = -1;
    double bv = 0;
    for (std::size_t k = 0; k < n; ++k) {
      double v = rho2(mid, k);
      if (v > bv) { bv = v; best = static_cast<int>(k); }
    }
    if (best < 0) continue;  // a gap between spheres
    const auto k = static_cast<std::size_t>(best);
    V += gauss5([&](double x) { return rho2(x, k); }, a, b);
    Mx += gauss5([&](double x) { return rho2(x, k) * x; }, a, b);
    I4 += gauss5([&](double x) { return rho2(x, k) * rho2(x, k); }, a, b);
    I2x2 += gauss5([&](double x) { return rho2(x, k) * x * x; }, a, b);
  }
  const double pi = M_PI;
  ClumpTemplate t;
  t.volume_m3 = pi * V;
  t.mass_kg = density * t.volume_m3;
  const double xc = Mx / V;
  // shift to the centre of mass: int rho^2 (x - xc)^2 = I2x2 - 2 xc Mx + xc^2 V
  const double I2c = I2x2 - 2 * xc * Mx + xc * xc * V;
  const double axial = density * (pi / 2) * I4;
  const double transverse = density * ((pi / 4) * I4 + pi * I2c);
  t.inertia_kg_m2 = {axial, transverse, transverse};
  for (std::size_t i = 0; i < n; ++i) {
    t.offsets.push_back({cx[i] - xc, 0, 0});
    t.radii.push_back(r[i]);
    t.bounding_radius_m = std::max(t.bounding_radius_m, std::abs(cx[i] - xc) + r[i]);
  }
  return t;
}

ClumpTemplate make_template(Shape shape, double radius, double spacing, double density) {
  if (!(radius > 0)) throw Error("particle.sphere_radius_m: must be > 0");
  if (shape == Shape::SingleSphere) {
    ClumpTemplate t;
    t.offsets = {{0, 0, 0}};
    t.radii = {radius};
    t.volume_m3 = 4.0 / 3.0 * M_PI * radius * radius * radius;
    t.mass_kg = density * t.volume_m3;
    const double I = 0.4 * t.mass_kg * radius * radius;
    t.inertia_kg_m2 = {I, I, I};
    t.bounding_radius_m = radius;
    return t;
  }
  const double s = spacing > 0 ? spacing : radius;
  return make_coaxial_template({-s, 0.0, s}, {radius, radius, radius}, density);
}

MonteCarloMassProps monte_carlo_mass_properties(const std::vector<V3>& c, const std::vector<double>& r,
                                                double density, std::int64_t samples, std::uint64_t seed) {
  V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < c.size(); ++i) {
    lo = {std::min(lo.x, c[i].x - r[i]), std::min(lo.y, c[i].y - r[i]), std::min(lo.z, c[i].z - r[i])};
    hi = {std::max(hi.x, c[i].x + r[i]), std::max(hi.y, c[i].y + r[i]), std::max(hi.z, c[i].z + r[i])};
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const V3 ext = hi - lo;
  const double boxv = ext.x * ext.y * ext.z;
  std::int64_t hits = 0;
  V3 s1{};
  double s2[3][3] = {};
  for (std::int64_t k = 0; k < samples; ++k) {
    V3 p{lo.x + ext.x * u(rng), lo.y + ext.y * u(rng), lo.z + ext.z * u(rng)};
    bool in = false;
    for (std::size_t i = 0; i < c.size() && !in; ++i) {
      V3 d = p - c[i];
      in = dot(d, d) <= r[i] * r[i];
    }
    if (!in) continue;
    ++hits;
    s1 += p;
    const double pv[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s2[a][b] += pv[a] * pv[b];
  }
  MonteCarloMassProps m{};
  const double f = static_cast<double>(hits) / static_cast<double>(samples);
  m.volume_m3 = boxv * f;
  m.volume_stderr_m3 = boxv * std::sqrt(f * (1 - f) / static_cast<double>(samples));
  m.mass_kg = density * m.volume_m3;
  const double h = static_cast<double>(hits);
  m.centre_of_mass = s1 * (1.0 / h);
  const double cm[3] = {m.centre_of_mass.x, m.centre_of_mass.y, m.centre_of_mass.z};
  double cov[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) cov[a][b] = (s2[a][b] / h - cm[a] * cm[b]) * m.mass_kg;  // int rho x_a x_b
  const double tr = cov[0][0] + cov[1][1] + cov[2][2];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m.inertia[a][b] = (a == b ? tr : 0.0) - cov[a][b];
  return m;
}

V3 symmetric_eigenvalues(const double in[3][3]) {
  double a[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = in[i][j];
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off < 1e-30 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2])) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double th = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
        const double t = (th >= 0 ? 1 : -1) / (std::abs(th) + std::sqrt(th * th + 1));
        const double cs = 1 / std::sqrt(t * t + 1), sn = t * cs;
        for (int k = 0; k < 3; ++k) {  // a <- J^T a J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = cs * akp - sn * akq;
          a[k][q] = sn * akp + cs * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = cs * apk - sn * aqk;
          a[q][k] = sn * apk + cs * aqk;
        }
      }
  }
  double e[3] = {a[0][0], a[1][1], a[2][2]};
  std::sort(e, e + 3);
  return {e[0], e[1], e[2]};
}

}  // namespace soilsweep::dem
