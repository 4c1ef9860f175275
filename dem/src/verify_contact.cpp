// Verification cases 1, 2, 3 and 7: binary impacts, the EEPA force-overlap loop, clump mass
// properties. Analytic values are recomputed from the formulas of PHYSICS.md here, independently
// of the engine's code paths where that is possible.
#include <algorithm>
#include <cmath>

#include "soilsweep/dem/clump.hpp"
#include "soilsweep/dem/contact_law.hpp"
#include "soilsweep/dem/verify.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {

Check make_check(std::string case_name, std::string quantity, double measured, double analytic, double tolerance,
                 std::string note, double scale) {
  Check c;
  c.case_name = std::move(case_name);
  c.quantity = std::move(quantity);
  c.measured = measured;
  c.analytic = analytic;
  const double s = scale != 0 ? std::abs(scale) : std::abs(analytic);
  c.rel_error = s > 0 ? std::abs(measured - analytic) / s : std::abs(measured - analytic);
  c.tolerance = tolerance;
  c.pass = std::isfinite(measured) && c.rel_error <= tolerance;
  c.note = std::move(note);
  return c;
}

namespace {

Material hm_material(double e) {
  Material m;
  m.density_kg_m3 = 2500;
  m.shear_modulus_pa = 5e6;
  m.poisson_ratio = 0.25;
  m.restitution = e;
  m.static_friction = 0.5;
  m.contact_law = ContactLaw::HertzMindlin;
  return m;
}

double young(const Material& m) { return 2 * m.shear_modulus_pa * (1 + m.poisson_ratio); }

// Hertz elastic contact duration for relative impact speed v (PHYSICS.md 7).
double hertz_duration(double mstar, double rstar, double estar, double v) {
  return 2.87 * std::pow(mstar * mstar / (rstar * estar * estar * v), 0.2);
}

struct Impact {
  double cor, duration;
};

// Two spheres (or one sphere and the floor) approaching at relative speed v, no gravity.
Impact run_impact(double e, bool wall, double v, double dt, Precision pr) {
  WorldSettings ws;
  ws.precision = pr;
  ws.dt = dt;
  ws.gravity = {0, 0, 0};
  ws.skin = 0.002;
  World w(ws);
  const int mat = w.add_material(hm_material(e));
  WallMaterial wm;
  wm.shear_modulus_pa = 5e6;
  wm.poisson_ratio = 0.25;
  w.set_wall_material(wm);
  const int t = w.add_template(make_template(Shape::SingleSphere, 0.01, 0, 2500));
  const double r = 0.01, gap = 1e-4;
  if (wall) {
    Geometry g;
    g.point = {0, 0, 0};
    g.normal = {0, 0, 1};
    w.add_geometry(g);
    w.add_body(t, 1.0, mat, {0, 0, r + gap}, {}, {0, 0, -v});
  } else {
    w.add_body(t, 1.0, mat, {-(r + gap / 2), 0, 0}, {}, {0.5 * v, 0, 0});
    w.add_body(t, 1.0, mat, {r + gap / 2, 0, 0}, {}, {-0.5 * v, 0, 0});
  }
  std::int64_t in_contact = 0;
  bool started = false;
  for (int k = 0; k < 2000000; ++k) {
    w.step(1);
    const bool c = (wall ? w.stats().wall_contacts : w.stats().contacts) > 0;
    if (c) { started = true; ++in_contact; }
    if (started && !c) break;
  }
  Impact out;
  if (wall) out.cor = w.velocity(0).z / v;
  else out.cor = (w.velocity(1).x - w.velocity(0).x) / v;
  out.duration = static_cast<double>(in_contact) * dt;
  return out;
}

std::vector<Check> impact_checks(bool wall, Precision pr) {
  const std::string name = wall ? "2 sphere-wall Hertz impact" : "1 sphere-sphere Hertz impact";
  const Material m = hm_material(0.5);
  const double r = 0.01, mass = 2500 * 4.0 / 3.0 * M_PI * r * r * r, E = young(m), nu = m.poisson_ratio;
  const double estar = 1.0 / (2 * (1 - nu * nu) / E);  // same elastic constants for the wall here
  const double rstar = wall ? r : r / 2, mstar = wall ? mass : mass / 2, v = 1.0;
  const double tc = hertz_duration(mstar, rstar, estar, v), dt = tc / 1000;
  std::vector<Check> out;
  const Impact d = run_impact(0.5, wall, v, dt, pr);
  out.push_back(make_check(name, "coefficient of restitution (e = 0.5)", d.cor, 0.5, 0.02,
                           "rebound / approach speed, EDEM HM damping"));
  const Impact el = run_impact(1.0, wall, v, dt, pr);
  out.push_back(make_check(name, "contact duration, elastic [s]", el.duration, tc, 0.03,
                           "2.87 (m*^2 / (R* E*^2 v))^(1/5), v = 1 m/s"));
  out.push_back(make_check(name, "coefficient of restitution (e = 1)", el.cor, 1.0, 0.02, "elastic: no loss"));
  return out;
}

}  // namespace

std::vector<Check> verify_sphere_sphere_impact(Precision pr) { return impact_checks(false, pr); }
std::vector<Check> verify_sphere_wall_impact(Precision pr) { return impact_checks(true, pr); }

std::vector<Check> verify_eepa_loop(Precision pr) {
  const std::string name = "3 EEPA force-overlap loop";
  std::vector<Check> out;
  // paper parameters, f0 = -10 N; two variants: surface energy 0 (paper) and 5 J/m^2 (adhesive branch)
  for (double dgamma : {0.0, 5.0}) {
    Material m;
    m.contact_law = ContactLaw::Eepa;
    m.eepa.pull_off_force_n = -10;
    m.eepa.surface_energy_j_m2 = dgamma;
    const PairParams p = make_pair_params(m, m);
    const double r = 0.01, rstar = 0.005, lam = 0.5, n = 1.5, chi = 1.5, f0 = -10;
    // independent restatement of PHYSICS.md 3.2-3.4
    const double E = 2 * 5e6 * 1.25, estar = 1 / (2 * (1 - 0.0625) / E);
    const double k1 = 4.0 / 3.0 * estar * std::sqrt(rstar), k2 = k1 / (1 - lam);
    auto kadh_of = [&](double Dp) {
      if (dgamma == 0 || Dp <= 0) return 0.0;
      const double dp = std::pow(Dp, 1 / n), d = 2 * r - dp;
      const double a = std::sqrt(4 * d * d * r * r - d * d * d * d) / (2 * d);
      double dF = 1.5 * M_PI * dgamma * a, dmin;
      if (dF > 0.5 * k2 * Dp) { dF = 0.5 * k2 * Dp; dmin = std::pow(0.5, 1 / n) * dp; }
      else dmin = std::pow(Dp - dF / k2, 1 / n);
      return dF / std::pow(dmin, chi);
    };
    const double d1 = 1.0e-3, dturn = 0.1e-3, d2 = 2.0e-3;
    // drive: load 0 -> d1, unload d1 -> dturn, reload dturn -> d2 (crosses the virgin line)
    std::vector<double> path;
    const int N = 4000;
    for (int k = 1; k <= N; ++k) path.push_back(d1 * k / N);
    for (int k = 1; k <= N; ++k) path.push_back(d1 + (dturn - d1) * k / N);
    for (int k = 1; k <= N; ++k) path.push_back(dturn + (d2 - dturn) * k / N);
    double h[5] = {0, 0, 0, 0, 0};
    double err_load = 0, err_unload = 0, err_adh = 0, err_reload = 0, err_virgin2 = 0;
    double scale = std::abs(f0);
    double dp_meas = -1, prev_f = 0, prev_d = 0;
    double Dp_ref = 0, Dturn_line = 0;
    int nadh = 0;
    for (std::size_t k = 0; k < path.size(); ++k) {
      const double d = path[k];
      ContactGeom g{{0, 0, 1}, d, rstar, 0.01, r, r, {0, 0, 0}};
      V3 F;
      contact_force<ContactLaw::Eepa>(p, h, g, 1e-6, F);
      if (pr == Precision::Mixed)  // stored between steps as a mixed-precision World stores it
        for (double& q : h) q = static_cast<double>(static_cast<float>(q));
      const double f = F.z, D = std::pow(d, n);
      double ref;
      int branch;
      if (k < static_cast<std::size_t>(N)) {
        ref = f0 + k1 * D;
        Dp_ref = lam * D;
        branch = 0;
      } else if (k < 2 * static_cast<std::size_t>(N)) {
        const double fU = k2 * (D - Dp_ref), kad = kadh_of(Dp_ref), fA = -kad * std::pow(d, chi);
        if (fU > fA) { ref = f0 + fU; branch = 1; }
        else { ref = f0 + fA; branch = 2; ++nadh; }
        if (dp_meas < 0 && f - f0 <= 0 && prev_f - f0 > 0 && k > static_cast<std::size_t>(N))  // crossing f_hys = 0
          dp_meas = prev_d + (d - prev_d) * (prev_f - f0) / ((prev_f - f0) - (f - f0));
        if (k == 2 * static_cast<std::size_t>(N) - 1) {
          // turning point on the adhesive (or zero) branch: new reload line through it
          Dturn_line = std::pow(d, n) + (kad > 0 ? kad / k2 * std::pow(d, chi) : 0.0);
        }
      } else {
        const double fR = k2 * (D - Dturn_line), fL = k1 * D;
        if (fR < fL) { ref = f0 + fR; branch = 3; }
        else { ref = f0 + fL; branch = 4; }
      }
      const double e = std::abs(f - ref) / std::max(std::abs(ref), scale);
      double* slot[5] = {&err_load, &err_unload, &err_adh, &err_reload, &err_virgin2};
      *slot[branch] = std::max(*slot[branch], e);
      prev_f = f;
      prev_d = d;
    }
    const std::string v = dgamma == 0 ? " (surface energy 0)" : " (surface energy 5 J/m^2)";
    out.push_back(make_check(name, "loading branch f0 + k1 d^n, max rel. error" + v, err_load, 0, 0.005,
                             "max over the branch of |f - f_ref| / max(|f_ref|, |f0|)", 1));
    out.push_back(make_check(name, "unloading branch f0 + k2 (d^n - dp^n)" + v, err_unload, 0, 0.005, "", 1));
    if (dgamma == 0) {
      out.push_back(make_check(name, "plastic overlap after unloading dp [m]" + v, dp_meas,
                               std::pow(lam, 1 / n) * d1, 0.005, "dp = lambda_p^(1/n) d_max"));
      out.push_back(make_check(name, "constant pull-off branch f = f0" + v, err_adh, 0, 0.005, "below dp", 1));
    } else {
      out.push_back(make_check(name, "adhesive branch f0 - k_adh d^chi" + v, err_adh, 0, 0.005,
                               std::to_string(nadh) + " samples", 1));
    }
    out.push_back(make_check(name, "reload line from the turning point" + v, err_reload, 0, 0.005, "", 1));
    out.push_back(make_check(name, "virgin loading beyond the old maximum" + v, err_virgin2, 0, 0.005, "", 1));
  }
  return out;
}

std::vector<Check> verify_clump_mass_properties() {
  const std::string name = "7 triple-sphere mass properties";
  const double r = 0.01, rho = 2500;
  const ClumpTemplate t = make_template(Shape::TripleSphere, r, r, rho);
  std::vector<V3> c;
  std::vector<double> rr;
  for (std::size_t k = 0; k < t.offsets.size(); ++k) {
    c.push_back(t.offsets[k]);
    rr.push_back(t.radii[k]);
  }
  const MonteCarloMassProps mc = monte_carlo_mass_properties(c, rr, rho, 4000000, 12345);
  const V3 ev = symmetric_eigenvalues(mc.inertia);  // ascending: axial, transverse, transverse
  std::vector<Check> out;
  out.push_back(make_check(name, "union volume, engine vs Monte Carlo [m^3]", t.volume_m3, mc.volume_m3, 0.005,
                           "4e6 points; MC stderr " + std::to_string(mc.volume_stderr_m3 / mc.volume_m3 * 100) + " %"));
  out.push_back(make_check(name, "union volume vs 19 pi r^3 / 6 [m^3]", t.volume_m3, 19 * M_PI * r * r * r / 6, 0.005,
                           "exact for spacing = r"));
  out.push_back(make_check(name, "axial moment of inertia [kg m^2]", t.inertia_kg_m2.x, ev.x, 0.005,
                           "engine (exact quadrature) vs Monte Carlo"));
  out.push_back(make_check(name, "transverse moment of inertia [kg m^2]", t.inertia_kg_m2.y, 0.5 * (ev.y + ev.z), 0.005,
                           "engine vs Monte Carlo"));
  out.push_back(make_check(name, "centre of mass offset [m]", norm(mc.centre_of_mass), 0, 0.005,
                           "relative to r", r));
  return out;
}

}  // namespace soilsweep::dem
