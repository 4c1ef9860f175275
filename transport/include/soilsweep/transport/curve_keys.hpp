#pragma once
// CurveZMQ key files and socket options, shared by the scheduler, the worker and the clients.
//
// In transport/ (docs/DESIGN.md), not in scheduler/ or worker/: both sides of the connection use it,
// and neither may depend on the other. Header-only, and it depends on nothing but libzmq/cppzmq and
// the standard library. CMake publishes it through the INTERFACE target `soilsweep_transport`
// (transport/CMakeLists.txt); scheduler/, worker/ and cli/ link that.
//
// Key files (written by `soilsweep keygen PREFIX`), in the text form of CZMQ's zcert so the usual
// ZeroMQ tools read them too:
//   PREFIX.key         public key, mode 0644: one line `public-key = "<40 Z85 chars>"`
//   PREFIX.key_secret  key pair,   mode 0600: `public-key = "..."` and `secret-key = "..."`
// A public-key file may also hold the 40 Z85 characters alone (handy for Kubernetes Secrets).
// Lines starting with '#' are comments.
#include <sys/stat.h>
#include <zmq.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <zmq.hpp>

namespace soilsweep::transport::curve {

// A key file that is missing, unreadable, malformed, or whose halves do not belong together.
class KeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kZ85KeyLen = 40;  // a 32-byte CURVE key in Z85
inline constexpr const char* kPublicSuffix = ".key";
inline constexpr const char* kSecretSuffix = ".key_secret";
inline constexpr const char* kZapDomain = "soilsweep";

struct KeyPair {
  std::string public_z85;
  std::string secret_z85;
};

// True when `z85` is 40 Z85 characters that decode to 32 bytes.
inline bool valid_z85_key(const std::string& z85) {
  if (z85.size() != kZ85KeyLen) return false;
  unsigned char raw[32];
  return zmq_z85_decode(raw, z85.c_str()) != nullptr;
}

inline KeyPair generate_keypair() {
  char pub[kZ85KeyLen + 1];
  char sec[kZ85KeyLen + 1];
  if (zmq_curve_keypair(pub, sec) != 0)
    throw KeyError(std::string("zmq_curve_keypair failed (libzmq built without CURVE?): ") + zmq_strerror(errno));
  return {pub, sec};
}

// The public key that belongs to a secret key.
inline std::string public_of(const std::string& secret_z85) {
  char pub[kZ85KeyLen + 1];
  if (zmq_curve_public(pub, secret_z85.c_str()) != 0) throw KeyError("not a valid CURVE secret key");
  return pub;
}

namespace detail {
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw KeyError(path + ": cannot read key file: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Value of `name = "..."` in a zcert-style file; empty when absent. Throws on a malformed value.
inline std::string field(const std::string& text, const std::string& name, const std::string& path) {
  std::istringstream lines(text);
  std::string line;
  int lineno = 0;
  while (std::getline(lines, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.compare(first, name.size(), name) != 0) continue;
    const auto q1 = line.find('"', first + name.size());
    const auto q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
    const std::string value = q2 == std::string::npos ? "" : line.substr(q1 + 1, q2 - q1 - 1);
    if (!valid_z85_key(value))
      throw KeyError(path + ":" + std::to_string(lineno) + ": " + name + " must be \"<40 Z85 characters>\"");
    return value;
  }
  return "";
}
}  // namespace detail

// A public key from a `.key` file (zcert form, or the 40 Z85 characters alone on one line).
inline std::string load_public_key(const std::string& path) {
  const std::string text = detail::read_file(path);
  std::string key = detail::field(text, "public-key", path);
  if (!key.empty()) return key;
  std::string bare = text;
  while (!bare.empty() && (bare.back() == '\n' || bare.back() == '\r' || bare.back() == ' ')) bare.pop_back();
  if (valid_z85_key(bare)) return bare;
  throw KeyError(path + ": no public-key = \"...\" line (expected a file written by 'soilsweep keygen')");
}

// The key pair from a `.key_secret` file. The public key is derived from the secret one and, when the
// file names one too, checked against it.
inline KeyPair load_secret_key(const std::string& path) {
  const std::string text = detail::read_file(path);
  const std::string secret = detail::field(text, "secret-key", path);
  if (secret.empty())
    throw KeyError(path + ": no secret-key = \"...\" line (expected a .key_secret file written by 'soilsweep keygen')");
  KeyPair kp{public_of(secret), secret};
  const std::string stated = detail::field(text, "public-key", path);
  if (!stated.empty() && stated != kp.public_z85)
    throw KeyError(path + ": public-key does not belong to secret-key");
  return kp;
}

inline std::string public_file_text(const KeyPair& kp) {
  return "#   soilsweep CURVE public key (give to the scheduler's allow-list directory)\n"
         "curve\n    public-key = \"" +
         kp.public_z85 + "\"\n";
}

inline std::string secret_file_text(const KeyPair& kp) {
  return "#   soilsweep CURVE secret key: keep private (mode 0600)\n"
         "curve\n    public-key = \"" +
         kp.public_z85 + "\"\n    secret-key = \"" + kp.secret_z85 + "\"\n";
}

// Server side (the scheduler's ROUTER sockets). A CurveAuthenticator (scheduler/curve_auth.hpp) must already be
// running in the socket's context: libzmq accepts every CURVE client when no ZAP handler is bound.
inline void apply_server(zmq::socket_ref s, const KeyPair& own) {
  const int on = 1;
  s.set(zmq::sockopt::curve_server, on);
  s.set(zmq::sockopt::curve_secretkey, own.secret_z85);
  s.set(zmq::sockopt::zap_domain, kZapDomain);
}

// Client side (worker DEALER, submit/status/cancel/health DEALER).
inline void apply_client(zmq::socket_ref s, const KeyPair& own, const std::string& server_public_z85) {
  s.set(zmq::sockopt::curve_serverkey, server_public_z85);
  s.set(zmq::sockopt::curve_publickey, own.public_z85);
  s.set(zmq::sockopt::curve_secretkey, own.secret_z85);
}

// What a client command or the worker was given on its command line (--curve-secret,
// --curve-server-key). Both empty: plain (NULL mechanism) sockets.
struct ClientKeyFiles {
  std::string secret_file;
  std::string server_key_file;
  bool enabled() const { return !secret_file.empty() || !server_key_file.empty(); }
};

struct ClientKeys {
  bool enabled = false;
  KeyPair own;
  std::string server_public_z85;
};

// Loads both files (or neither). Throws KeyError naming the file and what is wrong.
inline ClientKeys load_client_keys(const ClientKeyFiles& f) {
  ClientKeys k;
  if (!f.enabled()) return k;
  if (f.secret_file.empty()) throw KeyError("--curve-server-key needs --curve-secret FILE too");
  if (f.server_key_file.empty()) throw KeyError("--curve-secret needs --curve-server-key FILE too");
  k.enabled = true;
  k.own = load_secret_key(f.secret_file);
  k.server_public_z85 = load_public_key(f.server_key_file);
  return k;
}

inline void apply_client(zmq::socket_ref s, const ClientKeys& k) {
  if (k.enabled) apply_client(s, k.own, k.server_public_z85);
}

// Mode bits of a file (for the 0600 checks); -1 when it cannot be stat'ed.
inline int file_mode(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1;
  return static_cast<int>(st.st_mode & 07777);
}

}  // namespace soilsweep::transport::curve
