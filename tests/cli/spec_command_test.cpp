// The CLI's spec commands as a user runs them: exit codes and one-line errors naming the field.
#include <gtest/gtest.h>

#include <regex>

#include "soilsweep/dem/engine.hpp"
#include "soilsweep/scheduler/expand.hpp"
#include "../common/test_util.hpp"

namespace soilsweep {
namespace {

const std::string kBin = SOILSWEEP_BIN;

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Cli, VersionAndHelpListCommands) {
  std::string out;
  EXPECT_EQ(test::run(kBin + " --version", &out), 0);
  EXPECT_NE(out.find("soilsweep " SOILSWEEP_VERSION), std::string::npos) << out;
  EXPECT_EQ(test::run(kBin + " --help", &out), 0);
  // CLI11 lists each subcommand on its own line, indented, name first ("soilsweep" in the first
  // line must not count as "sweep").
  for (const char* sub : {"spec", "sweep", "run", "verify", "scheduler", "worker", "query", "diagnose"})
    EXPECT_TRUE(std::regex_search(out, std::regex(std::string("\n +") + sub + " "))) << sub << " not listed\n" << out;
}

TEST(Cli, SweepExpandPaperReports288) {
  std::string out;
  ASSERT_EQ(test::run(kBin + " sweep expand " SOILSWEEP_SOURCE_DIR "/sweeps/paper.textproto", &out), 0) << out;
  EXPECT_NE(out.find("288 jobs"), std::string::npos) << out;
  EXPECT_NE(out.find("4 material.static_friction x 4 material.eepa.pull_off_force_n x 9 bed.precompression_m x 2 "
                     "bevameter.diameter_m"),
            std::string::npos)
      << out;
}

TEST(Cli, SweepExpandPrintsTheKeysTheSchedulerStores) {
  // The scheduler keys jobs with the DEM engine's version (results of another engine are not
  // reused); `sweep expand --keys` must print those keys, not ones made with the program version.
  const std::string file = SOILSWEEP_SOURCE_DIR "/sweeps/quick.textproto";
  const auto jobs = scheduler::expand_sweep_file(file, dem::engine_version());
  ASSERT_FALSE(jobs.empty());
  std::string out;
  ASSERT_EQ(test::run(kBin + " sweep expand " + file + " --keys --show 2", &out), 0) << out;
  EXPECT_NE(out.find(jobs[0].job_key()), std::string::npos) << out;
  EXPECT_NE(out.find(jobs[1].job_key()), std::string::npos) << out;
}

TEST(Cli, SpecShowAppliesSet) {
  std::string out;
  ASSERT_EQ(test::run(kBin + " spec show tiny --set material.static_friction=0.33", &out), 0) << out;
  EXPECT_NE(out.find("static_friction: 0.33"), std::string::npos) << out;
}

TEST(Cli, BadSetExitsNonZeroWithOneLine) {
  std::string out;
  EXPECT_EQ(test::run(kBin + " spec show tiny --set bevameter.diameter_m=-0.1", &out), 1);
  EXPECT_EQ(lines(out), 1) << out;
  EXPECT_NE(out.find("field 'bevameter.diameter_m'"), std::string::npos) << out;
  EXPECT_EQ(test::run(kBin + " spec show tiny --set bevameter.diamter_m=0.1", &out), 1);
  EXPECT_NE(out.find("'bevameter.diamter_m'"), std::string::npos) << out;
  EXPECT_EQ(lines(out), 1) << out;
}

TEST(Cli, ValidateFilesOfBothKinds) {
  test::TempDir d;
  std::string out;
  EXPECT_EQ(test::run(kBin + " spec validate " SOILSWEEP_SOURCE_DIR "/presets/paper.textproto", &out), 0) << out;
  EXPECT_EQ(test::run(kBin + " spec validate " SOILSWEEP_SOURCE_DIR "/sweeps/paper.textproto", &out), 0) << out;
  EXPECT_NE(out.find("288 jobs"), std::string::npos) << out;
  auto bad = d.file("bad.textproto", "name: 'x'\nbed {\n  box_length_x_m: 1\n  top_layer_height_m: \n}\n");
  EXPECT_EQ(test::run(kBin + " spec validate " + bad, &out), 1);
  EXPECT_NE(out.find(bad + ": line 5"), std::string::npos) << out;
  EXPECT_EQ(lines(out), 1) << out;
}

}  // namespace
}  // namespace soilsweep
