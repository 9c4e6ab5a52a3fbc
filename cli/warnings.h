#pragma once
// Reader warnings, printed as `warning: <path>: <message>` on stderr.

#include <filesystem>
#include <iostream>
#include <string_view>

namespace opticap::cli {

inline void PrintWarning(const std::filesystem::path& path, std::string_view message) {
  std::cerr << "warning: " << path.string() << ": " << message << "\n";
}

}  // namespace opticap::cli
