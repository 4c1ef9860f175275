#include "soilsweep/worker/dem_job.hpp"

#include <new>
#include <vector>

#include "soilsweep/fitting/bernstein.hpp"
#include "soilsweep/spec/spec.hpp"
#include "soilsweep/worker/bed_cache.hpp"
#include "soilsweep/worker/sim_config.hpp"

namespace soilsweep::worker {

std::string DemJobRunner::engine_version() const { return dem::engine_version(); }

std::vector<std::string> DemJobRunner::held_beds() const { return beds_ ? beds_->keys() : std::vector<std::string>{}; }

v1::JobResult make_job_result(const std::string& job_key, const dem::Result& r) {
  v1::JobResult out;
  out.set_job_key(job_key);
  std::vector<double> z, p;
  z.reserve(r.trace.size());
  p.reserve(r.trace.size());
  for (const auto& s : r.trace) {
    auto* t = out.add_trace();
    t->set_t_s(s.t_s);
    t->set_plate_z_m(s.plate_z_m);
    t->set_force_n(s.force_n);
    t->set_pressure_pa(s.pressure_pa);
    t->set_sinkage_m(s.sinkage_m);
    z.push_back(s.sinkage_m);
    p.push_back(s.pressure_pa);
  }
  out.set_porosity(r.porosity);
  out.set_porosity_stderr(r.porosity_stderr);
  out.set_porosity_mass_based(r.porosity_mass_based);
  out.set_spheres(r.spheres);
  out.set_particles(r.particles);
  out.set_steps(r.steps);
  out.set_dt_s(r.dt_s);
  out.set_bed_mass_kg(r.bed_mass_kg);
  out.set_base_force_after_settle_n(r.base_force_after_settle_n);
  out.set_side_walls_vertical_force_after_settle_n(r.side_walls_vertical_force_after_settle_n);
  out.set_engine_version(dem::engine_version());
  out.set_reused_bed(r.reused_bed);
  out.set_sphere_steps(r.sphere_steps);
  out.set_sphere_steps_reused(r.sphere_steps_reused);
  for (const auto& st : r.stages) {
    auto* o = out.add_stages();
    o->set_name(st.name);
    o->set_layer(st.layer);
    o->set_sim_time_s(st.sim_time_s);
    o->set_wall_s(st.wall_s);
    o->set_steps(st.steps);
    o->set_rest_stage(st.rest_stage);
    o->set_at_rest(st.at_rest);
    o->set_mean_ke_j(st.mean_ke_j);
    o->set_floor_force_n(st.floor_force_n);
    o->set_side_walls_force_n(st.side_walls_force_n);
    o->set_bed_weight_n(st.bed_weight_n);
    o->set_balance(st.balance);
    o->set_max_overlap_fraction(st.max_overlap_fraction);
    o->set_p99_overlap_fraction(st.p99_overlap_fraction);
  }
  auto* tm = out.mutable_timings();
  tm->set_wall_s(r.wall_s);
  tm->set_fill_s(r.fill_s);
  tm->set_settle_s(r.settle_s);
  tm->set_precompress_s(r.precompress_s);
  tm->set_penetrate_s(r.penetrate_s);
  tm->set_sphere_steps_per_s(r.sphere_steps_per_s);

  const fitting::PowerFit f = fitting::fit_bernstein(z, p);
  auto* fit = out.mutable_fit();
  if (f.ok) {
    fit->set_k_si(f.k);
    fit->set_n(f.n);
    fit->set_k_ci95_lo_si(f.k_lo);
    fit->set_k_ci95_hi_si(f.k_hi);
    fit->set_n_ci95_lo(f.n_lo);
    fit->set_n_ci95_hi(f.n_hi);
    fit->set_k_se_si(f.k_se);
    fit->set_n_se(f.n_se);
    fit->set_r2(f.r2);
    fit->set_rmse_pa(f.rmse_pa);
    fit->set_z_min_m(f.z_min_m);
    fit->set_z_max_m(f.z_max_m);
    fit->set_points(f.points);
  }  // else points = 0: stored with fit_ok = 0 (the raw curve is kept for a later fit)
  return out;
}

RunOutcome DemJobRunner::run(const v1::JobSpec& job, const RunContext& ctx) {
  RunOutcome o;
  try {
    dem::Config cfg = to_dem_config(job.spec());
    if (job.spec().numerics().threads() == 0) cfg.numerics.threads = ctx.threads;
    dem::Control ctl;
    ctl.cancel = ctx.cancel;
    ctl.progress = ctx.progress;
    dem::BedReuse reuse;
    if (beds_) {
      const spec::BedKeys k = spec::bed_keys(job.spec(), cfg.numerics.threads, dem::engine_version());
      reuse.store = beds_;
      reuse.settled_key = k.settled;
      reuse.precompressed_key = k.precompressed;
      ctl.beds = &reuse;
    }
    const dem::Result r = dem::run_bevameter(cfg, ctl);
    o.result = make_job_result(job.job_key(), r);
    o.kind = RunOutcome::Kind::Done;
  } catch (const dem::Cancelled&) {
    o.kind = RunOutcome::Kind::Cancelled;
  } catch (const dem::Error& e) {
    // Invalid config, time step above the limit, blow-up: the same spec fails the same way.
    o.kind = RunOutcome::Kind::Failed;
    o.error = e.what();
    o.deterministic = true;
  } catch (const std::bad_alloc&) {
    o.kind = RunOutcome::Kind::Failed;
    o.error = "out of memory";
  } catch (const std::exception& e) {
    o.kind = RunOutcome::Kind::Failed;
    o.error = e.what();
  }
  return o;
}

}  // namespace soilsweep::worker
