// ZAP handler for CURVE (ZeroMQ RFC 27) and the loopback-only rule. See curve_auth.hpp.
#include "soilsweep/scheduler/curve_auth.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <string_view>
#include <vector>
#include <zmq_addon.hpp>

namespace soilsweep::scheduler {

namespace fs = std::filesystem;

namespace {
constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";
constexpr auto kPollInterval = std::chrono::milliseconds(100);  // how quickly the destructor returns
constexpr auto kRefusalLogEvery = std::chrono::seconds(60);

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string z85_of(const zmq::message_t& raw) {
  if (raw.size() != 32) return "";
  char out[curve::kZ85KeyLen + 1];
  if (zmq_z85_encode(out, static_cast<const std::uint8_t*>(raw.data()), 32) == nullptr) return "";
  return out;
}
}  // namespace

std::map<std::string, std::string> load_allow_list(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw curve::KeyError(dir + ": CURVE allow-list is not a directory (expected a directory of *.key files)");
  std::map<std::string, std::string> keys;
  fs::directory_iterator it(dir, ec);
  if (ec) throw curve::KeyError(dir + ": cannot read CURVE allow-list: " + ec.message());
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    if (ends_with(name, curve::kSecretSuffix)) {
      spdlog::warn("curve: {} is a secret key file; it does not belong in the allow-list {} (ignored)", name, dir);
      continue;
    }
    // Kubernetes Secret volumes hold `..data` links and dot-directories: only plain *.key entries.
    if (!ends_with(name, curve::kPublicSuffix) || name.front() == '.' || !entry.is_regular_file(ec)) continue;
    try {
      keys.emplace(curve::load_public_key(entry.path().string()),
                   name.substr(0, name.size() - std::string_view(curve::kPublicSuffix).size()));
    } catch (const curve::KeyError& e) {
      spdlog::warn("curve: skipping allow-list entry: {}", e.what());
    }
  }
  return keys;
}

CurveAuthenticator::CurveAuthenticator(zmq::context_t& ctx, std::string allow_dir)
    : dir_(std::move(allow_dir)), zap_(ctx, zmq::socket_type::rep) {
  const auto keys = load_allow_list(dir_);  // fail now, not at the first handshake
  zap_.set(zmq::sockopt::linger, 0);
  zap_.bind(kZapEndpoint);
  spdlog::info("curve: ZAP handler on {}, allow-list {} ({} keys)", kZapEndpoint, dir_, keys.size());
  thread_ = std::thread([this] { run(); });
}

CurveAuthenticator::~CurveAuthenticator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void CurveAuthenticator::run() {
  zmq::pollitem_t items[] = {{zap_.handle(), 0, ZMQ_POLLIN, 0}};
  while (!stop_) {
    try {
      zmq::poll(items, 1, kPollInterval);
      if (items[0].revents & ZMQ_POLLIN) answer(zap_);
    } catch (const zmq::error_t& e) {
      if (e.num() == ETERM) break;
      spdlog::error("curve: ZAP handler: {}", e.what());
    }
  }
  zap_.close();
}

void CurveAuthenticator::answer(zmq::socket_t& zap) {
  std::vector<zmq::message_t> req;
  if (!zmq::recv_multipart(zap, std::back_inserter(req))) return;
  // RFC 27 request: version, request id, domain, address, identity, mechanism, credentials...
  auto reply = [&](const char* code, const std::string& text, const std::string& user) {
    std::vector<zmq::message_t> rep;
    rep.emplace_back(std::string_view("1.0"));
    rep.emplace_back(req.size() > 1 ? req[1].to_string_view() : std::string_view());
    rep.emplace_back(std::string_view(code));
    rep.emplace_back(text);
    rep.emplace_back(user);
    rep.emplace_back();  // metadata
    zmq::send_multipart(zap, rep);
  };
  if (req.size() < 6 || req[0].to_string_view() != "1.0") {
    spdlog::error("curve: malformed ZAP request ({} frames)", req.size());
    reply("500", "malformed ZAP request", "");
    return;
  }
  const std::string address(req[3].to_string_view());
  const std::string mechanism(req[5].to_string_view());
  std::string key = mechanism == "CURVE" && req.size() >= 7 ? z85_of(req[6]) : "";
  std::string reason;
  if (mechanism != "CURVE") {
    reason = "mechanism " + mechanism + " is not allowed (CURVE keys required)";
  } else if (key.empty()) {
    reason = "no CURVE public key in the handshake";
  } else {
    try {
      const auto keys = load_allow_list(dir_);
      if (auto it = keys.find(key); it != keys.end()) {
        ++accepted_;
        spdlog::debug("curve: accepted {} ({}) from {}", it->second, key, address);
        reply("200", "OK", it->second);
        return;
      }
      reason = "public key " + key + " is not in the allow-list " + dir_;
    } catch (const curve::KeyError& e) {
      reason = e.what();
    }
  }
  ++refused_;
  auto& log = refusal_log_[key.empty() ? mechanism : key];
  const auto now = std::chrono::steady_clock::now();
  ++log.since_last;
  if (log.since_last == 1 || now - log.last >= kRefusalLogEvery) {
    spdlog::warn("curve: refused a peer from {}: {}{}", address, reason,
                 log.since_last > 1 ? fmt::format(" ({} times since the last message)", log.since_last) : "");
    log.last = now;
    log.since_last = 0;
  }
  reply("400", reason, "");
}

std::unique_ptr<CurveAuthenticator> secure_server_sockets(zmq::context_t& ctx, const std::string& secret_file,
                                                          const std::string& allow_dir,
                                                          std::initializer_list<zmq::socket_ref> sockets,
                                                          std::initializer_list<std::string*> endpoints) {
  if (secret_file.empty() && allow_dir.empty()) {
    for (std::string* ep : endpoints) *ep = loopback_only(*ep);
    return nullptr;
  }
  if (secret_file.empty()) throw curve::KeyError("--curve-allow needs --curve-secret FILE too");
  if (allow_dir.empty()) throw curve::KeyError("--curve-secret needs --curve-allow DIR too");
  const auto own = curve::load_secret_key(secret_file);
  auto auth = std::make_unique<CurveAuthenticator>(ctx, allow_dir);  // before any socket binds
  for (auto s : sockets) curve::apply_server(s, own);
  spdlog::info("curve: CURVE on; server public key {} (from {})", own.public_z85, secret_file);
  return auth;
}

bool is_loopback_endpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  if (endpoint.rfind("tcp://", 0) != 0) return false;
  std::string host = endpoint.substr(6);
  const auto colon = host.rfind(':');
  if (colon == std::string::npos) return false;
  host.resize(colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host == "localhost" || host == "::1") return true;
  // 127.0.0.0/8: four dotted decimal parts, the first 127.
  unsigned a, b, c, d;
  char tail;
  return std::sscanf(host.c_str(), "%u.%u.%u.%u%c", &a, &b, &c, &d, &tail) == 4 && a == 127 && b < 256 &&
         c < 256 && d < 256;
}

std::string loopback_only(const std::string& endpoint) {
  if (is_loopback_endpoint(endpoint)) return endpoint;
  const auto colon = endpoint.rfind(':');
  const std::string port = colon == std::string::npos || colon < 6 ? "" : endpoint.substr(colon + 1);
  const std::string local = "tcp://127.0.0.1:" + port;
  spdlog::warn(
      "no CURVE keys configured (--curve-secret/--curve-allow): binding {} instead of {}, so only this host can "
      "connect",
      local, endpoint);
  return local;
}

}  // namespace soilsweep::scheduler
