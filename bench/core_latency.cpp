// core_latency [CPU_A CPU_B] [ROUND_TRIPS]: how long a cache line takes to move between two cores.
// Two threads, pinned to CPU_A (default 0) and CPU_B (default 1), hand one atomic counter back and forth
// ROUND_TRIPS times (default 2,000,000); prints the mean round trip and half of it (one transfer), ns.
// bench/README.md "Two vCPUs of unequal speed": ~250 ns per transfer on this 2-vCPU VM, the latency of
// cores in different dies or sockets, which is what the force loop pays for each record it reads that
// the other thread wrote.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {
alignas(64) std::atomic<long> counter{0};

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}
}  // namespace

int main(int argc, char** argv) {
  const int a = argc > 1 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
  const long n = argc > 3 ? std::atol(argv[3]) : 2000000;
  if (n < 1) { std::fprintf(stderr, "core_latency: ROUND_TRIPS must be >= 1\n"); return 2; }
  if (a == b) { std::fprintf(stderr, "core_latency: CPU_A and CPU_B must differ (both spin)\n"); return 2; }
  bool pinned_b = true;
  std::thread other([&] {
    pinned_b = pin(b);
    for (long i = 0; i < n; ++i) {
      while (counter.load(std::memory_order_acquire) != 2 * i + 1) {}
      counter.store(2 * i + 2, std::memory_order_release);
    }
  });
  if (!pin(a)) { std::fprintf(stderr, "core_latency: cannot pin to CPU %d\n", a); other.detach(); return 1; }
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    counter.store(2 * i + 1, std::memory_order_release);
    while (counter.load(std::memory_order_acquire) != 2 * i + 2) {}
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  other.join();
  if (!pinned_b) { std::fprintf(stderr, "core_latency: cannot pin to CPU %d\n", b); return 1; }
  std::printf("core_latency: CPU %d <-> CPU %d (%u CPUs): round trip %.1f ns, one cache-line transfer %.1f ns (%ld round trips)\n",
              a, b, std::thread::hardware_concurrency(), s / static_cast<double>(n) * 1e9,
              s / static_cast<double>(n) * 0.5e9, n);
  return 0;
}
