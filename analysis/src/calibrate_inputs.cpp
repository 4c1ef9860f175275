// The inputs of a calibration (calibrate.hpp): the design space from a sweep, the target from a
// measured file or a law, the jobs of a lattice point, and the misfit of one simulated curve.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "soilsweep/analysis/calibrate.hpp"
#include "soilsweep/analysis/soils.hpp"
#include "soilsweep/fitting/match.hpp"
#include "soilsweep/fitting/measured_csv.hpp"
#include "soilsweep/fitting/preprocess.hpp"
#include "soilsweep/fitting/trials.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::analysis::calibrate {
namespace {

constexpr const char* kDiameterPath = "bevameter.diameter_m";

std::string num_text(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// The curve of a law p = k z^n at `points` depths up to z_max (from z_max / points).
void sample_law(double k, double n, double z_max, std::vector<double>& z, std::vector<double>& p, int points = 60) {
  for (int i = 1; i <= points; ++i) {
    const double zz = z_max * i / points;
    z.push_back(zz);
    p.push_back(k * std::pow(zz, n));
  }
}

}  // namespace

std::size_t Space::lattice_size() const {
  std::size_t n = 1;
  for (const auto& a : axes) n *= a.values.size();
  return n;
}

Result<Space> make_space(const v1::SweepSpec& sw, const std::string& where) {
  Space s;
  s.sweep_name = sw.name();
  s.where = where;
  s.base = sw.base();
  s.seeds.assign(sw.seeds().begin(), sw.seeds().end());
  try {
    spec::validate(s.base, where + ": base");
  } catch (const spec::SpecError& e) {
    return Error{e.what()};
  }
  for (int i = 0; i < sw.axes_size(); ++i) {
    const auto& ax = sw.axes(i);
    const std::string aw = where + ": axis '" + ax.path() + "'";
    try {
      spec::check_field_path(*v1::SimSpec::descriptor(), ax.path(), aw);
    } catch (const spec::SpecError& e) {
      return Error{e.what()};
    }
    if (ax.path() == kDiameterPath) {
      s.plates.assign(ax.values().begin(), ax.values().end());
      continue;
    }
    Axis a;
    a.path = ax.path();
    std::vector<std::pair<double, std::string>> vals;
    for (const auto& t : ax.values()) {
      char* end = nullptr;
      const double v = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0' || !std::isfinite(v))
        return Error{aw + ": value '" + t + "': expected a number (calibrate moves on numeric axes)"};
      v1::SimSpec probe = s.base;
      try {
        spec::set_field(probe, a.path, t, aw);
        spec::validate(probe, aw + " value " + t);
      } catch (const spec::SpecError& e) {
        return Error{e.what()};
      }
      vals.emplace_back(v, t);
    }
    std::sort(vals.begin(), vals.end());
    vals.erase(std::unique(vals.begin(), vals.end(), [](auto& x, auto& y) { return x.first == y.first; }), vals.end());
    if (vals.size() < 2) return Error{aw + ": expected at least two distinct values to calibrate over"};
    for (auto& [v, t] : vals) {
      a.values.push_back(v);
      a.texts.push_back(t);
    }
    a.lo = a.values.front();
    a.hi = a.values.back();
    s.axes.push_back(std::move(a));
  }
  if (s.axes.empty())
    return Error{where + ": no axis to calibrate (expected axes such as material.static_friction, "
                         "material.eepa.pull_off_force_n, bed.precompression_m with their candidate values)"};
  return s;
}

double penetration_depth_m(const v1::SimSpec& s) {
  const double travel = s.bevameter().speed_m_s() * s.bevameter().duration_s() - s.bevameter().start_gap_m();
  return travel > 0 ? travel : 0.1;
}

Result<Target> target_from_measured(const std::string& csv, const std::vector<double>& want) {
  fitting::MeasuredData data;
  try {
    data = fitting::read_measured_csv(csv);
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  const std::vector<fitting::PlateData> plates = fitting::prepare_plates(data);
  if (plates.empty()) return Error{csv + ": no loaded curve in the file"};
  Target t;
  t.source = csv;
  t.kind = "measured";
  for (double w : want)
    if (std::none_of(plates.begin(), plates.end(), [&](const auto& p) { return std::abs(p.diameter_m - w) < 1e-6; })) {
      std::string have;
      for (const auto& p : plates) have += (have.empty() ? "" : ", ") + num_text(p.diameter_m);
      return Error{"--plates " + num_text(w) + ": " + csv + " has no plate of that diameter (it has " + have + " m)"};
    }
  double s2 = 0;
  for (const auto& pd : plates) {
    if (!want.empty() &&
        std::none_of(want.begin(), want.end(), [&](double w) { return std::abs(pd.diameter_m - w) < 1e-6; }))
      continue;
    const fitting::CombinedFit f = fitting::combine_trials(pd.trials);
    if (!f.ok) return Error{csv + ": plate " + num_text(pd.diameter_m) + " m: Bernstein fit failed: " + f.message};
    TargetPlate tp;
    tp.diameter_m = pd.diameter_m;
    tp.diameter_text = num_text(pd.diameter_m);
    tp.k = f.k.value;
    tp.n = f.n.value;
    tp.z = pd.averaged.z_mean_m;
    tp.p = pd.averaged.p_pa;
    if (f.trials >= 2) {
      tp.scatter = f.ln_k_sd / std::sqrt(static_cast<double>(f.trials));
    } else {  // one trial: its scatter about its own law
      double ss = 0;
      int m = 0;
      for (size_t i = 0; i < f.z_m.size(); ++i)
        if (f.z_m[i] > 0 && f.p_pa[i] > 0) {
          const double r = std::log(f.p_pa[i] / f.predict(f.z_m[i]));
          ss += r * r;
          ++m;
        }
      tp.scatter = m > 2 ? std::sqrt(ss / (m - 2)) : 0.0;
    }
    s2 += tp.scatter * tp.scatter;
    t.plates.push_back(std::move(tp));
  }
  t.scatter = std::sqrt(s2 / static_cast<double>(t.plates.size()));
  return t;
}

Result<Target> target_from_law(double k, double n, double plate_m, double z_max) {
  if (!(k > 0) || !std::isfinite(k)) return Error{"--k: expected k > 0 in kN/m^(n+2)"};
  if (!(n > 0) || !std::isfinite(n)) return Error{"--n: expected n > 0"};
  if (!(plate_m > 0)) return Error{"--plate: expected the plate diameter in m (> 0) of the law"};
  if (!(z_max > 0)) return Error{"--zmax: expected a depth > 0 m"};
  Target t;
  t.kind = "law";
  t.source = "k = " + num_text(k * 1e-3) + " kN/m^(n+2), n = " + num_text(n) + ", plate " + num_text(plate_m) + " m";
  TargetPlate tp{plate_m, num_text(plate_m), k, n, {}, {}, 0.0};
  sample_law(k, n, z_max, tp.z, tp.p);
  t.plates.push_back(std::move(tp));
  return t;
}

Result<Target> target_from_bekker(double kc, double kphi, double n, const std::vector<double>& plates, double z_max) {
  if (plates.size() < 2)
    return Error{"--plates: Bekker kc, kphi need at least two plate diameters to be told apart (got " +
                 std::to_string(plates.size()) + "); give --plates D1,D2 or a sweep with a bevameter.diameter_m axis"};
  if (!(n > 0) || !std::isfinite(n)) return Error{"--n: expected n > 0"};
  if (!(z_max > 0)) return Error{"--zmax: expected a depth > 0 m"};
  Target t;
  t.kind = "bekker";
  t.kc = kc;
  t.kphi = kphi;
  t.source = "Bekker kc = " + num_text(kc * 1e-3) + " kN/m^(n+1), kphi = " + num_text(kphi * 1e-3) +
             " kN/m^(n+2), n = " + num_text(n);
  for (double d : plates) {
    const double k = kc / (d / 2) + kphi;  // b = plate radius (fitting/bekker.hpp)
    if (!(k > 0))
      return Error{"plate " + num_text(d) + " m: kc/b + kphi = " + num_text(k * 1e-3) +
                   " kN/m^(n+2) is not positive: no pressure-sinkage curve to match on this plate"};
    TargetPlate tp{d, num_text(d), k, n, {}, {}, 0.0};
    sample_law(k, n, z_max, tp.z, tp.p);
    t.plates.push_back(std::move(tp));
  }
  return t;
}

double plate_misfit(const TargetPlate& t, const std::vector<double>& z, const std::vector<double>& p) {
  fitting::MatchTarget mt;
  mt.k = t.k;
  mt.n = t.n;
  mt.z_m = t.z;
  mt.p_pa = t.p;
  fitting::Candidate c;
  c.diameter_m = t.diameter_m;
  c.k = 1;  // the law is not used: both sides have curves
  c.n = 1;
  c.z_m = z;
  c.p_pa = p;
  fitting::MatchOptions o;
  o.rule = fitting::MatchRule::l2_log;
  o.z_lo_m = 0;
  o.z_hi_m = t.z.empty() ? 0.1 : *std::max_element(t.z.begin(), t.z.end());
  o.top = 1;
  const fitting::MatchResult r = fitting::match(mt, std::span<const fitting::Candidate>(&c, 1), o);
  if (!r.ok || r.ranked.empty() || !r.ranked[0].curves_used || !(r.ranked[0].shared_hi_m > r.ranked[0].shared_lo_m))
    return NAN;
  return r.ranked[0].l2_log;
}

PointRequest point_request(const Space& s, const Target& t, const Point& p, const std::string& engine_version) {
  PointRequest r;
  r.point = p;
  v1::SimSpec spec = s.base;
  std::string label;
  for (size_t a = 0; a < s.axes.size(); ++a) {
    const std::string& v = s.axes[a].texts[static_cast<size_t>(p[a])];
    spec::set_field(spec, s.axes[a].path, v, s.where);
    label += (label.empty() ? "" : ", ") + s.axes[a].path + "=" + v;
  }
  // One sweep per soil and plate set: its name is the hash of what it runs, so every calibration
  // that visits this soil on these plates (whatever its target) submits the same sweep and the
  // scheduler reuses its results; another plate set is another sweep (a sweep's name fixes its spec).
  *r.sweep.mutable_base() = spec;
  auto* ax = r.sweep.add_axes();
  ax->set_path(kDiameterPath);
  for (const auto& tp : t.plates) ax->add_values(tp.diameter_text);
  for (auto seed : s.seeds) r.sweep.add_seeds(seed);
  const std::string h = spec::sha256_hex(spec::canonical_text(r.sweep)).substr(0, 12);
  r.sweep.set_name((s.sweep_name.empty() ? std::string("calibrate") : s.sweep_name) + "-soil-" + h);
  r.sweep.set_description("soilsweep calibrate soil: " + label);
  const std::vector<std::uint64_t> seeds = s.seeds.empty() ? std::vector<std::uint64_t>{spec.numerics().seed()} : s.seeds;
  for (const auto& tp : t.plates) {
    for (auto seed : seeds) {
      RunRequest j;
      j.spec = spec;
      spec::set_field(j.spec, kDiameterPath, tp.diameter_text, s.where);
      j.spec.mutable_numerics()->set_seed(seed);
      j.job_key = spec::job_key(j.spec, engine_version);
      j.sweep_name = r.sweep.name();
      j.description = label + ", plate " + tp.diameter_text + " m, seed " + std::to_string(seed);
      j.effect = "calibrate";
      j.what = j.description;
      r.jobs.push_back(std::move(j));
    }
  }
  return r;
}

}  // namespace soilsweep::analysis::calibrate
