#pragma once
// Helpers of the service tests: temporary directories, free loopback ports, real child processes of
// the soilsweep binary, polling with a deadline.
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace soilsweep::test {
namespace fs = std::filesystem;

inline double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// A fresh directory under $TMPDIR, removed at the end of the test unless SOILSWEEP_KEEP_TEST_DIRS is set.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("soilsweep-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    if (!std::getenv("SOILSWEEP_KEEP_TEST_DIRS")) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A loopback TCP port that was free a moment ago (the kernel picks it).
inline int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  ::close(s);
  return port;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// Polls `pred` every 20 ms until it holds or `timeout_s` passes; returns whether it held.
inline bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  const double until = mono_s() + timeout_s;
  while (mono_s() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

// A child process running the soilsweep binary; stdout and stderr go to files.
class Process {
 public:
  Process(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path)
      : out_(out_path), err_(err_path) {
    std::vector<std::string> argv_s = {SOILSWEEP_BIN};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    setenv("SOILSWEEP_PRESETS", SOILSWEEP_SOURCE_DIR "/presets", 1);
    if (posix_spawn(&pid_, SOILSWEEP_BIN, &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Process() {
    if (running()) {
      kill(SIGKILL);
      wait(5);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  void kill(int sig) const {
    if (pid_ > 0 && !exited_) ::kill(pid_, sig);
  }
  bool running() {
    poll();
    return pid_ > 0 && !exited_;
  }
  // Waits up to timeout_s; returns the exit status (128 + signal when killed), or -1 on timeout.
  int wait(double timeout_s) {
    wait_until([&] { return !running(); }, timeout_s);
    return exited_ ? status_ : -1;
  }
  std::string out() const { return read_file(out_); }
  std::string err() const { return read_file(err_); }

 private:
  void poll() {
    if (pid_ <= 0 || exited_) return;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      exited_ = true;
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
  }
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = -1;
  std::string out_, err_;
};

// Runs the binary to completion and returns {exit status, stdout, stderr}.
struct Ran {
  int status;
  std::string out, err;
};
inline Ran run_soilsweep(const std::vector<std::string>& args, const std::string& dir, double timeout_s = 60) {
  static int n = 0;
  const std::string base = dir + "/run" + std::to_string(getpid()) + "-" + std::to_string(n++);
  Process p(args, base + ".out", base + ".err");
  const int st = p.wait(timeout_s);
  return {st, p.out(), p.err()};
}

}  // namespace soilsweep::test
