#pragma once
// Transport security of the scheduler: a ZAP handler (ZeroMQ RFC 27) that admits a CURVE peer only
// when its public key is in an allow-list directory, and the loopback-only rule for unkeyed setups.
//
// Usage, in this order (libzmq admits every CURVE client while no handler is bound):
//   zmq::context_t ctx;
//   CurveAuthenticator auth(ctx, "/etc/soilsweep/allow");   // binds inproc://zeromq.zap.01 now
//   zmq::socket_t router(ctx, zmq::socket_type::router);
//   curve::apply_server(router, curve::load_secret_key("scheduler.key_secret"));
//   router.bind(...);
#include <atomic>
#include <cstdint>
#include <chrono>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "soilsweep/scheduler/curve_keys.hpp"

namespace soilsweep::scheduler {

// Public key (Z85) -> name (the file name without `.key`) of every `*.key` file directly in `dir`.
// Files that do not parse are logged and skipped; `*.key_secret` files are ignored (and logged: a
// secret does not belong there). Throws curve::KeyError when `dir` is not a readable directory.
std::map<std::string, std::string> load_allow_list(const std::string& dir);

class CurveAuthenticator {
 public:
  // Binds the ZAP endpoint in `ctx` before returning, then answers requests on its own thread.
  // The directory is re-read on each handshake (handshakes happen once per connection), so keys
  // added or removed take effect for the next connection without a restart. An accepted peer's
  // User-Id (zmq message property) is the key's name. Refusals are logged at warn, at most once a
  // minute per key (a refused peer keeps reconnecting).
  // Throws curve::KeyError when `allow_dir` is not a readable directory.
  CurveAuthenticator(zmq::context_t& ctx, std::string allow_dir);
  ~CurveAuthenticator();  // stops the thread and closes the ZAP socket
  CurveAuthenticator(const CurveAuthenticator&) = delete;
  CurveAuthenticator& operator=(const CurveAuthenticator&) = delete;

  std::uint64_t accepted() const { return accepted_.load(); }
  std::uint64_t refused() const { return refused_.load(); }
  const std::string& allow_dir() const { return dir_; }

 private:
  void run();
  void answer(zmq::socket_t& zap);

  struct RefusalLog {
    std::chrono::steady_clock::time_point last;
    std::uint64_t since_last = 0;
  };
  std::string dir_;
  zmq::socket_t zap_;
  std::map<std::string, RefusalLog> refusal_log_;  // key or mechanism -> rate limit of the warning
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::thread thread_;
};

// Transport security of a server's bound sockets, called after they are created and before they bind.
// With both files: CURVE on every socket (the secret key from `secret_file`) and a running ZAP handler
// for `allow_dir`, returned (keep it alive as long as the sockets). With neither: rewrites every
// endpoint to loopback (loopback_only, logged) and returns null. One without the other, or a bad file:
// throws curve::KeyError naming the option or file.
std::unique_ptr<CurveAuthenticator> secure_server_sockets(zmq::context_t& ctx, const std::string& secret_file,
                                                          const std::string& allow_dir,
                                                          std::initializer_list<zmq::socket_ref> sockets,
                                                          std::initializer_list<std::string*> endpoints);

// True for endpoints that only the local host can reach: ipc://, inproc://, and tcp:// on 127.0.0.0/8,
// ::1 or "localhost".
bool is_loopback_endpoint(const std::string& endpoint);

// The endpoint to bind when no CURVE keys are configured: `endpoint` itself when it is loopback,
// otherwise the same port on 127.0.0.1 (tcp://*:5555 -> tcp://127.0.0.1:5555). Logs a warning
// when it changes the address.
std::string loopback_only(const std::string& endpoint);

}  // namespace soilsweep::scheduler
