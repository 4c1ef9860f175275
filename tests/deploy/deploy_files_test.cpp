// deploy/ read as its engines would (check_deploy.py: bash -n, YAML parse, cross-references, one
// binary path, systemd hardening and systemd-analyze verify, flags against `soilsweep CMD --help`),
// and the key scripts run for real against the built binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "deploy_util.hpp"
#include "soilsweep/scheduler/curve_auth.hpp"
#include "soilsweep/transport/curve_keys.hpp"

namespace soilsweep::test {
namespace {

namespace curve = transport::curve;

void check(const std::string& what, const std::string& extra = "") {
  std::string out;
  const int rc = run("python3 " + kSource + "/tests/deploy/check_deploy.py " + kSource + " " + what + " " + extra, &out);
  EXPECT_EQ(rc, 0) << out;
}

TEST(DeployFiles, EveryScriptPassesBashN) { check("bash"); }
TEST(DeployFiles, EveryManifestParsesAndReferencesAgree) { check("yaml"); }
TEST(DeployFiles, OneBinaryPathAndContainerUsesInstallDeps) { check("paths"); }
TEST(DeployFiles, SystemdUnitsAreHardenedAndVerify) { check("systemd"); }
TEST(DeployFiles, EveryFlagUsedIsAnOptionOfItsCommand) { check("flags", kBin); }

TEST(DeployScripts, SlurmMakeKeysBuildsAnAllowList) {
  TempDir dir;
  const std::string keys = dir / "keys";
  std::string out;
  ASSERT_EQ(run("bash " + kSource + "/deploy/slurm/make-keys.sh " + keys + " " + kBin, &out), 0) << out;
  EXPECT_EQ(curve::file_mode(keys) & 077, 0) << "key directory readable by others";
  std::set<std::string> allowed;
  for (const auto& [key, name] : scheduler::load_allow_list(keys + "/allow")) allowed.insert(key);
  for (const char* peer : {"worker", "client"}) {
    const auto kp = curve::load_secret_key(keys + "/" + peer + ".key_secret");
    EXPECT_EQ(curve::file_mode(keys + "/" + peer + ".key_secret"), 0600);
    EXPECT_TRUE(allowed.count(kp.public_z85)) << peer << " key not in the allow-list";
  }
  const auto sched = curve::load_secret_key(keys + "/scheduler.key_secret");
  EXPECT_FALSE(allowed.count(sched.public_z85));
  EXPECT_EQ(allowed.size(), 2u);
  // Re-running keeps the keys (a deployment's workers keep working).
  ASSERT_EQ(run("bash " + kSource + "/deploy/slurm/make-keys.sh " + keys + " " + kBin, &out), 0) << out;
  EXPECT_EQ(curve::load_secret_key(keys + "/scheduler.key_secret").secret_z85, sched.secret_z85);
}

TEST(DeployScripts, KubernetesSecretsCarryLoadableKeys) {
  TempDir dir;
  const std::string keys = dir / "keys";
  std::string out;
  ASSERT_EQ(run("bash " + kSource + "/deploy/k8s/make-secrets.sh " + keys + " " + (dir / "s.yaml") + " " + kBin, &out),
            0)
      << out;
  // Unpack each Secret as the kubelet would mount it (one file per data key), then load the keys.
  const std::string unpack = R"(python3 -c '
import base64, os, sys, yaml
for d in yaml.safe_load_all(open(sys.argv[1])):
    if not d: continue
    assert d["kind"] == "Secret", d["kind"]
    os.makedirs(os.path.join(sys.argv[2], d["metadata"]["name"]))
    for k, v in d["data"].items():
        open(os.path.join(sys.argv[2], d["metadata"]["name"], k), "wb").write(base64.b64decode(v))
' )";
  ASSERT_EQ(run(unpack + (dir / "s.yaml") + " " + (dir / "mnt"), &out), 0) << out;
  const std::string mnt = dir / "mnt";
  const auto sched = curve::load_secret_key(mnt + "/soilsweep-scheduler-keys/scheduler.key_secret");
  EXPECT_EQ(curve::load_public_key(mnt + "/soilsweep-worker-keys/scheduler.key"), sched.public_z85);
  const auto allow = scheduler::load_allow_list(mnt + "/soilsweep-allow");
  EXPECT_EQ(allow.size(), 2u);
  const auto worker = curve::load_secret_key(mnt + "/soilsweep-worker-keys/worker.key_secret");
  const auto probe = curve::load_secret_key(mnt + "/soilsweep-scheduler-keys/client.key_secret");
  EXPECT_TRUE(allow.count(worker.public_z85));
  EXPECT_TRUE(allow.count(probe.public_z85));
  EXPECT_FALSE(std::filesystem::exists(mnt + "/soilsweep-worker-keys/client.key_secret"))
      << "workers need not hold the client key";
}

}  // namespace
}  // namespace soilsweep::test
