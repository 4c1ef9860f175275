// Verification cases 4, 5, 6 and 8: a clump on an inclined wall, rolling friction, energy
// conservation of elastic collisions in a closed box, the weight of a settled bed on its walls.
#include <algorithm>
#include <cmath>
#include <random>

#include "soilsweep/dem/bed.hpp"
#include "soilsweep/dem/clump.hpp"
#include "soilsweep/dem/verify.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {
namespace {

constexpr double kG = 9.81;

Material hm(double e, double mu, double mu_r = 0) {
  Material m;
  m.restitution = e;
  m.static_friction = mu;
  m.rolling_friction = mu_r;
  m.contact_law = ContactLaw::HertzMindlin;
  return m;
}

// Least-squares slope of y(x).
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k]; sy += y[k]; sxx += x[k] * x[k]; sxy += x[k] * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// A triple clump lying on a plane inclined by theta (axis down the slope); returns the mean
// acceleration along the slope over [0.05, 0.25] s.
double incline_acceleration(double theta, double mu, Precision pr) {
  WorldSettings ws;
  ws.precision = pr;
  ws.dt = 2e-5;
  ws.gravity = {0, 0, -kG};
  ws.skin = 0.001;
  World w(ws);
  const int mat = w.add_material(hm(0.5, mu));
  const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  const V3 n{-std::sin(theta), 0, std::cos(theta)}, down{-std::cos(theta), 0, -std::sin(theta)};
  Geometry g;
  g.point = {0, 0, 0};
  g.normal = n;
  w.add_geometry(g);
  // body x axis along the slope: rotation about y by -theta... q maps body x to `down`'s opposite axis
  const Quat q{std::cos(0.5 * theta), 0, -std::sin(0.5 * theta), 0};  // rotates x towards -z? (x up the slope)
  w.add_body(t, 1.0, mat, 0.0099 * n, q);
  std::vector<double> ts, vs;
  for (int k = 0; k < 12500; ++k) {
    w.step(1);
    if (w.time() >= 0.05) {
      ts.push_back(w.time());
      vs.push_back(dot(w.velocity(0), down));
    }
  }
  return slope(ts, vs);
}

}  // namespace

std::vector<Check> verify_inclined_clump(Precision pr) {
  const std::string name = "4 clump on an inclined wall";
  const double mu = 0.5;
  std::vector<Check> out;
  const double th_stick = std::atan(0.8 * mu), th_slide = std::atan(1.6 * mu);
  const double a_stick = incline_acceleration(th_stick, mu, pr);
  out.push_back(make_check(name, "acceleration below tan = mu (tan = 0.8 mu) [m/s^2]", a_stick, 0, 0.02,
                           "sticks: relative to g sin(angle)", kG * std::sin(th_stick)));
  const double a_slide = incline_acceleration(th_slide, mu, pr);
  out.push_back(make_check(name, "acceleration above tan = mu (tan = 1.6 mu) [m/s^2]", a_slide,
                           kG * (std::sin(th_slide) - mu * std::cos(th_slide)), 0.02, "g (sin - mu cos)"));
  return out;
}

std::vector<Check> verify_rolling_friction(Precision pr) {
  const std::string name = "5 sphere rolling with rolling friction";
  const double r = 0.01, mu_r = 0.05, v0 = 0.3;
  WorldSettings ws;
  ws.precision = pr;
  ws.dt = 2e-5;
  ws.gravity = {0, 0, -kG};
  ws.skin = 0.001;
  World w(ws);
  const int mat = w.add_material(hm(0.5, 0.5, mu_r));
  const int t = w.add_template(make_template(Shape::SingleSphere, r, 0, 2500));
  Geometry g;
  g.point = {0, 0, 0};
  g.normal = {0, 0, 1};
  w.add_geometry(g);
  const PairParams& p = w.wall_params(mat);
  const double m = w.template_at(t).mass_kg, I = 0.4 * m * r * r;
  const double delta = std::pow(m * kG / (4.0 / 3.0 * p.e_star * std::sqrt(r)), 2.0 / 3.0);
  const double R = r - delta;  // contact arm
  w.add_body(t, 1.0, mat, {0, 0, R}, {}, {v0, 0, 0}, {0, v0 / R, 0});
  // let the normal contact settle (damped), then measure the deceleration while rolling
  std::vector<double> ts, vs;
  bool reversed = false;
  for (int k = 0; k < 40000; ++k) {
    w.step(1);
    const double v = w.velocity(0).x;
    if (w.time() > 0.05 && v > 0.2 * v0) {
      ts.push_back(w.time());
      vs.push_back(v);
    }
    if (w.omega(0).y < -1e-9) reversed = true;
  }
  const double a = slope(ts, vs);
  const double a_ref = -mu_r * m * kG * R * R / (I + m * R * R);  // tau = mu_r F_n R, rolling without slip
  std::vector<Check> out;
  out.push_back(make_check(name, "deceleration [m/s^2]", a, a_ref, 0.03, "-mu_r F_n R^2 / (I + m R^2)"));
  out.push_back(make_check(name, "spin reversed after stopping (0 = no)", reversed ? 1 : 0, 0, 0.0,
                           "EDEM standard torque clamped at zero spin", 1));
  return out;
}

std::vector<Check> verify_energy_conservation(int threads, Precision pr) {
  const std::string name = "6 elastic collisions in a closed box";
  WorldSettings ws;
  ws.precision = pr;
  ws.gravity = {0, 0, 0};
  ws.skin = 0.001;
  ws.threads = threads;
  const Material m = hm(1.0, 0.0);
  const double r = 0.01;
  const double tr = rayleigh_time(r, m);
  ws.dt = 0.05 * tr;
  World w(ws);
  const int mat = w.add_material(m);
  const int t = w.add_template(make_template(Shape::SingleSphere, r, 0, 2500));
  const double L = 0.2;  // solid fraction 0.16: random insertion finds room inside the lid
  const V3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const V3& n : normals) {
    Geometry g;
    g.normal = n;
    g.point = {n.x < 0 ? L : 0, n.y < 0 ? L : 0, n.z < 0 ? L : 0};
    w.add_geometry(g);
  }
  std::mt19937_64 rng(7);
  insert_random(w, t, mat, SizeDistribution{}, 300, {0, 0, 0}, {L, L, L}, rng, 100000);
  std::normal_distribution<double> nd(0, 0.5);
  for (std::size_t b = 0; b < w.num_bodies(); ++b) w.set_velocity(b, {nd(rng), nd(rng), nd(rng)});
  w.evaluate_forces();
  const double e0 = w.kinetic_energy() + w.elastic_energy();
  double drift = 0;
  std::int64_t contacts = 0;
  for (int k = 0; k < 100; ++k) {
    w.step(100);
    contacts += w.stats().contacts + w.stats().wall_contacts;
    drift = std::max(drift, std::abs(w.kinetic_energy() + w.elastic_energy() - e0) / e0);
  }
  std::vector<Check> out;
  out.push_back(make_check(name, "max relative energy drift over 1e4 steps", drift, 0, 0.001,
                           "300 spheres, e = 1, mu = 0, dt = 0.05 T_R; " + std::to_string(contacts) +
                               " contacts at the 100 samples",
                           1));
  return out;
}

std::vector<Check> verify_bed_at_rest(int threads, Precision pr) {
  const std::string name = "8 settled bed: weight on base and side walls";
  WorldSettings ws;
  ws.precision = pr;
  ws.gravity = {0, 0, -kG};
  ws.skin = 0.001;
  ws.threads = threads;
  const Material m = hm(0.5, 0.5);
  ws.dt = 0.2 * rayleigh_time(0.01 * 0.9, m);
  World w(ws);
  const int mat = w.add_material(m);
  WallMaterial wm;  // steel-like walls, interaction as particle-particle (friction 0.5)
  w.set_wall_material(wm);
  const int t = w.add_template(make_template(Shape::TripleSphere, 0.01, 0.01, 2500));
  const double L = 0.12;
  int floor_g = -1, side[4];
  {
    Geometry g;
    g.normal = {0, 0, 1};
    floor_g = w.add_geometry(g);
    const V3 ns[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    for (int k = 0; k < 4; ++k) {
      g.normal = ns[k];
      g.point = {ns[k].x < 0 ? L : 0, ns[k].y < 0 ? L : 0, 0};
      side[k] = w.add_geometry(g);
    }
  }
  std::mt19937_64 rng(3);
  SizeDistribution sd{1.0, 0.05, 0.9, 1.1};
  insert_random(w, t, mat, sd, 300, {0, 0, 0}, {L, L, 0.35}, rng);
  w.sort_spatially();
  // settle: until the mean KE per particle is tiny
  for (int k = 0; k < 400; ++k) {
    w.step(50);
    if (w.time() > 0.3 && w.kinetic_energy() / static_cast<double>(w.num_bodies()) < 1e-8) break;
  }
  double base = 0, sides = 0;
  const int nav = 2000;
  for (int k = 0; k < nav; ++k) {
    w.step(1);
    base += -w.geometry(floor_g).force.z;
    for (int s = 0; s < 4; ++s) sides += -w.geometry(side[s]).force.z;
  }
  base /= nav;
  sides /= nav;
  double weight = 0;
  for (std::size_t b = 0; b < w.num_bodies(); ++b) weight += w.mass(b) * kG;
  std::vector<Check> out;
  out.push_back(make_check(name, "base + side-wall vertical force [N]", base + sides, weight, 0.01,
                           "bed weight; base carries " + std::to_string(100 * base / weight) + " %, side walls " +
                               std::to_string(100 * sides / weight) + " % (Janssen)"));
  return out;
}

std::vector<Check> verify_all(int threads, Precision pr) {
  std::vector<Check> all;
  auto add = [&](std::vector<Check> v) { all.insert(all.end(), v.begin(), v.end()); };
  add(verify_sphere_sphere_impact(pr));
  add(verify_sphere_wall_impact(pr));
  add(verify_eepa_loop(pr));
  add(verify_inclined_clump(pr));
  add(verify_rolling_friction(pr));
  add(verify_energy_conservation(threads, pr));
  add(verify_clump_mass_properties());
  add(verify_bed_at_rest(threads, pr));
  return all;
}

}  // namespace soilsweep::dem
