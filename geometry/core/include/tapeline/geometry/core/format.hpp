// printf-style formatting into std::string for error messages and labels (format strings are checked).
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace tapeline::geometry::detail {

[[gnu::format(printf, 1, 2)]] inline std::string fmt(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

}  // namespace tapeline::geometry::detail
