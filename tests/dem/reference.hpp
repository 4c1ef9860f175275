#pragma once
// The stored engine reference values (tests/reference/<engine version>/, see reference_test.cpp):
// where they are, and writing (SOILSWEEP_UPDATE_REFERENCE=1) or comparing one stored file.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::dem {

namespace fs = std::filesystem;

inline bool updating() {
  const char* e = std::getenv("SOILSWEEP_UPDATE_REFERENCE");
  return e && std::string(e) == "1";
}

// tests/reference/<engine version with spaces as '-'>/
inline fs::path reference_dir() {
  std::string v = engine_version();
  for (char& c : v)
    if (c == ' ') c = '-';
  return fs::path(SOILSWEEP_SOURCE_DIR) / "tests" / "reference" / v;
}

inline std::string hex(std::uint64_t h) {
  char b[19];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}
inline std::string exact(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

inline std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  return h;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes (update mode) or compares one stored file; on a difference names its first differing line.
inline void check_file(const std::string& name, const std::string& now) {
  const fs::path p = reference_dir() / name;
  if (updating()) {
    fs::create_directories(reference_dir());
    std::ofstream(p) << now;
    std::printf("[reference] wrote %s\n", p.string().c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(p)) << "no stored reference " << p << " for engine '" << engine_version()
                             << "': after a deliberate engine change, run tests/reference/regenerate.sh";
  const std::string stored = read_text(p);
  if (stored == now) return;
  std::istringstream a(stored), b(now);
  std::string la, lb;
  int line = 0;
  while (true) {
    ++line;
    const bool ha = static_cast<bool>(std::getline(a, la)), hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) break;
    if (la != lb || ha != hb) {
      ADD_FAILURE() << p.string() << ":" << line << ": stored '" << (ha ? la : "<end>") << "', now '"
                    << (hb ? lb : "<end>") << "' (engine '" << engine_version()
                    << "'; a deliberate change bumps the version and runs tests/reference/regenerate.sh)";
      return;
    }
  }
}

}  // namespace soilsweep::dem
