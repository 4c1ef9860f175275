// `soilsweep diagnose` as a user runs it: synthetic measured files with a hidden effect, the JSON
// schema (one entry per catalogue effect), the Markdown report, and one-line user errors.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "../common/json.hpp"
#include "../common/synth.hpp"

namespace soilsweep::diagnose_test {
namespace {

namespace fs = std::filesystem;

struct CmdResult {
  int code = -1;
  std::string out, err;
};

CmdResult run(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("soilsweep-diag-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string err_file = (dir / "stderr.txt").string();
  const std::string cmd = std::string(SOILSWEEP_BIN) + " diagnose " + args + " 2>" + err_file;
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("soilsweep-diag-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

// The verdict column ("DETECTED", "not detected", "not evaluable") of the text line that starts
// with the effect's id; empty when no line does.
std::string text_verdict(const std::string& text, const std::string& id) {
  std::istringstream in(text);
  std::string line;
  const std::regex re("^" + id + " +(DETECTED|not detected|not evaluable)( |$)");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, re)) return m[1];
  return "";
}

using test::Json;

TEST(DiagnoseCli, JsonNamesThePlantedOffsetWithItsValue) {
  SynthOptions o;
  o.plant = Plant::seating_offset;
  const Synth s = make_synthetic(o, 42);
  const auto csv = temp_file("offset.csv");
  write_csv(s, csv.string());
  const CmdResult r = run(csv.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = test::parse_json(r.out);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  for (const auto& id : fitting::diagnose::effect_ids()) {
    const Json* e = test::effect_of(j, id);
    ASSERT_NE(e, nullptr) << "no entry for " << id << " in\n" << r.out;
    EXPECT_TRUE(e->contains("detected") && (*e)["detected"].is_boolean()) << id << " lacks detected";
    EXPECT_TRUE(e->contains("evidence") && (*e)["evidence"].is_object()) << id << " lacks evidence";
    EXPECT_TRUE(e->contains("parameters") && (*e)["parameters"].is_object()) << id << " lacks parameters";
    EXPECT_TRUE(e->contains("cause")) << id << " lacks cause";
    EXPECT_TRUE(e->contains("extension")) << id << " lacks extension";
    EXPECT_EQ(test::effect_count(j, id), 1) << id << " listed twice";
    const bool detected = e->value("detected", false);
    EXPECT_EQ(detected, id == "seating_offset") << id;
  }
  const Json* b = test::effect_of(j, "seating_offset");
  ASSERT_NE(b, nullptr);
  const Json offset = (*b)["parameters"].value("offset_mm", Json());
  ASSERT_TRUE(offset.is_object() && offset.value("value", Json()).is_number() && offset.contains("ci95")) << *b;
  EXPECT_NEAR(offset["value"].get<double>(), 1e3 * s.offset_m, 0.5);
  EXPECT_EQ(j["simulation"].value("evaluated", true), false);
  EXPECT_EQ(j["gain"].value("evaluated", true), false);
  EXPECT_TRUE(j.contains("schema"));
  const Json* ps = test::effect_of(j, "particle_scale");
  ASSERT_NE(ps, nullptr);
  EXPECT_EQ((*ps)["evidence"].value("status", "").rfind("not evaluable: needs", 0), 0u) << *ps;
}

TEST(DiagnoseCli, ReportAndTextForTwoFiles) {
  SynthOptions o;
  o.plant = Plant::layered_bed;
  o.diameters_m = {0.04};
  const Synth a = make_synthetic(o, 5);
  o.diameters_m = {0.08};
  const Synth b = make_synthetic(o, 6);
  const auto fa = temp_file("a.csv"), fb = temp_file("b.csv"), md = temp_file("report.md");
  write_csv(a, fa.string());
  write_csv(b, fb.string());
  const CmdResult r = run(fa.string() + " " + fb.string() + " --report " + md.string());
  ASSERT_EQ(r.code, 0) << r.err;
  // The text lists every effect, detected or not: read the verdict on each effect's own line.
  EXPECT_EQ(text_verdict(r.out, "layered_bed"), "DETECTED") << r.out;
  for (const char* other : {"seating_offset", "depth_gradient", "outliers"})
    EXPECT_EQ(text_verdict(r.out, other), "not detected") << other << "\n" << r.out;
  EXPECT_EQ(text_verdict(r.out, "unload_reload"), "not evaluable") << r.out;  // no cycles in the data
  std::ifstream in(md);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("# soilsweep diagnosis"), std::string::npos);
  EXPECT_NE(ss.str().find("| `layered_bed` | **yes**"), std::string::npos) << ss.str();
}

TEST(DiagnoseCli, MalformedFileGivesOneLineWithItsLine) {
  const auto csv = temp_file("bad.csv");
  {
    std::ofstream out(csv);
    out << "trial,plate_diameter_m,sinkage_mm,pressure_kPa\nA,0.04,1.0,2.0\nA,0.04,abc,3.0\n";
  }
  const CmdResult r = run(csv.string());
  EXPECT_NE(r.code, 0);
  // file:line: the bad value is on line 3 (the temporary path may hold any digit)
  EXPECT_NE(r.err.find(csv.string() + ":3: field 'sinkage_mm'"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(DiagnoseCli, ExtendNeedsADatabase) {
  SynthOptions o;
  const Synth s = make_synthetic(o, 3);
  const auto csv = temp_file("clean.csv");
  write_csv(s, csv.string());
  const CmdResult r = run(csv.string() + " --extend local");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace soilsweep::diagnose_test
