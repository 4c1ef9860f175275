// Shape detectors: seating_offset, layered_bed, depth_gradient (docs/diagnosis.md).
// Each is a component of the p-z shape model; the evidence for a component is
//   delta_bic = min BIC over the candidates without it - min BIC over those with it
// (BIC summed over trials, each trial with its own parameters), and a detection further needs
// the trial-level estimates of the component's parameter to agree (t-test across trials) and
// to exceed a physical size bound.
#include <cmath>
#include <limits>

#include "diagnose_internal.hpp"

namespace soilsweep::fitting::diagnose::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Part { offset, knee, gradient };
bool has(const ShapeSpec& s, Part p) {
  return p == Part::offset ? s.offset : p == Part::knee ? s.knee : s.gradient;
}

struct Component {
  size_t with = 0, without = 0;
  double delta_bic = -kInf;
  bool valid = false;
};

Component component(const ShapeTable& t, Part p) {
  Component c;
  double bw = kInf, bo = kInf;
  for (size_t i = 0; i < t.specs.size(); ++i) {
    if (has(t.specs[i], p)) {
      if (t.bic[i] < bw) { bw = t.bic[i]; c.with = i; }
    } else if (t.bic[i] < bo) {
      bo = t.bic[i];
      c.without = i;
    }
  }
  c.valid = std::isfinite(bw) && std::isfinite(bo);
  if (c.valid) c.delta_bic = bo - bw;
  return c;
}

// Trial-level test of one parameter. With fewer than three trials the fits' own standard
// errors are pooled instead (inverse-variance mean, normal p-value).
MeanTest trial_test(const std::vector<double>& v, const std::vector<double>& se) {
  if (v.size() >= 3) return mean_test(v);
  MeanTest m;
  m.n = static_cast<int>(v.size());
  double w = 0, s = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(se[i] > 0) || !std::isfinite(se[i])) continue;
    w += 1 / (se[i] * se[i]);
    s += v[i] / (se[i] * se[i]);
  }
  if (!(w > 0)) return m;
  m.mean = s / w;
  m.se = 1 / std::sqrt(w);
  m.lo = m.mean - 1.96 * m.se;
  m.hi = m.mean + 1.96 * m.se;
  m.p_value = std::erfc(std::abs(m.mean / m.se) / std::sqrt(2.0));
  return m;
}

void add_common(Effect& e, const ShapeTable& t, const Component& c, const Options& opt) {
  e.evidence.push_back({"delta_bic", c.valid ? c.delta_bic : std::numeric_limits<double>::quiet_NaN()});
  e.evidence.push_back({"delta_bic_threshold", opt.delta_bic});
  e.evidence.push_back({"model_with", t.specs[c.with].name()});
  e.evidence.push_back({"model_without", t.specs[c.without].name()});
  e.evidence.push_back({"best_model", t.specs[t.best].name()});
  e.evidence.push_back({"p_value_threshold", opt.p_value});
}

double mean_rmse(const Diagnosis& d, size_t shape) {
  double s = 0;
  for (const auto& tr : d.trials) s += tr.shapes[shape].rmse_lnp;
  return d.trials.empty() ? 0 : s / static_cast<double>(d.trials.size());
}

void set_gain(Effect& e, const Diagnosis& d, const Component& c) {
  e.gain_metric = "rmse_ln_p";
  e.error_before = mean_rmse(d, c.without);
  e.error_after = mean_rmse(d, c.with);
}

// Regression of a per-trial quantity on ln(plate diameter): slope and p-value (NaN if one size).
LinReg by_plate(const Diagnosis& d, const std::vector<double>& v) {
  std::vector<double> x;
  for (const auto& tr : d.trials) x.push_back(std::log(tr.plate_diameter_m));
  if (plate_sizes(d.trials).size() < 2) return {};
  return linear_regression(x, v);
}

std::vector<double> plate_means(const Diagnosis& d, const std::vector<double>& v, double scale) {
  std::vector<double> out;
  for (double b : plate_sizes(d.trials)) {
    double s = 0;
    int n = 0;
    for (size_t j = 0; j < d.trials.size(); ++j)
      if (std::abs(d.trials[j].plate_diameter_m - b) < 5e-5) { s += v[j]; ++n; }
    out.push_back(n ? scale * s / n : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

}  // namespace

ShapeTable shape_table(const std::vector<TrialAnalysis>& trials) {
  ShapeTable t;
  t.specs = candidate_shapes();
  t.bic.assign(t.specs.size(), 0.0);
  for (size_t i = 0; i < t.specs.size(); ++i) {
    for (const auto& tr : trials) {
      if (i >= tr.shapes.size() || !tr.shapes[i].ok) { t.bic[i] = kInf; break; }
      t.bic[i] += tr.shapes[i].bic;
    }
    if (trials.empty()) t.bic[i] = kInf;
    if (t.bic[i] < t.bic[t.best]) t.best = i;
  }
  return t;
}

Effect detect_seating_offset(const Diagnosis& d, const ShapeTable& t, const Options& opt) {
  Effect e;
  e.id = "seating_offset";
  e.cause = "the plate seats or a loose surface layer compresses at near-zero load, so the "
            "recorded sinkage has a zero error z0 and p = k (z - z0)^n";
  e.extension = "fit the nuisance offset z0 (p = k (z - z0)^n); in DEM, optionally a loose top layer";
  const Component c = component(t, Part::offset);
  add_common(e, t, c, opt);
  if (!c.valid) return e;
  std::vector<double> z0, se, n_naive, n_corr;
  for (const auto& tr : d.trials) {
    z0.push_back(tr.shapes[c.with].z0);
    se.push_back(tr.shapes[c.with].z0_se);
    n_naive.push_back(tr.power.n);
    n_corr.push_back(tr.shapes[c.with].n);
  }
  const MeanTest m = trial_test(z0, se);
  e.evidence.push_back({"trials", static_cast<long>(m.n)});
  e.evidence.push_back({"offset_p_value", m.p_value});
  e.evidence.push_back({"offset_sd_mm", 1e3 * m.sd});
  e.evidence.push_back({"min_offset_mm", 1e3 * opt.min_offset_m});
  e.evidence.push_back({"naive_n", mean_test(n_naive).mean});
  e.evidence.push_back({"corrected_n", mean_test(n_corr).mean});
  e.evidence.push_back({"plate_diameters_m", plate_sizes(d.trials)});
  e.evidence.push_back({"offset_mm_by_plate", plate_means(d, z0, 1e3)});
  const LinReg r = by_plate(d, z0);
  if (r.ok && r.dof > 0) {
    e.evidence.push_back({"offset_vs_ln_diameter_slope_mm", 1e3 * r.c1});
    e.evidence.push_back({"offset_plate_independence_p_value", t_pvalue(r.c1 / r.se1, r.dof)});
  }
  e.parameters.push_back({"offset_mm", 1e3 * m.mean, 1e3 * m.lo, 1e3 * m.hi, true});
  e.detected = c.delta_bic > opt.delta_bic && m.p_value < opt.p_value &&
               std::abs(m.mean) >= opt.min_offset_m;
  set_gain(e, d, c);
  return e;
}

Effect detect_layered_bed(const Diagnosis& d, const ShapeTable& t, const Options& opt) {
  Effect e;
  e.id = "layered_bed";
  e.cause = "a stiffer layer or a rigid floor lies at depth: once the plate's pressure bulb "
            "reaches it the local exponent rises at a knee fixed in absolute depth";
  e.extension = "two-layer DEM bed (bed.layers) with the top layer as thick as the detected interface depth";
  const Component c = component(t, Part::knee);
  add_common(e, t, c, opt);
  if (!c.valid) return e;
  std::vector<double> dn, dn_se, zb, zb_se, lzb, n1;
  for (const auto& tr : d.trials) {
    const ShapeFit& f = tr.shapes[c.with];
    dn.push_back(f.dn);
    dn_se.push_back(f.dn_se);
    zb.push_back(f.zb);
    zb_se.push_back(f.zb_se);
    lzb.push_back(std::log(f.zb));
    n1.push_back(f.n);
  }
  const MeanTest mdn = trial_test(dn, dn_se);
  const MeanTest mzb = trial_test(zb, zb_se);
  const MeanTest mn1 = mean_test(n1);
  e.evidence.push_back({"trials", static_cast<long>(mdn.n)});
  e.evidence.push_back({"exponent_jump", mdn.mean});
  e.evidence.push_back({"exponent_jump_p_value", mdn.p_value});
  e.evidence.push_back({"min_exponent_change", opt.min_exponent_change});
  e.evidence.push_back({"plate_diameters_m", plate_sizes(d.trials)});
  e.evidence.push_back({"knee_depth_m_by_plate", plate_means(d, zb, 1.0)});
  const LinReg r = by_plate(d, lzb);
  if (r.ok && r.dof > 0) {
    // 0: the knee sits at one absolute depth (a layer); 1: it scales with the plate.
    e.evidence.push_back({"knee_depth_scaling_exponent", r.c1});
    e.evidence.push_back({"knee_depth_scaling_se", r.se1});
  }
  e.parameters.push_back({"interface_depth_m", mzb.mean, mzb.lo, mzb.hi, true});
  e.parameters.push_back({"n_upper", mn1.mean, mn1.lo, mn1.hi, mn1.n > 1});
  e.parameters.push_back({"n_lower", mn1.mean + mdn.mean, mn1.mean + mdn.lo, mn1.mean + mdn.hi, true});
  e.detected = c.delta_bic > opt.delta_bic && mdn.p_value < opt.p_value &&
               mdn.mean >= opt.min_exponent_change;
  set_gain(e, d, c);
  return e;
}

Effect detect_depth_gradient(const Diagnosis& d, const ShapeTable& t, const Options& opt) {
  Effect e;
  e.id = "depth_gradient";
  e.cause = "density and stiffness increase smoothly with depth (self-weight consolidation, "
            "preparation), so the local exponent drifts with depth without a knee";
  e.extension = "graded DEM bed: several layers with pre-compression increasing with depth";
  const Component c = component(t, Part::gradient);
  add_common(e, t, c, opt);
  if (!c.valid) return e;
  std::vector<double> g, g_se, change;
  for (const auto& tr : d.trials) {
    const ShapeFit& f = tr.shapes[c.with];
    g.push_back(f.g);
    g_se.push_back(f.g_se);
    const double t0 = f.z_lo - f.z0, t1 = f.z_hi - f.z0;
    change.push_back(t0 > 0 && t1 > 0 ? f.g * std::log(t1 / t0) : 0.0);
  }
  const MeanTest mg = trial_test(g, g_se);
  const MeanTest mc = mean_test(change);
  e.evidence.push_back({"trials", static_cast<long>(mg.n)});
  e.evidence.push_back({"gradient_p_value", mg.p_value});
  e.evidence.push_back({"min_exponent_change", opt.min_exponent_change});
  e.parameters.push_back({"exponent_gradient_per_ln_depth", mg.mean, mg.lo, mg.hi, true});
  e.parameters.push_back({"exponent_change_over_range", mc.mean, mc.lo, mc.hi, mc.n > 1});
  e.detected = c.delta_bic > opt.delta_bic && mg.p_value < opt.p_value && mg.mean > 0 &&
               mc.mean >= opt.min_exponent_change;
  set_gain(e, d, c);
  return e;
}

}  // namespace soilsweep::fitting::diagnose::detail
