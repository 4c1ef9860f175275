// What CURVE costs the sweep service: the round trip of one job's worth of traffic between a DEALER
// (worker) and a ROUTER (scheduler) over TCP on loopback, with and without CURVE, and the cost of a
// CURVE handshake (ZAP allow-list lookup included), which a worker pays once per connection and a
// client (submit/status/health) once per command.
//
//   curve_bench [--benchmark_filter=...]
//
// A job's traffic is Assign (spec, ~2 kB) -> Result (trace + fit, ~60 kB at paper fidelity: 1,000
// trace points) -> Ack (~100 B); heartbeats are left out (one ~200 B pair per second, independent of
// the job). The per-job CURVE overhead is RoundTrip/curve - RoundTrip/plain for that size.
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "soilsweep/scheduler/curve_auth.hpp"
#include "soilsweep/transport/curve_keys.hpp"

namespace {
namespace curve = soilsweep::transport::curve;

struct Pair {
  explicit Pair(bool with_curve) : router(ctx, zmq::socket_type::router), dealer(ctx, zmq::socket_type::dealer) {
    if (with_curve) {
      dir = std::filesystem::temp_directory_path() / ("curve-bench-" + std::to_string(::getpid()));
      std::filesystem::create_directories(dir);
      server = curve::generate_keypair();
      client = curve::generate_keypair();
      std::ofstream(dir / "w.key") << curve::public_file_text(client);
      auth = std::make_unique<soilsweep::scheduler::CurveAuthenticator>(ctx, dir.string());
      curve::apply_server(router, server);
      curve::apply_client(dealer, client, server.public_z85);
    }
    router.bind("tcp://127.0.0.2:*");
    dealer.connect(router.get(zmq::sockopt::last_endpoint));
  }
  ~Pair() {
    router.close();
    dealer.close();
    auth.reset();
    if (!dir.empty()) std::filesystem::remove_all(dir);
  }
  zmq::context_t ctx;
  std::filesystem::path dir;
  curve::KeyPair server, client;
  std::unique_ptr<soilsweep::scheduler::CurveAuthenticator> auth;
  zmq::socket_t router, dealer;
};

// scheduler -> worker: assign (2 kB); worker -> scheduler: result (`bytes`); scheduler -> worker: ack.
void RoundTrip(benchmark::State& state) {
  const bool with_curve = state.range(0) != 0;
  const std::string assign(2048, 'a'), result(static_cast<size_t>(state.range(1)), 'r'), ack(100, 'k');
  Pair p(with_curve);
  // The ROUTER learns the DEALER's routing id from its first message.
  p.dealer.send(zmq::buffer(std::string("hello")), zmq::send_flags::none);
  std::vector<zmq::message_t> in;
  (void)zmq::recv_multipart(p.router, std::back_inserter(in));
  const std::string rid = in.at(0).to_string();
  zmq::message_t m;
  for (auto _ : state) {
    p.router.send(zmq::buffer(rid), zmq::send_flags::sndmore);
    p.router.send(zmq::buffer(assign), zmq::send_flags::none);
    (void)p.dealer.recv(m);
    p.dealer.send(zmq::buffer(result), zmq::send_flags::none);
    in.clear();
    (void)zmq::recv_multipart(p.router, std::back_inserter(in));
    p.router.send(zmq::buffer(rid), zmq::send_flags::sndmore);
    p.router.send(zmq::buffer(ack), zmq::send_flags::none);
    (void)p.dealer.recv(m);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(assign.size() + result.size() + ack.size()));
  state.SetLabel(with_curve ? "curve" : "plain");
}
BENCHMARK(RoundTrip)
    ->ArgsProduct({{0, 1}, {6'000, 60'000, 600'000}})
    ->ArgNames({"curve", "result_bytes"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// A new connection: TCP connect, handshake (with CURVE: key exchange + ZAP allow-list read), first
// message delivered.
void Connect(benchmark::State& state) {
  const bool with_curve = state.range(0) != 0;
  Pair p(with_curve);
  const std::string ep = p.router.get(zmq::sockopt::last_endpoint);
  std::vector<zmq::message_t> in;
  for (auto _ : state) {
    zmq::socket_t d(p.ctx, zmq::socket_type::dealer);
    d.set(zmq::sockopt::linger, 0);
    if (with_curve) curve::apply_client(d, p.client, p.server.public_z85);
    d.connect(ep);
    d.send(zmq::buffer(std::string("hi")), zmq::send_flags::none);
    in.clear();
    (void)zmq::recv_multipart(p.router, std::back_inserter(in));
  }
  state.SetLabel(with_curve ? "curve" : "plain");
}
BENCHMARK(Connect)->Arg(0)->Arg(1)->ArgName("curve")->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
