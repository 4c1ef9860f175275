#pragma once
// Random draws for the tests that do not depend on one standard library's distributions:
// std::mt19937_64's raw output is fixed by the C++ standard, but std::normal_distribution and
// std::uniform_real_distribution are not (libstdc++ and libc++ give other numbers for the same
// engine state). Rate tests whose seeds must give the same data sets everywhere draw through these.
#include <cmath>
#include <cstdint>
#include <random>

namespace soilsweep::test {

// Uniform in the open interval (0, 1): the top 53 bits of one engine output, offset by half a step.
inline double open_unit(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1p-53; }

inline double uniform(std::mt19937_64& rng, double a, double b) { return a + (b - a) * open_unit(rng); }

// Standard normal by the Box-Muller transform: two uniforms give two independent normals; the
// second is kept for the next call. Deterministic given the engine's state and the call order.
class Normal {
 public:
  double operator()(std::mt19937_64& rng) {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double u1 = open_unit(rng), u2 = open_unit(rng);
    const double r = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * M_PI * u2;
    spare_ = r * std::sin(a);
    have_spare_ = true;
    return r * std::cos(a);
  }

 private:
  double spare_ = 0;
  bool have_spare_ = false;
};

}  // namespace soilsweep::test
