#pragma once
// Test helpers: the published soils of shared/data/soils.csv and synthetic p-z curves.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/draws.hpp"

namespace soilsweep::fitting::test {

struct Soil {
  std::string name;
  double n = 0, kc = 0, kphi = 0;  // SI: kc N/m^(n+1), kphi N/m^(n+2)
  double c_pa = NAN, phi_deg = NAN, K_m = NAN;
  std::string source;  // the row's provenance text (some rows carry extra fitted values, e.g. k0, Au)
};

inline std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool q = false;
  for (char ch : line) {
    if (ch == '"') q = !q;
    else if (ch == ',' && !q) { out.push_back(cur); cur.clear(); }
    else cur += ch;
  }
  out.push_back(cur);
  return out;
}

inline double num_or_nan(const std::string& s) { return s.empty() ? NAN : std::stod(s); }

inline std::vector<Soil> load_soils() {
  std::ifstream in(std::string(SOILSWEEP_SHARED_DIR) + "/data/soils.csv");
  if (!in) throw std::runtime_error("cannot open shared/data/soils.csv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<Soil> soils;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_csv(line);
    Soil s;
    s.name = f.at(0);
    s.n = std::stod(f.at(1));
    s.kc = std::stod(f.at(2)) * 1e3;
    s.kphi = std::stod(f.at(3)) * 1e3;
    s.c_pa = num_or_nan(f.at(4)) * 1e3;
    s.phi_deg = num_or_nan(f.at(5));
    s.K_m = num_or_nan(f.at(6));
    s.source = f.size() > 9 ? f[9] : "";
    soils.push_back(s);
  }
  return soils;
}

struct Curve {
  double diameter_m = 0;
  std::vector<double> z, p;
};

enum class Noise { absolute, relative };

// N points uniformly spaced on (0, z_max]; p = k z^n with Gaussian noise of standard deviation
// `noise` x p(z_max) (Noise::absolute, homoscedastic) or `noise` x p(z) (Noise::relative,
// multiplicative). noise = 0: exact curve. The noise is drawn by the fixed-algorithm normal of
// tests/common/draws.hpp: a seed gives the same curve with every standard library.
inline Curve power_curve(double k, double n, double diameter_m, double noise, unsigned seed,
                         Noise kind = Noise::relative, int points = 100, double z_max = 0.05) {
  Curve c;
  c.diameter_m = diameter_m;
  std::mt19937_64 rng(seed);
  ::soilsweep::test::Normal g;
  const double sigma = noise * k * std::pow(z_max, n);
  for (int i = 1; i <= points; ++i) {
    const double z = z_max * i / points;
    c.z.push_back(z);
    const double p = k * std::pow(z, n);
    const double sd = kind == Noise::absolute ? sigma : noise * p;
    c.p.push_back(p + (noise > 0 ? sd * g(rng) : 0.0));
  }
  return c;
}

}  // namespace soilsweep::fitting::test
