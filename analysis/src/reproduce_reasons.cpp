// Fidelity of a sweep against the paper preset (read from the stored specs), the likely reasons of each
// difference from the paper (hypotheses, each with the test that would decide it), and the measured
// cost with the projection of the full paper sweep.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "soilsweep/analysis/reproduce.hpp"
#include "soilsweep/dem/clump.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis::reproduce {
namespace {

using fitting::ClaimKind;
using fitting::GridAxis;

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

double spacing_of(const v1::Particle& p) { return p.sphere_spacing_m() > 0 ? p.sphere_spacing_m() : p.sphere_radius_m(); }
double particle_length(const v1::Particle& p) {
  return p.shape() == v1::TRIPLE_SPHERE ? 2 * spacing_of(p) + 2 * p.sphere_radius_m() : 2 * p.sphere_radius_m();
}

double largest_plate(const Inputs& in) {
  double d = 0;
  for (const auto& j : in.jobs) d = std::max(d, j.soil.value(GridAxis::diameter));
  return d;
}

// E[s^3] of the size scale: normal(mean, sd) redrawn outside [min, max] (PHYSICS.md 8.3).
double mean_cube(const v1::SizeDistribution& s) {
  if (!(s.sd() > 0) || !(s.max() > s.min())) return std::pow(s.mean() > 0 ? s.mean() : 1.0, 3);
  double num = 0, den = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double x = s.min() + (s.max() - s.min()) * (i + 0.5) / n;
    const double w = std::exp(-0.5 * std::pow((x - s.mean()) / s.sd(), 2));
    num += w * x * x * x;
    den += w;
  }
  return num / den;
}

// Union volume of a clump at scale 1: three collinear spheres (radius r, spacing s) lose two lenses
// of the neighbouring pairs; the outer pair's lens lies inside the middle sphere (PHYSICS.md 8.2).
// Volume of one particle (the union of its spheres), by the engine's own template (dem/clump.hpp).
double clump_volume(const v1::Particle& p) {
  const auto shape = p.shape() == v1::TRIPLE_SPHERE ? dem::Shape::TripleSphere : dem::Shape::SingleSphere;
  return dem::make_template(shape, p.sphere_radius_m(), spacing_of(p), 1.0).volume_m3;
}

// Spheres of a homogeneous bed of this spec at a given porosity.
double spheres_at(const v1::SimSpec& s, double porosity) {
  const double bed = s.bed().box_length_x_m() * s.bed().box_length_y_m() * s.bed().top_layer_height_m();
  const double per = s.particle().shape() == v1::TRIPLE_SPHERE ? 3.0 : 1.0;
  return per * bed * (1 - porosity) / (clump_volume(s.particle()) * mean_cube(s.particle().size()));
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

bool about(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)); }

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

}  // namespace

bool FidelityRow::differs() const {
  if (!sweep_text.empty() || !paper_text.empty()) return sweep_text != paper_text;
  return varies || !about(sweep, paper, 1e-9);
}

Fidelity fidelity_of(const Inputs& in) {
  Fidelity f;
  const v1::SimSpec& s = in.jobs.front().spec;
  const v1::SimSpec& p = in.paper_preset;
  auto row = [&](const char* what, const char* unit, auto get) {
    FidelityRow r{what, unit, get(s), get(p), false, "", ""};
    for (const auto& j : in.jobs) r.varies = r.varies || !about(get(j.spec), r.sweep, 1e-12);
    f.rows.push_back(r);
  };
  auto text_row = [&](const char* what, auto get) {
    FidelityRow r{what, "", NAN, NAN, false, get(s), get(p)};
    for (const auto& j : in.jobs) r.varies = r.varies || get(j.spec) != r.sweep_text;
    f.rows.push_back(r);
  };
  row("sphere radius", "m", [](const v1::SimSpec& x) { return x.particle().sphere_radius_m(); });
  row("triple-sphere spacing / radius", "", [](const v1::SimSpec& x) { return spacing_of(x.particle()) / x.particle().sphere_radius_m(); });
  row("box length x", "m", [](const v1::SimSpec& x) { return x.bed().box_length_x_m(); });
  row("box length y", "m", [](const v1::SimSpec& x) { return x.bed().box_length_y_m(); });
  row("box height", "m", [](const v1::SimSpec& x) { return x.bed().box_height_m(); });
  row("trimmed bed height", "m", [](const v1::SimSpec& x) { return x.bed().top_layer_height_m(); });
  row("plate speed", "m/s", [](const v1::SimSpec& x) { return x.bevameter().speed_m_s(); });
  row("penetration time", "s", [](const v1::SimSpec& x) { return x.bevameter().duration_s(); });
  row("plate travel (speed x time)", "m", [](const v1::SimSpec& x) { return x.bevameter().speed_m_s() * x.bevameter().duration_s(); });
  row("setup time budget", "s", [](const v1::SimSpec& x) { return x.bevameter().setup_time_s(); });
  row("save interval", "s", [](const v1::SimSpec& x) { return x.bevameter().save_interval_s(); });
  row("time step", "s", [](const v1::SimSpec& x) { return spec::effective_time_step_s(x); });
  row("time step / Rayleigh time", "", [](const v1::SimSpec& x) { return spec::effective_time_step_s(x) / spec::rayleigh_time_s(x); });
  text_row("normal damping (PHYSICS.md 14 #3)", [](const v1::SimSpec& x) { return v1::NormalDamping_Name(x.material().normal_damping()); });
  text_row("meaning of zeta (14 #4)", [](const v1::SimSpec& x) { return v1::TangentialStiffness_Name(x.material().tangential_stiffness()); });
  text_row("Coulomb limit with f0 (14 #5)", [](const v1::SimSpec& x) { return v1::CoulombLimit_Name(x.material().coulomb_limit()); });
  text_row("particle-geometry EEPA = particle-particle (14 #14)", [](const v1::SimSpec& x) { return std::string(x.wall().same_as_particles() ? "yes" : "no"); });
  f.radius_m = s.particle().sphere_radius_m();
  f.paper_radius_m = p.particle().sphere_radius_m();
  f.spacing_ratio = spacing_of(s.particle()) / f.radius_m;
  const double dmax = largest_plate(in);
  f.plate_per_particle = dmax / particle_length(s.particle());
  f.paper_plate_per_particle = fitting::paper::kLargePlateM / particle_length(p.particle());
  f.box_per_plate = std::min(s.bed().box_length_x_m(), s.bed().box_length_y_m()) / dmax;
  f.paper_box_per_plate = std::min(p.bed().box_length_x_m(), p.bed().box_length_y_m()) / fitting::paper::kLargePlateM;
  f.depth_per_plate = s.bed().top_layer_height_m() / dmax;
  f.paper_depth_per_plate = p.bed().top_layer_height_m() / fitting::paper::kLargePlateM;
  f.travel_m = s.bevameter().speed_m_s() * s.bevameter().duration_s();
  f.paper_travel_m = p.bevameter().speed_m_s() * p.bevameter().duration_s();
  f.speed_m_s = s.bevameter().speed_m_s();
  f.paper_speed_m_s = p.bevameter().speed_m_s();
  f.dt_fraction = spec::effective_time_step_s(s) / spec::rayleigh_time_s(s);
  f.paper_dt_fraction = spec::effective_time_step_s(p) / spec::rayleigh_time_s(p);
  for (const auto& x : in.soils) f.replicates = std::max(f.replicates, x.replicates);
  f.damping = v1::NormalDamping_Name(s.material().normal_damping());
  f.tangential = v1::TangentialStiffness_Name(s.material().tangential_stiffness());
  f.coulomb = v1::CoulombLimit_Name(s.material().coulomb_limit());
  f.wall_same_as_particles = s.wall().same_as_particles();
  f.porosity_mass_min = INFINITY;
  f.porosity_mass_max = -INFINITY;
  for (const auto& j : in.jobs) {
    f.porosity_mass_min = std::min(f.porosity_mass_min, j.porosity_mass_based);
    f.porosity_mass_max = std::max(f.porosity_mass_max, j.porosity_mass_based);
  }
  return f;
}

std::vector<std::string> likely_reasons(const fitting::Claim& c, const Fidelity& f, const Inputs& in) {
  std::vector<std::pair<double, std::string>> out;  // (how far from the paper, hypothesis)
  auto gap = [](double a, double b) { return a > 0 && b > 0 ? std::abs(std::log(a / b)) : 0.0; };
  const ClaimKind k = c.kind;
  const bool porosity = k == ClaimKind::porosity_trend || c.id == "range.porosity";
  const bool stiffness = k == ClaimKind::stiffness_trend || k == ClaimKind::plate_size || k == ClaimKind::field_match ||
                         c.id == "range.k" || c.id == "range.n" || c.id == "range.n_above_one" || k == ClaimKind::fit_quality;
  const bool pull_off = contains(c.id, "pull_off") || k == ClaimKind::plate_size;
  const bool friction = contains(c.id, "friction");
  const bool shape = c.id == "range.n" || c.id == "range.n_above_one" || k == ClaimKind::fit_quality || k == ClaimKind::field_match;
  if (k == ClaimKind::field_match)
    out.emplace_back(100.0, "Grid offset: the grid's k and n differ from the paper's as a whole (see range.k and range.n): Eq. 6 then picks "
                  "whichever soil has the field curve's area, not the paper's soil. Eq. 6 compares areas only; two "
                  "soils with different n can have equal areas (docs/fitting.md), so the L2 choice is listed beside it. "
                  "The depth range of the match is not printed in the paper (here 0 to " +
                  fmt("%.3g m", in.match.z_hi_m) + ").");
  if (!about(f.radius_m, f.paper_radius_m, 1e-9) || !about(f.plate_per_particle, f.paper_plate_per_particle, 0.05))
    if (stiffness || porosity)
      out.emplace_back(gap(f.plate_per_particle, f.paper_plate_per_particle), fmt("Particle scale: the largest plate spans %.2g particle lengths (paper %.2g; sphere radius "
                        "%.3g m, paper %.3g m). Few force chains carry the plate: the curve is noisy and the edge "
                        "effect the paper gives for its plate-size trend is larger.",
                        f.plate_per_particle, f.paper_plate_per_particle, f.radius_m, f.paper_radius_m) +
                    " Test: rerun a few grid points at the paper's radius on the paper box (presets/paper.textproto).");
  if (!about(f.box_per_plate, f.paper_box_per_plate, 0.05) && (stiffness || porosity))
    out.emplace_back(gap(f.box_per_plate, f.paper_box_per_plate), fmt("Confinement: the box is %.2g plate diameters wide (paper %.2g). Side walls carry part of the "
                      "load and order the packing near them (a looser wall layer raises the porosity of a small box).",
                      f.box_per_plate, f.paper_box_per_plate) +
                  " Test: the same grid point in a box twice as wide (--set bed.box_length_x_m=... "
                  "--set bed.box_length_y_m=...).");
  if (!about(f.depth_per_plate, f.paper_depth_per_plate, 0.05) && stiffness)
    out.emplace_back(gap(f.depth_per_plate, f.paper_depth_per_plate), fmt("Bed depth: the trimmed bed is %.2g plate diameters deep (paper %.2g). When the floor is "
                      "this close, the stress under the plate reaches it and the response stiffens with sinkage, "
                      "which raises n.",
                      f.depth_per_plate, f.paper_depth_per_plate) +
                  " Test: a deeper bed (--set bed.top_layer_height_m=...).");
  if (!about(f.travel_m, f.paper_travel_m, 0.05) && (stiffness || shape))
    out.emplace_back(gap(f.travel_m, f.paper_travel_m), fmt("Sinkage range: the plate travels %.3g m (paper %.3g m), so k and n are fitted over the first "
                      "part of the curve, where seating on the top particle layer dominates.",
                      f.travel_m, f.paper_travel_m) +
                  " Test: refit the paper-fidelity curves over the same shorter range (soilsweep fit --zmax).");
  if (!about(f.speed_m_s, f.paper_speed_m_s, 0.05) && stiffness)
    out.emplace_back(gap(f.speed_m_s, f.paper_speed_m_s), fmt("Plate speed: %.3g m/s (paper %.3g m/s). Inertia and the rate-dependent damping add to the "
                      "pressure.",
                      f.speed_m_s, f.paper_speed_m_s) +
                  " The speed-up study (bench/README.md) measured this on one coarse bed only. Test: rerun one grid "
                  "point at the paper speed.");
  if (!about(f.dt_fraction, f.paper_dt_fraction, 0.5) && (porosity || stiffness))
    out.emplace_back(gap(f.dt_fraction, f.paper_dt_fraction), fmt("Time step: %.3g Rayleigh times (paper %.3g). Stability is not the question here: the step "
                      "size changes how the EEPA hysteresis and the damping dissipate energy during the fill and "
                      "settling, which sets the packing.",
                      f.dt_fraction, f.paper_dt_fraction) +
                  " Test: one grid point at half the step.");
  if (f.replicates < 2 && (k == ClaimKind::stiffness_trend || k == ClaimKind::porosity_trend || k == ClaimKind::plate_size))
    out.emplace_back(0.01, "One seed per grid point: the scatter from one random packing to the next enters every paired step, and "
                  "a trend smaller than that scatter fails the sign-consistency rule. Test: add replicate seeds "
                  "(`seeds: [1, 2, 3]` in the sweep) and see whether the consistency rises.");
  if (porosity || friction || shape)
    out.emplace_back(0.0, fmt("Triple-sphere spacing (PHYSICS.md 14 #12, not printed in the paper): s = %.3g r here. The "
                      "spacing sets the particle's aspect ratio and how particles interlock, and therefore how they pack. "
                      "Test: s = 2 r (--set particle.sphere_spacing_m=2r).",
                      f.spacing_ratio));
  if (pull_off || porosity)
    out.emplace_back(0.0, "f0 on clump pairs (PHYSICS.md 14 #11, unconfirmed): the engine applies f0 per sphere contact, so two "
                  "clumps touching at several spheres attract with a multiple of f0. If EDEM applies it per particle "
                  "pair, the adhesion here is stronger.");
  if (friction || pull_off)
    out.emplace_back(0.0, "Coulomb limit with f0 (PHYSICS.md 14 #5, unconfirmed): " + f.coulomb +
                  ". The other choice (EXCLUDING_PULL_OFF) lowers the friction available to adhesive contacts. Test: "
                  "--set material.coulomb_limit=EXCLUDING_PULL_OFF.");
  if (friction || stiffness)
    out.emplace_back(0.0, "Tangential stiffness multiplier zeta (PHYSICS.md 14 #4, unconfirmed): " + f.tangential +
                  ". Test: --set material.tangential_stiffness=ZETA_SECANT or MINDLIN.");
  if (porosity || k == ClaimKind::stiffness_trend)
    out.emplace_back(0.0, "Normal damping form (PHYSICS.md 14 #3, unconfirmed): " + f.damping +
                  ". It changes how much energy settling and pre-compression dissipate. Test: "
                  "--set material.normal_damping=CONSTANT_K1.");
  if (k == ClaimKind::plate_size || contains(c.id, "pull_off_stiffens"))
    out.emplace_back(0.0, std::string("Particle-plate EEPA parameters (PHYSICS.md 14 #14, not printed in the paper): ") +
                  (f.wall_same_as_particles ? "the same as particle-particle, so the plate attracts particles with f0 "
                                              "and its rim drags particles along. That is an edge effect whose share "
                                              "of the force grows as the plate gets smaller."
                                            : "set separately in the spec.") +
                  " Test: a plate without adhesion (wall.same_as_particles: false).");
  if (porosity)
    out.emplace_back(0.0, fmt("Porosity definition (PHYSICS.md 14 #15): union-volume sampling at first contact; the mass-based "
                      "porosity of the same beds ranges from %.3f to %.3f. The paper does not say which it used.",
                      f.porosity_mass_min, f.porosity_mass_max));
  // Most likely first: the largest set-up gaps, then the open details in PHYSICS.md order.
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> texts;
  for (auto& o : out) texts.push_back(std::move(o.second));
  return texts;
}

Cost cost_of(const Inputs& in) {
  Cost c;
  std::vector<double> wall, rate;
  std::set<std::string> workers;
  double first_start = INFINITY, last_end = 0;
  const v1::SimSpec& s = in.jobs.front().spec;
  c.threads_per_job = s.numerics().threads();
  if (c.threads_per_job <= 0) {
    c.threads_known = in.job_threads > 0;
    c.threads_per_job = in.job_threads > 0 ? in.job_threads : 1;
  }
  double ratio_sum = 0;
  for (const auto& j : in.jobs) {
    ++c.jobs;
    wall.push_back(j.wall_s);
    if (j.sphere_steps_per_s > 0) rate.push_back(j.sphere_steps_per_s);
    c.wall_sum_s += j.wall_s;
    c.spheres_mean += static_cast<double>(j.spheres);
    c.steps_mean += static_cast<double>(j.steps);
    const double computed = j.sphere_steps > 0 ? static_cast<double>(j.sphere_steps)
                                               : static_cast<double>(j.spheres) * static_cast<double>(j.steps);
    c.sphere_steps_sum += computed;
    c.sphere_steps_independent_sum += computed + static_cast<double>(j.sphere_steps_reused);
    if (j.reused_bed == "settled") ++c.from_settled;
    else if (j.reused_bed == "precompressed") ++c.from_precompressed;
    else ++c.from_scratch;
    if (!j.worker_id.empty()) workers.insert(j.worker_id);
    if (j.started_at > 0) first_start = std::min(first_start, j.started_at);
    last_end = std::max(last_end, j.finished_at);
    const double nominal = (j.spec.bevameter().setup_time_s() + j.spec.bevameter().duration_s()) / spec::effective_time_step_s(j.spec);
    ratio_sum += static_cast<double>(j.steps) / nominal;
  }
  c.workers = static_cast<int>(workers.size());
  c.spheres_mean /= c.jobs;
  c.steps_mean /= c.jobs;
  c.sphere_steps_mean = c.sphere_steps_sum / c.jobs;
  c.measured_steps_ratio = ratio_sum / c.jobs;
  c.wall_mean_s = c.wall_sum_s / c.jobs;
  c.wall_median_s = median(wall);
  c.wall_min_s = *std::min_element(wall.begin(), wall.end());
  c.wall_max_s = *std::max_element(wall.begin(), wall.end());
  c.rate_median = median(rate);
  c.rate_min = rate.empty() ? NAN : *std::min_element(rate.begin(), rate.end());
  c.rate_max = rate.empty() ? NAN : *std::max_element(rate.begin(), rate.end());
  c.elapsed_s = in.sweep_finished_at > in.sweep_created_at ? in.sweep_finished_at - in.sweep_created_at
                                                            : (std::isfinite(first_start) ? last_end - first_start : NAN);
  // Projection: the paper preset's bed at this sweep's mean porosity, the paper's 11.5 s at its dt.
  const v1::SimSpec& p = in.paper_preset;
  double por = 0;
  for (const auto& j : in.jobs) por += j.soil.porosity;
  c.porosity_used = por / c.jobs;
  c.paper_spheres = spheres_at(p, c.porosity_used);
  c.paper_spheres_lo = spheres_at(p, fitting::paper::kPorosityMax);
  c.paper_spheres_hi = spheres_at(p, fitting::paper::kPorosityMin);
  const double bed_s = s.bed().box_length_x_m() * s.bed().box_length_y_m() * s.bed().top_layer_height_m();
  const double bed_p = p.bed().box_length_x_m() * p.bed().box_length_y_m() * p.bed().top_layer_height_m();
  c.paper_spheres_scaled = c.spheres_mean * (bed_p / bed_s) *
                           std::pow(s.particle().sphere_radius_m() / p.particle().sphere_radius_m(), 3);
  c.paper_dt_s = spec::effective_time_step_s(p);
  c.paper_steps = (p.bevameter().setup_time_s() + p.bevameter().duration_s()) / c.paper_dt_s;
  c.paper_setup_steps = p.bevameter().setup_time_s() / c.paper_dt_s;
  c.paper_sphere_steps = c.paper_spheres * c.paper_steps;
  c.paper_jobs = fitting::paper::kSoils;
  const double per_core_rate = c.rate_median / c.threads_per_job;
  c.paper_job_core_h = c.paper_sphere_steps / per_core_rate / 3600.0;
  c.paper_sweep_core_h = c.paper_jobs * c.paper_job_core_h;
  // Bed reuse across the two plate diameters: the setup stage once per bed.
  const double per_bed = c.paper_spheres * (c.paper_setup_steps + 2 * (c.paper_steps - c.paper_setup_steps));
  c.paper_sweep_core_h_reuse = (c.paper_jobs / 2.0) * per_bed / per_core_rate / 3600.0;
  return c;
}

}  // namespace soilsweep::analysis::reproduce
