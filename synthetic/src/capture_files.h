#pragma once
// Small pieces of the capture folder's files (internal to synthetic): number
// formatting and names of per-camera image files.

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace opticap::synthetic::internal {

// The shortest text that reads back to the same double (what the truth
// files hold: checks compare them to 1e-4 px and better).
inline void AppendNumber(std::string& line, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  line.append(buffer, result.ptr);
}

inline void AppendInteger(std::string& line, std::int64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  line.append(buffer, result.ptr);
}

// "000123.png": frames numbered from 0, six digits (more past 999999).
inline std::string FrameFileName(std::int64_t frame, const char* extension) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%06lld.%s", static_cast<long long>(frame), extension);
  return buffer;
}

}  // namespace opticap::synthetic::internal
