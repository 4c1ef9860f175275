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

// A JSON string literal for `s` (quotes, backslashes and control characters escaped).
// (fitting/src/diagnose_report.cpp has its own: fitting/ may not depend on cli/.)
inline std::string json_quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

}  // namespace soilsweep::cli
