#include "shared_data.h"

#include <algorithm>

namespace opticap::tests {

std::vector<std::filesystem::path> SharedDataFiles(const std::string& folder, const std::string& extension) {
  std::vector<std::filesystem::path> files;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(SharedDataDir() / folder, error)) {
    if (entry.is_regular_file() && entry.path().extension() == extension) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace opticap::tests
