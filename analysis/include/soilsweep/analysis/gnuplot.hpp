#pragma once
// gnuplot as a subprocess, shared by `plot` and `reproduce`: find the executable, run a script,
// quote strings for gnuplot's single-quoted syntax.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace soilsweep::analysis::gnuplot {

// Executable gnuplot: $SOILSWEEP_GNUPLOT if set, else the first `gnuplot` on PATH; "" if none.
inline std::string find() {
  if (const char* e = std::getenv("SOILSWEEP_GNUPLOT")) return access(e, X_OK) == 0 ? e : "";
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const std::string c = (dir.empty() ? "." : dir) + "/gnuplot";
    if (access(c.c_str(), X_OK) == 0) return c;
  }
  return "";
}

// Runs `exe script`; returns its exit status (-1 when it could not start or was killed).
inline int run(const std::string& exe, const std::string& script) {
  pid_t pid = 0;
  std::vector<std::string> args{exe, script};
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A gnuplot single-quoted string literal.
inline std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += (c == '\'') ? std::string("''") : std::string(1, c);
  return o + "'";
}

// printf of up to three numbers into a string (data rows and titles of the plot scripts).
inline std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// A power law p = k z^n as data rows "z_mm p_kPa" at z = zmax i / steps, i = first..steps.
inline std::string law_rows(double k, double n, double zmax, int first, int steps) {
  std::string s;
  for (int i = first; i <= steps; ++i) {
    const double z = zmax * i / static_cast<double>(steps);
    s += fmt("%.6g %.6g\n", z * 1e3, k * std::pow(z, n) * 1e-3);
  }
  return s;
}

}  // namespace soilsweep::analysis::gnuplot
