#pragma once
// Helpers shared by the service commands (scheduler, worker, submit, status, cancel, sweep, query,
// export): logging to stderr, SIGTERM/SIGINT counting, loading a sweep for submission, formatting.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common.hpp"
#include "soilsweep/proto/protocol.pb.h"
#include "soilsweep/scheduler/config.hpp"
#include "soilsweep/scheduler/expand.hpp"
#include "soilsweep/spec/spec.hpp"

namespace soilsweep::cli {
// Tuning options of the scheduler (cmd_scheduler.cpp), shared with the embedded one of `sweep`.
void add_scheduler_tuning(CLI::App* cmd, scheduler::Config& c);
}  // namespace soilsweep::cli

namespace soilsweep::cli::service {

// Default endpoints of the scheduler (documented in docs/service.md).
inline constexpr const char* kDefaultWorkerBind = "tcp://*:5555";
inline constexpr const char* kDefaultClientBind = "tcp://*:5556";
inline constexpr const char* kDefaultWorkerConnect = "tcp://127.0.0.1:5555";
inline constexpr const char* kDefaultScheduler = "tcp://127.0.0.1:5556";

// Exit statuses the batch scripts act on (deploy/slurm, docs/operations.md).
inline constexpr int kExitUnfinished = 3;       // scheduler: stopped with jobs of active sweeps left
// (the worker's, 75 after --give-up-after, is worker::kExitSchedulerLost)

// Logs go to stderr (stdout carries the command's output), at `level` (trace..off).
inline void setup_logging(const std::string& level) {
  auto logger = spdlog::stderr_color_mt("soilsweep");
  spdlog::set_default_logger(logger);
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    throw ExitCode{fail("--log-level: '" + level + "': expected trace, debug, info, warn, error or off", 2)};
  }
  spdlog::set_level(lvl);
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
}

// SIGTERM and SIGINT received so far (the handler only increments this).
inline std::atomic<int>& term_signals() {
  static std::atomic<int> n{0};
  return n;
}
inline std::atomic<bool>& stop_requested() {
  static std::atomic<bool> b{false};
  return b;
}
extern "C" inline void on_term_signal(int) {
  term_signals().fetch_add(1);
  stop_requested().store(true);
}
inline void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_term_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

inline std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Loads a sweep file, resolves its base (preset + overrides) here, where the preset files are, and
// checks that it expands; the scheduler receives a self-contained SweepSpec.
inline v1::SubmitRequest load_submission(const std::string& path, const std::string& engine_version) {
  v1::SubmitRequest req;
  try {
    v1::SweepSpec sweep = spec::load_sweep_spec(path);
    const std::string dir = std::filesystem::path(path).parent_path().string();
    v1::SimSpec base = scheduler::resolve_base(sweep, path, dir);
    sweep.clear_base_preset();
    *sweep.mutable_base() = base;
    (void)scheduler::expand_sweep(sweep, path, engine_version, dir);
    *req.mutable_sweep() = sweep;
  } catch (const spec::SpecError& e) {
    throw ExitCode{fail(e.what(), 2)};
  }
  req.set_source_text(read_text_file(path));
  req.set_source_path(std::filesystem::absolute(path).string());
  return req;
}

// A sweep name given on the command line, or the name inside a sweep file of that path.
inline std::string sweep_name_of(const std::string& name_or_file) {
  if (!std::filesystem::is_regular_file(name_or_file)) return name_or_file;
  try {
    return spec::load_sweep_spec(name_or_file).name();
  } catch (const spec::SpecError& e) {
    throw ExitCode{fail(e.what(), 2)};
  }
}

// "[#########.........]  45%" of width `w`.
inline std::string progress_bar(double fraction, int w = 30) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int full = static_cast<int>(std::lround(fraction * w));
  std::string s = "[";
  for (int i = 0; i < w; ++i) s += i < full ? '#' : '.';
  char pct[16];
  std::snprintf(pct, sizeof pct, "] %3d%%", static_cast<int>(std::lround(fraction * 100)));
  return s + pct;
}

inline std::string duration_text(double s) {
  if (s < 0 || !std::isfinite(s)) return "?";
  char b[32];
  if (s < 120) {
    std::snprintf(b, sizeof b, "%.0f s", s);
  } else if (s < 7200) {
    std::snprintf(b, sizeof b, "%.0f min", s / 60);
  } else {
    std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  }
  return b;
}

}  // namespace soilsweep::cli::service
