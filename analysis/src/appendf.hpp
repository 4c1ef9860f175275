#pragma once
// printf onto a string: the text reports of analysis/ (fit_report.cpp, the export-soil formats).
#include <cstdarg>
#include <cstdio>
#include <string>

namespace soilsweep::analysis {

[[gnu::format(printf, 2, 3)]] inline void appendf(std::string& s, const char* fmt, ...) {
  char b[1024];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(b, sizeof b, fmt, ap);
  va_end(ap);
  if (n < static_cast<int>(sizeof b)) {
    s += b;
    return;
  }
  std::string big(static_cast<size_t>(n) + 1, '\0');
  va_start(ap, fmt);
  std::vsnprintf(big.data(), big.size(), fmt, ap);
  va_end(ap);
  big.pop_back();
  s += big;
}

}  // namespace soilsweep::analysis
