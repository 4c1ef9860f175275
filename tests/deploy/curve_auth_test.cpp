// The ZAP handler and key files against real ZeroMQ sockets over TCP on loopback: an allowed key gets
// through, an unknown key, an unkeyed peer and a peer that trusts the wrong server key do not; the
// allow-list is re-read per connection; key files parse strictly; keygen writes 0600 secrets.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "deploy_util.hpp"
#include "soilsweep/scheduler/curve_auth.hpp"
#include "soilsweep/transport/curve_keys.hpp"

namespace soilsweep::test {
namespace {

namespace curve = transport::curve;
using namespace std::chrono_literals;

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

void write_pair(const std::string& prefix, const curve::KeyPair& kp) {
  write(prefix + curve::kPublicSuffix, curve::public_file_text(kp));
  write(prefix + curve::kSecretSuffix, curve::secret_file_text(kp));
}

// A CURVE ROUTER on 127.0.0.2 guarded by the handler, as the scheduler sets it up.
struct Server {
  explicit Server(const std::string& allow_dir)
      : server_keys(curve::generate_keypair()), auth(ctx, allow_dir), router(ctx, zmq::socket_type::router) {
    curve::apply_server(router, server_keys);
    router.set(zmq::sockopt::linger, 0);
    router.bind("tcp://127.0.0.2:*");
    endpoint = router.get(zmq::sockopt::last_endpoint);
  }
  // The next message from any peer within `timeout`: {routing id, payload, User-Id}; empty if none.
  std::vector<std::string> receive(std::chrono::milliseconds timeout) {
    zmq::pollitem_t it{router.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&it, 1, timeout) <= 0) return {};
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(router, std::back_inserter(parts))) return {};
    const char* user = parts.back().gets("User-Id");
    return {parts.front().to_string(), parts.back().to_string(), user ? user : ""};
  }
  zmq::context_t ctx;
  curve::KeyPair server_keys;
  scheduler::CurveAuthenticator auth;
  zmq::socket_t router;
  std::string endpoint;
};

// A DEALER that connects from 127.0.0.3 and sends one frame.
std::unique_ptr<zmq::socket_t> client(zmq::context_t& ctx, const std::string& endpoint, const curve::KeyPair* own,
                                      const std::string& server_public, const std::string& text) {
  auto s = std::make_unique<zmq::socket_t>(ctx, zmq::socket_type::dealer);
  s->set(zmq::sockopt::linger, 0);
  if (own) curve::apply_client(*s, *own, server_public);
  const std::string port = endpoint.substr(endpoint.rfind(':') + 1);
  s->connect("tcp://127.0.0.3:0;127.0.0.2:" + port);
  s->send(zmq::buffer(text), zmq::send_flags::dontwait);
  return s;
}

TEST(CurveAuth, AdmitsOnlyAllowListedKeys) {
  TempDir dir;
  const std::string allow = dir / "allow";
  std::filesystem::create_directory(allow);
  const auto good = curve::generate_keypair();
  const auto bad = curve::generate_keypair();
  write(allow + "/node1-worker.key", curve::public_file_text(good));
  Server srv(allow);
  zmq::context_t cctx;

  auto c1 = client(cctx, srv.endpoint, &good, srv.server_keys.public_z85, "from-good");
  auto got = srv.receive(3000ms);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1], "from-good");
  EXPECT_EQ(got[2], "node1-worker");  // User-Id = key file name
  EXPECT_EQ(srv.auth.accepted(), 1u);

  auto c2 = client(cctx, srv.endpoint, &bad, srv.server_keys.public_z85, "from-bad");
  EXPECT_TRUE(eventually([&] { return srv.auth.refused() >= 1; }, 3000ms));
  auto c3 = client(cctx, srv.endpoint, nullptr, "", "from-plain");  // NULL mechanism: no handshake
  // A client that trusts another server key: the handshake fails on the client side.
  const auto impostor = curve::generate_keypair();
  auto c4 = client(cctx, srv.endpoint, &good, impostor.public_z85, "from-confused");
  EXPECT_TRUE(srv.receive(1500ms).empty()) << "a refused peer's message was delivered";
  EXPECT_EQ(srv.auth.accepted(), 1u);
}

TEST(CurveAuth, AllowListIsReadPerConnection) {
  TempDir dir;
  const std::string allow = dir / "allow";
  std::filesystem::create_directory(allow);
  const auto late = curve::generate_keypair();
  Server srv(allow);
  zmq::context_t cctx;
  {
    auto c = client(cctx, srv.endpoint, &late, srv.server_keys.public_z85, "too-early");
    EXPECT_TRUE(eventually([&] { return srv.auth.refused() >= 1; }, 3000ms));
    EXPECT_TRUE(srv.receive(300ms).empty());
  }
  write(allow + "/late.key", late.public_z85 + "\n");  // bare Z85 form (as from a Kubernetes Secret)
  auto c = client(cctx, srv.endpoint, &late, srv.server_keys.public_z85, "now-allowed");
  auto got = srv.receive(5000ms);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1], "now-allowed");
}

TEST(CurveAuth, AllowListSkipsSecretsAndBadFiles) {
  TempDir dir;
  const auto a = curve::generate_keypair();
  const auto b = curve::generate_keypair();
  write_pair(dir / "a", a);  // a.key and a.key_secret
  write(dir / "broken.key", "public-key = \"tooshort\"\n");
  write(dir / "notes.txt", curve::public_file_text(b));  // not *.key
  write(dir / ".hidden.key", curve::public_file_text(b));
  const auto keys = scheduler::load_allow_list(dir.path());
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys.begin()->first, a.public_z85);
  EXPECT_EQ(keys.begin()->second, "a");
  EXPECT_THROW(scheduler::load_allow_list(dir / "missing"), curve::KeyError);
  zmq::context_t ctx;
  EXPECT_THROW(scheduler::CurveAuthenticator(ctx, dir / "missing"), curve::KeyError);
}

TEST(CurveKeys, FilesRoundTripAndFailClearly) {
  TempDir dir;
  const auto kp = curve::generate_keypair();
  write_pair(dir / "k", kp);
  const auto loaded = curve::load_secret_key(dir / "k.key_secret");
  EXPECT_EQ(loaded.public_z85, kp.public_z85);
  EXPECT_EQ(loaded.secret_z85, kp.secret_z85);
  EXPECT_EQ(curve::load_public_key(dir / "k.key"), kp.public_z85);

  const auto other = curve::generate_keypair();
  write(dir / "mixed.key_secret", "public-key = \"" + other.public_z85 + "\"\nsecret-key = \"" + kp.secret_z85 + "\"\n");
  EXPECT_THROW(curve::load_secret_key(dir / "mixed.key_secret"), curve::KeyError);
  try {
    write(dir / "bad.key_secret", "# c\nsecret-key = \"abc\"\n");
    curve::load_secret_key(dir / "bad.key_secret");
    ADD_FAILURE() << "a malformed secret key was accepted";
  } catch (const curve::KeyError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.key_secret:2: secret-key"), std::string::npos) << e.what();
  }
  EXPECT_THROW(curve::load_secret_key(dir / "k.key"), curve::KeyError);  // public file has no secret
  EXPECT_THROW(curve::load_public_key(dir / "nope.key"), curve::KeyError);
  EXPECT_THROW(curve::load_client_keys({dir / "k.key_secret", ""}), curve::KeyError);
  EXPECT_FALSE(curve::load_client_keys({}).enabled);
}

TEST(CurveKeys, LoopbackRule) {
  using scheduler::is_loopback_endpoint;
  EXPECT_TRUE(is_loopback_endpoint("tcp://127.0.0.1:5555"));
  EXPECT_TRUE(is_loopback_endpoint("tcp://127.3.2.1:5555"));
  EXPECT_TRUE(is_loopback_endpoint("tcp://localhost:5555"));
  EXPECT_TRUE(is_loopback_endpoint("tcp://[::1]:5555"));
  EXPECT_TRUE(is_loopback_endpoint("ipc:///tmp/s.sock"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://*:5555"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://0.0.0.0:5555"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://10.0.0.7:5555"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://127.0.0.1.evil:5555"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://eth0:5555"));
  EXPECT_EQ(scheduler::loopback_only("tcp://*:5555"), "tcp://127.0.0.1:5555");
  EXPECT_EQ(scheduler::loopback_only("tcp://0.0.0.0:*"), "tcp://127.0.0.1:*");
  EXPECT_EQ(scheduler::loopback_only("tcp://127.0.0.4:7000"), "tcp://127.0.0.4:7000");
}

TEST(KeygenCommand, WritesPairWithSecretModes) {
  TempDir dir;
  std::string out;
  ASSERT_EQ(run("umask 000; " + kBin + " keygen " + (dir / "w1"), &out), 0) << out;
  EXPECT_EQ(curve::file_mode(dir / "w1.key_secret"), 0600);
  EXPECT_EQ(curve::file_mode(dir / "w1.key"), 0644);
  const auto kp = curve::load_secret_key(dir / "w1.key_secret");
  EXPECT_EQ(curve::load_public_key(dir / "w1.key"), kp.public_z85);
  EXPECT_NE(out.find(kp.public_z85), std::string::npos);
  EXPECT_EQ(curve::public_of(kp.secret_z85), kp.public_z85);

  EXPECT_NE(run(kBin + " keygen " + (dir / "w1"), &out), 0) << "overwrote an existing key without --force";
  EXPECT_NE(out.find("exists"), std::string::npos) << out;
  EXPECT_EQ(curve::load_secret_key(dir / "w1.key_secret").secret_z85, kp.secret_z85);
  ASSERT_EQ(run(kBin + " keygen --force " + (dir / "w1"), &out), 0) << out;
  EXPECT_NE(curve::load_secret_key(dir / "w1.key_secret").secret_z85, kp.secret_z85);
  EXPECT_EQ(curve::file_mode(dir / "w1.key_secret"), 0600);
  EXPECT_NE(run(kBin + " keygen " + (dir / "no/such/dir/k"), &out), 0);
}

}  // namespace
}  // namespace soilsweep::test
