// `soilsweep export-soil` as a real process: the LIGGGHTS fragment run by the Debian liggghts binary,
// the Chrono SCM law against `soilsweep fit --law bekker` on the soil's curves (round trip), the
// ill-posed and one-plate warnings, the csv table against the stored spec, and the one-line errors on a
// database that stays as it was.
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>

#include "../common/json.hpp"
#include "../common/processes.hpp"
#include "../common/soil_db.hpp"

namespace fs = std::filesystem;

namespace soilsweep::test {
namespace {

class ExportSoilCommand : public ::testing::Test {
 protected:
  Ran run(const std::vector<std::string>& args) { return run_soilsweep(args, dir_.path().string(), 120); }
  // A copy of a shipped study database (never the original: it is opened read-only, but tests write nothing there).
  std::string copy_db(const std::string& name) {
    const std::string to = dir_ / name;
    fs::copy_file(std::string(SOILSWEEP_SOURCE_DIR) + "/data/" + name, to);
    return to;
  }
  // The job id of the first stored result of `path` matching `pred`.
  static std::int64_t job_where(const std::string& path, const std::function<bool(const db::ResultView&)>& pred) {
    auto d = db::Database::open(path, {db::OpenMode::ReadOnly});
    for (const auto& r : db::query_results(d))
      if (pred(r)) return r.job_id;
    return 0;
  }
  TempDir dir_{"export-soil-cli"};
};

// Runs a shell command; {exit status, stdout + stderr}.
std::pair<int, std::string> shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, ""};
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

// The liggghts binary: $SOILSWEEP_LIGGGHTS, else `liggghts` on the PATH (Debian package liggghts,
// deploy/install-deps.sh).
std::string liggghts_binary() {
  if (const char* e = std::getenv("SOILSWEEP_LIGGGHTS")) return e;
  const auto [rc, out] = shell("command -v liggghts");
  return rc == 0 ? out.substr(0, out.find('\n')) : "";
}

// A small complete LIGGGHTS input around the fragment: a box, the fragment, a floor of the geometry's
// atom type, a few particles of the distribution inserted in a column of half-width `half` (m) that
// they fall down and pile up in, integration, 6000 steps.
std::string liggghts_input(const std::string& fragment, int types, bool clumps, double half) {
  std::ostringstream s;
  s << "units si\natom_style granular\natom_modify map array\nboundary f f f\nnewton off\n"
       "communicate single vel yes\nregion domain block -0.5 0.5 -0.5 0.5 0 1.0 units box\n"
       "create_box "
    << types
    << " domain\nneighbor 0.02 bin\nneigh_modify delay 0\n"
       "include "
    << fragment
    << "\ntimestep 5e-5\nfix gravi all gravity 9.81 vector 0 0 -1\n"
       "fix floor all wall/gran model edinburgh tangential history rolling_friction epsd2 primitive type "
    << types << " zplane 0.0\nregion ins block " << -half << " " << half << " " << -half << " " << half << " 0.02 "
    << 2 * half
    << " units box\n"
       "fix ins all insert/pack seed 100003 distributiontemplate soil_pdd insert_every once overlapcheck yes "
       "all_in yes particles_in_region 12 region ins\n"
    << (clumps ? "fix ms all multisphere\n" : "fix integr all nve/sphere\n")
    << "compute nc all contact/atom\ncompute ncs all reduce sum c_nc\n"
       "thermo_style custom step atoms ke c_ncs\nthermo 1000\nrun 6000\n";
  return s.str();
}

// The number fractions the fragment states per template ("# s = .., number fraction F").
std::vector<double> stated_fractions(const std::string& fragment) {
  std::vector<double> v;
  const std::regex re("number fraction (\\S+)");
  for (auto it = std::sregex_iterator(fragment.begin(), fragment.end(), re); it != std::sregex_iterator(); ++it)
    v.push_back(std::stod((*it)[1]));
  return v;
}

TEST_F(ExportSoilCommand, LiggghtsRunsTheFragment) {
  const std::string bin = liggghts_binary();
  ASSERT_FALSE(bin.empty()) << "liggghts not found: install the Debian package liggghts (deploy/install-deps.sh)";
  struct Case {
    std::string db, job, tag;
    int types;
    bool clumps;
    double half;  // of the insertion column, m
  };
  std::vector<Case> cases;
  // An adhesive soil of the paper-coarse grid (f0 = -60 N, EEPA, steel geometry as atom type 2) and a
  // coarse-grained soil (scale 3).
  const std::string pc = copy_db("paper-coarse.db");
  const std::int64_t adhesive = job_where(pc, [](const db::ResultView& r) { return r.pull_off_force_n == -60; });
  ASSERT_GT(adhesive, 0);
  cases.push_back({pc, std::to_string(adhesive), "adhesive", 2, true, 0.15});
  cases.push_back({copy_db("coarse-graining.db"), "1", "coarse-grained", 2, true, 0.2});
  // Single monodisperse spheres with the particles' own material on the geometry: one atom type.
  v1::SimSpec one = tiny_spec(0.08, 1);
  one.mutable_particle()->set_shape(v1::SINGLE_SPHERE);
  one.mutable_particle()->mutable_size()->set_sd(0);
  one.mutable_wall()->set_shear_modulus_pa(5e6);
  one.mutable_wall()->set_poisson_ratio(0.25);
  one.mutable_wall()->set_adhesion_same_as_particles(true);
  const std::string synth = dir_ / "one-type.db";
  store_planted_runs(synth, {{one, bekker_law(0, 1e6, 1, 0.08)}});
  cases.push_back({synth, "1", "one-type", 1, false, 0.04});

  for (const auto& c : cases) {
    SCOPED_TRACE(c.tag);
    const std::string frag = dir_ / (c.tag + ".liggghts");
    const Ran e = run({"export-soil", c.job, "--db", c.db, "--format", "liggghts", "--output", frag});
    ASSERT_EQ(e.status, 0) << e.err;
    const std::string text = read_file(frag);
    ASSERT_NE(text.find("pair_style gran model edinburgh"), std::string::npos);
    EXPECT_NE(text.find("create_box " + std::to_string(c.types)), std::string::npos);
    write_file(dir_ / (c.tag + ".in"), liggghts_input(frag, c.types, c.clumps, c.half));
    const auto [rc, out] = shell("cd " + dir_.path().string() + " && " + bin + " -in " + c.tag + ".in -log none");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_EQ(out.find("ERROR"), std::string::npos) << out;
    EXPECT_NE(out.find("Loop time of"), std::string::npos) << out;
    // LIGGGHTS turns the mass fractions back into number fractions with its Monte-Carlo masses: they
    // are the fragment's (the truncated normal), within the Monte-Carlo error.
    std::vector<double> seen;
    const std::regex pct("number%=(\\S+)%");
    for (auto it = std::sregex_iterator(out.begin(), out.end(), pct); it != std::sregex_iterator(); ++it)
      seen.push_back(std::stod((*it)[1]) / 100);
    const std::vector<double> stated = stated_fractions(text);
    ASSERT_EQ(seen.size(), stated.size()) << out;
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_NEAR(seen[i], stated[i], 0.005) << i;
    // The contact law ran: the grains touch at the end, with a finite kinetic energy.
    std::smatch m;
    const std::regex row("\\n\\s+6000\\s+(\\d+)\\s+(\\S+)\\s+(\\S+)");
    ASSERT_TRUE(std::regex_search(out, m, row)) << out;
    EXPECT_GT(std::stoi(m[1]), 0);
    EXPECT_TRUE(std::isfinite(std::stod(m[2]))) << m[2];
    EXPECT_GT(std::stod(m[3]), 0) << out;
  }
}

// The soil's stored curves as the measured-curve CSV a user would write from the database (db/, not
// the exporter's writer): trial, plate diameter, sinkage and pressure to 17 digits.
std::string curves_csv_from_db(const std::string& path, const std::vector<std::int64_t>& jobs) {
  auto d = db::Database::open(path, {db::OpenMode::ReadOnly});
  std::string t = "trial,plate_diameter_m,sinkage_m,pressure_Pa\n";
  char b[160];
  for (std::int64_t id : jobs) {
    const auto job = db::find_job(d, id);
    for (const auto& p : db::curve(d, id)) {
      std::snprintf(b, sizeof b, "run%lld,%.17g,%.17g,%.17g\n", static_cast<long long>(id), job->diameter_m,
                    p.sinkage_m(), p.pressure_pa());
      t += b;
    }
  }
  return t;
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

TEST_F(ExportSoilCommand, ChronoScmIsTheBekkerFitOfTheSoilsCurves) {
  // One soil on 0.2 and 0.4 m plates, 3 seeds each (+-3 % between seeds, +-5 % scatter from point to
  // point, so that the fit depends on how it weighs the points): a well-posed Bekker soil; and a second
  // soil in the same database that must not take part.
  std::vector<PlantedRun> runs;
  const double f[] = {0.97, 1.0, 1.03};
  for (double d : {0.2, 0.4})
    for (std::uint64_t s = 1; s <= 3; ++s)
      runs.push_back(
          {tiny_spec(d, s), bekker_law(60e3, 0.9e6, 0.85, d, f[s - 1], 0.05, static_cast<double>(s) + 10 * d)});
  v1::SimSpec other = tiny_spec(0.2, 1);
  other.mutable_material()->set_static_friction(0.3);
  runs.push_back({other, bekker_law(0, 3e6, 1.2, 0.2)});
  const std::string dbp = dir_ / "soils.db";
  store_planted_runs(dbp, runs);

  const std::string curves = dir_ / "curves.csv";
  const Ran e = run({"export-soil", "4", "--db", dbp, "--format", "chrono-scm", "--curves", curves});
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_EQ(e.err, "");  // well-posed: no warning
  const Json j = parse_json(e.out);
  ASSERT_TRUE(j.is_object()) << e.out;
  EXPECT_EQ(j["fit"]["law"], "bekker");
  const double kc = j["Bekker_Kc_N_per_m_n1"].get<double>(), kphi = j["Bekker_Kphi_N_per_m_n2"].get<double>(),
               n = j["Bekker_n"].get<double>();
  EXPECT_NEAR(kc / 60e3, 1, 0.05);
  EXPECT_NEAR(kphi / 0.9e6, 1, 0.02);

  // The round trip: fit --law bekker on the curves written from the database, and on the exporter's own
  // --curves file, gives the exported kc, kphi, n.
  const std::string mine = dir_ / "from-db.csv";
  write_file(mine, curves_csv_from_db(dbp, {1, 2, 3, 4, 5, 6}));
  for (const std::string& file : {mine, curves}) {
    SCOPED_TRACE(file);
    const Ran fit = run({"fit", file, "--law", "bekker", "--json"});
    ASSERT_EQ(fit.status, 0) << fit.err;
    const Json fj = parse_json(fit.out);
    ASSERT_TRUE(fj.is_object()) << fit.out;
    EXPECT_FALSE(fj["ill_posed"].get<bool>());
    EXPECT_LT(rel(fj["kc_kN_per_m_n1"].get<double>() * 1e3, kc), 1e-9) << fit.out;
    EXPECT_LT(rel(fj["kphi_kN_per_m_n2"].get<double>() * 1e3, kphi), 1e-9) << fit.out;
    EXPECT_LT(rel(fj["n"].get<double>(), n), 1e-9) << fit.out;
  }
}

TEST_F(ExportSoilCommand, ChronoScmWarnsAndGivesTheBernsteinLawWhenBekkerCannotSeparateThePlates) {
  // paper-coarse: each soil on two plates with one seed: the plate system over two trials has no
  // degrees of freedom left.
  const std::string pc = copy_db("paper-coarse.db");
  const Ran e = run({"export-soil", "1", "--db", pc, "--format", "chrono-scm", "--curves", dir_ / "pc.csv"});
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.err.find("soilsweep: warning: chrono-scm: Bekker fit: "), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("the Bernstein law of the 0.2 m plate is given instead (kc = 0, kphi = k)"), std::string::npos)
      << e.err;
  const Json j = parse_json(e.out);
  ASSERT_TRUE(j.is_object()) << e.out;
  EXPECT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["Bekker_Kc_N_per_m_n1"].get<double>(), 0.0);
  const Ran bern = run({"fit", dir_ / "pc.csv", "--law", "bernstein", "--json"});
  ASSERT_EQ(bern.status, 0) << bern.err;
  const Json bj = parse_json(bern.out);
  ASSERT_TRUE(bj.is_object() && bj["fits"][0]["plate_diameter_m"] == 0.2) << bern.out;
  EXPECT_LT(rel(bj["fits"][0]["k_kN_per_m_n2"].get<double>() * 1e3, j["Bekker_Kphi_N_per_m_n2"].get<double>()), 1e-9);
  EXPECT_LT(rel(bj["fits"][0]["n"].get<double>(), j["Bekker_n"].get<double>()), 1e-9);
  EXPECT_NE(run({"fit", dir_ / "pc.csv", "--law", "bekker"}).status, 0);  // fit says the same

  // Ill-posed (kc < 0: the smaller plate softer, 2 seeds per plate) and one plate, on planted soils.
  std::vector<PlantedRun> runs;
  for (double d : {0.2, 0.4})
    for (std::uint64_t s = 1; s <= 2; ++s)
      runs.push_back({tiny_spec(d, s), bekker_law(-60e3, 0.9e6, 0.8, d, 1 + 0.02 * s)});
  v1::SimSpec single = tiny_spec(0.08, 1);
  single.mutable_material()->set_static_friction(0.2);
  runs.push_back({single, bekker_law(0, 1.2e6, 1.1, 0.08)});
  const std::string dbp = dir_ / "soils.db";
  store_planted_runs(dbp, runs);
  const Ran ill = run({"export-soil", "1", "--db", dbp, "--format", "chrono-scm"});
  ASSERT_EQ(ill.status, 0) << ill.err;
  EXPECT_NE(ill.err.find("Bekker fit: ill-posed: kc < 0"), std::string::npos) << ill.err;
  EXPECT_EQ(parse_json(ill.out)["fit"]["law"], "bernstein");
  const Ran one = run({"export-soil", "5", "--db", dbp, "--format", "chrono-scm"});
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_NE(one.err.find("Bekker needs trials on at least two plate sizes"), std::string::npos) << one.err;
  EXPECT_NEAR(parse_json(one.out)["Bekker_Kphi_N_per_m_n2"].get<double>() / 1.2e6, 1, 1e-6);
}

TEST_F(ExportSoilCommand, CsvListsTheStoredSpecAndFit) {
  const std::string pc = copy_db("paper-coarse.db");
  const std::int64_t id =
      job_where(pc, [](const db::ResultView& r) { return r.pull_off_force_n == -40 && r.diameter_m == 0.4; });
  ASSERT_GT(id, 0);
  const Ran e = run({"export-soil", std::to_string(id), "--db", pc, "--format", "csv"});
  ASSERT_EQ(e.status, 0) << e.err;
  std::map<std::string, std::pair<std::string, std::string>> rows;  // "group/parameter" -> value, unit
  std::map<std::string, int> count;
  std::istringstream in(e.out);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "group,parameter,value,unit");
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (line.back() == ',') f.emplace_back();
    ASSERT_EQ(f.size(), 4u) << line;
    rows[f[0] + "/" + f[1]] = {f[2], f[3]};
    ++count[f[0] + "/" + f[1]];
  }
  for (const auto& [k, c] : count) EXPECT_EQ(c, 1) << k;
  // Against the stored spec and the query of the same job.
  auto d = db::Database::open(pc, {db::OpenMode::ReadOnly});
  const auto job = db::find_job(d, id);
  v1::SimSpec s;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(job->spec_text, &s));
  EXPECT_EQ(std::stod(rows.at("material.eepa/pull_off_force_n").first), -40);
  EXPECT_EQ(rows.at("material.eepa/pull_off_force_n").second, "N");
  EXPECT_EQ(std::stod(rows.at("material/static_friction").first), s.material().static_friction());
  EXPECT_EQ(std::stod(rows.at("bed/precompression_m").first), s.bed().precompression_m());
  EXPECT_EQ(rows.at("bed/precompression_m").second, "m");
  EXPECT_EQ(std::stod(rows.at("particle/sphere_radius_m").first), 0.025);
  EXPECT_EQ(std::stod(rows.at("bevameter/diameter_m").first), 0.4);
  EXPECT_EQ(rows.at("material/contact_law").first, "EEPA");
  EXPECT_EQ(std::stoull(rows.at("numerics/seed").first), s.numerics().seed());
  const Ran q = run({"query", "--db", pc, "--json", "--pull-off", "-40", "--diameter", "0.4"});
  ASSERT_EQ(q.status, 0) << q.err;
  bool found = false;
  for (const Json& r : parse_json_lines(q.out)) {
    if (r["job"] != job->job_key) continue;
    found = true;
    EXPECT_EQ(std::stod(rows.at("fit/k").first), r["k_kN_per_m_n2"].get<double>());
    EXPECT_EQ(rows.at("fit/k").second, "kN/m^(n+2)");
    EXPECT_EQ(std::stod(rows.at("fit/n").first), r["n"].get<double>());
    EXPECT_EQ(std::stod(rows.at("result/porosity").first), r["porosity"].get<double>());
    EXPECT_EQ(rows.at("job/engine_version").first, r["engine_version"]);
  }
  EXPECT_TRUE(found) << q.out;
  EXPECT_EQ(rows.at("job/key").first, job->job_key);
}

TEST_F(ExportSoilCommand, ErrorsAreOneLineAndTheDatabaseStaysAsItWas) {
  const std::string pc = copy_db("paper-coarse.db");
  const std::string before = read_file(pc);
  struct Case {
    std::vector<std::string> args;
    int status;
    std::string says;
  };
  const std::vector<Case> cases{
      {{"export-soil", "99999", "--db", pc, "--format", "csv"},
       1,
       "JOB 99999: no stored result with this job id or job key"},
      {{"export-soil", "nonsense", "--db", pc, "--format", "liggghts"}, 1, "JOB nonsense: no stored result"},
      {{"export-soil", "1", "--db", dir_ / "missing.db", "--format", "csv"},
       1,
       "--db " + (dir_ / "missing.db") + ": no such database file"},
      {{"export-soil", "1", "--db", pc, "--format", "edem"}, 1, "--format edem: expected liggghts, chrono-scm or csv"},
      {{"export-soil", "1", "--db", pc, "--format", "csv", "--curves", dir_ / "c.csv"}, 1, "--curves"},
      {{"export-soil", "1", "--db", pc, "--format", "csv", "--output", dir_ / "no/such/dir.csv"}, 1, "--output"},
      {{"export-soil", "--db", pc, "--format", "csv"}, 2, "job is required"},
      {{"export-soil", "1", "--format", "csv"}, 2, "--db is required"},
      {{"export-soil", "1", "--db", pc, "--format", "csv", "--bogus"}, 2, "--bogus"},
  };
  for (const auto& c : cases) {
    const Ran r = run(c.args);
    EXPECT_EQ(r.status, c.status) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << c.says;
    if (c.status == 1) {
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
  }
  for (const std::string format : {"liggghts", "chrono-scm", "csv"})
    EXPECT_EQ(run({"export-soil", "1", "--db", pc, "--format", format}).status, 0) << format;
  EXPECT_EQ(read_file(pc), before);  // opened read-only: not a byte changed
  if (fs::exists(pc + "-wal")) {
    EXPECT_EQ(fs::file_size(pc + "-wal"), 0u);
  }
  EXPECT_FALSE(fs::exists(dir_ / "c.csv"));
}

}  // namespace
}  // namespace soilsweep::test
