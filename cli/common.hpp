#pragma once
// Small helpers shared by the command files.
#include <cstdio>
#include <string>

namespace soilsweep::cli {

// Thrown by a command to end the program with a given exit status (after printing what it must).
struct ExitCode {
  int code;
};

// Prints "soilsweep: <msg>" on stderr (one line) and returns `code`; use for user errors.
inline int fail(const std::string& msg, int code = 1) {
  std::fprintf(stderr, "soilsweep: %s\n", msg.c_str());
  return code;
}

}  // namespace soilsweep::cli
