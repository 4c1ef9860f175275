// The extension builders of `soilsweep diagnose --extend` (extensions.hpp): two-layer, loose-top
// and graded beds, unload-reload cycles, finer grains, a larger box and more plate sizes, each built
// from the best-matching simulated soil; one builder per effect id.
#include "extensions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <variant>

namespace soilsweep::analysis::extend {
namespace {

namespace dg = fitting::diagnose;

Error no_spec(const Context& c, const SimSoil& s) {
  return Error{"--db " + c.db_path + ": job " + std::to_string(s.job) + " has no readable spec"};
}

// The soil whose curve fits a depth window of the measurement best (same plate diameter).
const SimSoil* best_on(const Context& c, double lo, double hi) {
  const SimSoil* b = nullptr;
  double be = std::numeric_limits<double>::infinity();
  for (const auto& s : c.soils) {
    if (std::abs(s.diameter_m - c.base_soil.diameter_m) > 1e-9) continue;
    const double e = rmse_lnp(c.target, s.curve, lo, hi);
    if (std::isfinite(e) && e < be) { be = e; b = &s; }
  }
  return b;
}

Status layered_bed(const Context& c, Plan& plan) {
  const Target& t = c.target;
  const double top = c.base.bed().top_layer_height_m();
  const double H = find_param(c.d.effect("layered_bed"), "interface_depth_m")->value;
  const SimSoil* upper = best_on(c, t.lo, H);
  const SimSoil* lower = best_on(c, H, t.hi);
  if (upper && lower && upper == lower) {
    // Both sides of the knee match one soil best: a two-layer bed of it is that soil again.
    plan.notes.push_back("layered_bed: job " + std::to_string(upper->job) +
                         " matches best both above and below the interface depth: the database does "
                         "not resolve the layers (add soils that differ in the swept axes)");
    return {};
  }
  if (!(upper && lower && H < top)) {
    plan.notes.push_back("layered_bed: no simulated soil covers both sides of the interface depth");
    return {};
  }
  if (!upper->has_spec) return no_spec(c, *upper);
  if (!lower->has_spec) return no_spec(c, *lower);
  const v1::SimSpec &su = upper->spec, &sl = lower->spec;
  // Each layer takes the material, the particles (grain size) and the compaction of its soil. The
  // knee is the sinkage at which the plate starts to feel the stiffer layer; the layer itself may
  // lie up to about one plate diameter below it (the pressure bulb: under a circular load the
  // vertical stress is still ~65 % of the surface pressure 0.5 D below the plate, ~28 % at 1 D).
  // Top-layer thicknesses H, H + D/4, H + D/2 and H + 3D/4 (those leaving two coarse grains
  // below) are run on the matched plate and the best one is the extension (docs/diagnosis.md).
  // Compaction: a catalogue soil was pre-compressed by P over its bed height T, a vertical strain
  // P / T; the bottom layer gets that strain (filled to L / (1 - P/T) and compressed to L, so it
  // ends near the thickness asked for), the top layer its soil's strain as a whole-bed
  // pre-compression of its thickness. Engine 1.1 gave the bottom layer the soil's P whatever its
  // thickness, and a lower layer's own pre-compression shortens it (the top one grows by as much).
  const double two_grains = 4 * std::max(su.particle().sphere_radius_m(), sl.particle().sphere_radius_m());
  auto strain_of = [](const v1::SimSpec& x) {
    const double T = x.bed().top_layer_height_m();
    return T > 0 ? std::clamp(x.bed().precompression_m() / T, 0.0, 0.9) : 0.0;
  };
  const double eu = strain_of(su), el = strain_of(sl);
  Ext e{"layered_bed", "", {}, {}};
  for (double f : {0.0, 0.25, 0.5, 0.75}) {
    const double h = H + f * t.diameter_m;
    if (f > 0 && h > top - two_grains) break;
    v1::SimSpec s = su;
    s.set_name(su.name() + "-two-layer");
    s.mutable_bed()->clear_layers();
    auto* bottom = s.mutable_bed()->add_layers();
    const double fill = (top - h) / (1 - el);
    bottom->set_thickness_m(fill);
    *bottom->mutable_material() = sl.material();
    *bottom->mutable_particle() = sl.particle();
    bottom->set_precompression_m(fill - (top - h));
    auto* upper_layer = s.mutable_bed()->add_layers();
    upper_layer->set_thickness_m(h);
    *upper_layer->mutable_material() = su.material();
    *upper_layer->mutable_particle() = su.particle();
    s.mutable_bed()->set_precompression_m(eu * h);
    e.candidates.push_back({fmt("two-layer bed: top %.3g m as job ", h) + std::to_string(upper->job) +
                                ", below as job " + std::to_string(lower->job),
                            s});
  }
  e.extension = e.candidates.front().first;
  e.spec = e.candidates.front().second;
  plan.exts.push_back(std::move(e));
  return {};
}

Status seating_offset(const Context& c, Plan& plan) {
  const v1::SimSpec& base = c.base;
  const double top = base.bed().top_layer_height_m();
  const double off = find_param(c.d.effect("seating_offset"), "offset_mm")->value * 1e-3;
  const double loose = std::max(2 * off, 2 * base.particle().sphere_radius_m());
  v1::SimSpec s = base;
  s.set_name(base.name() + "-loose-top");
  s.mutable_bed()->clear_layers();
  auto* b = s.mutable_bed()->add_layers();
  b->set_thickness_m(top - loose);
  b->set_precompression_m(base.bed().precompression_m());
  s.mutable_bed()->add_layers()->set_thickness_m(loose);
  s.mutable_bed()->set_precompression_m(0);
  plan.exts.push_back({"seating_offset", fmt("loose top layer %.3g m (no pre-compression)", loose), s, {}});
  return {};
}

Status depth_gradient(const Context& c, Plan& plan) {
  const v1::SimSpec& base = c.base;
  const double top = base.bed().top_layer_height_m();
  v1::SimSpec s = base;
  s.set_name(base.name() + "-graded");
  s.mutable_bed()->clear_layers();
  const double P = std::max(base.bed().precompression_m(), 0.1 * top);
  for (int i = 0; i < 3; ++i) {
    auto* l = s.mutable_bed()->add_layers();
    l->set_thickness_m(top / 3);
    l->set_precompression_m(P * (2 - i) / 2.0);
  }
  s.mutable_bed()->set_precompression_m(0);
  char buf[160];
  std::snprintf(buf, sizeof buf, "graded bed: 3 layers, pre-compression %.3g..0 m with height", P);
  plan.exts.push_back({"depth_gradient", buf, s, {}});
  return {};
}

// The base soil with unload-reload cycles at the measured unload depths (clusters of the matched
// plate's branch depths, those inside the base soil's simulated stroke) down to the measured unload
// fraction (median of p_bottom / p_u); the simulated branches give k0 and Au.
Status unload_reload(const Context& c, Plan& plan) {
  const v1::SimSpec& base = c.base;
  std::vector<double> zu, frac;
  for (int pass = 0; pass < 2 && zu.empty(); ++pass)
    for (const auto& tr : c.d.trials) {
      if (pass == 0 && std::abs(tr.plate_diameter_m - c.target.diameter_m) > 5e-5) continue;
      for (const auto& b : tr.unloads)
        if (b.ok && b.p_u > 0 && b.bottom < tr.p_pa.size()) {
          zu.push_back(b.z_u);
          frac.push_back(std::clamp(tr.p_pa[b.bottom] / b.p_u, 0.0, 0.9));
        }
    }
  std::sort(zu.begin(), zu.end());
  std::sort(frac.begin(), frac.end());
  std::vector<double> depths;
  for (size_t i = 0; i < zu.size();) {  // a cluster: depths within 25 % of its shallowest
    size_t j = i;
    double sum = 0;
    while (j < zu.size() && zu[j] <= 1.25 * zu[i]) sum += zu[j++];
    depths.push_back(sum / static_cast<double>(j - i));
    i = j;
  }
  const double stroke = c.base_soil.curve.z.empty() ? 0 : c.base_soil.curve.z.back();
  std::string list;
  v1::SimSpec s = base;
  s.set_name(base.name() + "-unload");
  s.mutable_bevameter()->clear_unload_at_sinkage_m();
  for (double z : depths)
    if (z < 0.95 * stroke) {
      s.mutable_bevameter()->add_unload_at_sinkage_m(z);
      list += (list.empty() ? "" : ", ") + fmt("%.3g", z * 1e3);
    }
  const double f = frac.empty() ? 0.0 : frac[frac.size() / 2];
  s.mutable_bevameter()->set_unload_fraction(f);
  // Each cycle travels up and down again: up to ~0.3 z_u each way at these fractions (the `tiny`
  // bed rebounds 4 mm from 13 mm at 0.1), so the penetration time grows to keep the stroke; and the
  // trace gets >= ~10 points over a rebound of 0.2 z_u of the shallowest cycle.
  const double speed = std::max(s.bevameter().speed_m_s(), 1e-9);
  double extra = 0, zmin = std::numeric_limits<double>::infinity();
  for (double z : s.bevameter().unload_at_sinkage_m()) { extra += 2 * 0.3 * z; zmin = std::min(zmin, z); }
  s.mutable_bevameter()->set_duration_s(s.bevameter().duration_s() + extra / speed);
  if (std::isfinite(zmin))
    s.mutable_bevameter()->set_save_interval_s(std::min(s.bevameter().save_interval_s(), 0.02 * zmin / speed));
  if (s.bevameter().unload_at_sinkage_m_size() >= 2)
    plan.exts.push_back(
        {"unload_reload", "unload-reload cycles at " + list + fmt(" mm of sinkage, down to %.2g of the force", f), s, {}});
  else
    plan.notes.push_back("unload_reload: fewer than two measured unload depths lie inside the simulated stroke (" +
                         fmt("%.3g mm): no extension", stroke * 1e3));
  return {};
}

// The finest grain (grain) or the largest box (!grain) of the base soil's series in the database,
// and the soil that has it.
std::pair<double, const SimSoil*> series_extreme(const Context& c, bool grain) {
  const v1::SimSpec& base = c.base;
  const std::string want = soil_key(base, true, grain, !grain);
  double v = grain ? base.particle().sphere_radius_m() : std::max(base.bed().box_length_x_m(), base.bed().box_length_y_m());
  const SimSoil* at = &c.base_soil;
  for (const auto& s : c.soils) {
    if (!s.has_spec || soil_key(s.spec, true, grain, !grain) != want) continue;
    const double x = grain ? s.spec.particle().sphere_radius_m()
                           : std::max(s.spec.bed().box_length_x_m(), s.spec.bed().box_length_y_m());
    if (grain ? x < v : x > v) { v = x; at = &s; }
  }
  return {v, at};
}

// The two finest simulated grain sizes still disagree, so the next step of the convergence study:
// the base soil with grains 2/3 of the finest simulated (every size of the particle template,
// layers included, and the neighbour skin scaled alike). The convergence check (ln p at z_ref
// against the previous step, and the measured resolution) is a note of the gain step.
Status particle_scale(const Context& c, Plan& plan) {
  const v1::SimSpec& base = c.base;
  const auto [finest, at] = series_extreme(c, true);
  const double f = (2.0 / 3.0) * finest / base.particle().sphere_radius_m();
  v1::SimSpec s = base;
  s.set_name(base.name() + "-finer");
  auto scale = [f](v1::Particle* p) {
    p->set_sphere_radius_m(p->sphere_radius_m() * f);
    p->set_sphere_spacing_m(p->sphere_spacing_m() * f);
  };
  scale(s.mutable_particle());
  for (auto& l : *s.mutable_bed()->mutable_layers())
    if (l.has_particle()) scale(l.mutable_particle());
  s.mutable_numerics()->set_skin_m(s.numerics().skin_m() * f);
  plan.exts.push_back({"particle_scale",
                       fmt("finer grains: sphere radius %.3g m", s.particle().sphere_radius_m()) +
                           fmt(" (2/3 of the finest simulated, %.3g m)", finest),
                       s, {}});
  plan.convergence.push_back({"particle_scale", at});
  return {};
}

// The base soil in a box 1.5 x the largest simulated.
Status container_effect(const Context& c, Plan& plan) {
  const v1::SimSpec& base = c.base;
  const auto [largest, at] = series_extreme(c, false);
  v1::SimSpec s = base;
  s.set_name(base.name() + "-larger-box");
  s.mutable_bed()->set_box_length_x_m(1.5 * largest);
  s.mutable_bed()->set_box_length_y_m(1.5 * largest);
  plan.exts.push_back(
      {"container_effect", fmt("larger box: %.3g m square (1.5 x the largest simulated)", 1.5 * largest), s, {}});
  plan.convergence.push_back({"container_effect", at});
  return {};
}

// The base soil at every measured plate diameter, and at 0.5 x the smallest and 2 x the largest
// when the measured plates are fewer than three or span a ratio below 2.
Status plate_size_effect(const Context& c, Plan& plan) {
  plan.size_plates = c.plates;
  if (plan.size_plates.size() < 3 || plan.size_plates.back() / plan.size_plates.front() < 2) {
    plan.size_plates.insert(plan.size_plates.begin(), 0.5 * plan.size_plates.front());
    plan.size_plates.push_back(2 * plan.size_plates.back());
  }
  return {};
}

}  // namespace

const std::vector<BuilderRow>& builders() {
  static const std::vector<BuilderRow> table{
      {"layered_bed", layered_bed},           {"seating_offset", seating_offset},
      {"depth_gradient", depth_gradient},     {"unload_reload", unload_reload},
      {"particle_scale", particle_scale},     {"container_effect", container_effect},
      {"plate_size_effect", plate_size_effect},
  };
  return table;
}

std::string fmt(const char* f, double a) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

const dg::Estimate* find_param(const dg::Effect& e, const std::string& name) {
  for (const auto& p : e.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

double evidence_number(const dg::Effect& e, const std::string& key) {
  for (const auto& ev : e.evidence)
    if (ev.key == key && std::holds_alternative<double>(ev.value)) return std::get<double>(ev.value);
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace soilsweep::analysis::extend
