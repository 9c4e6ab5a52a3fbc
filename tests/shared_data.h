#pragma once
// Where the real test data lives (../shared/data beside the repository) and
// how tests skip, loudly, when it is missing.

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace opticap::tests {

inline std::filesystem::path SharedDataDir() { return OPTICAP_SHARED_DATA_DIR; }

// Files with `extension` directly in SharedDataDir()/folder, sorted; empty
// when the folder is missing.
std::vector<std::filesystem::path> SharedDataFiles(const std::string& folder, const std::string& extension);

}  // namespace opticap::tests

// Skips the current test with a message naming the missing folder.
#define OPTICAP_SKIP_WITHOUT_SHARED_DATA(folder)                                                    \
  do {                                                                                              \
    if (!std::filesystem::is_directory(::opticap::tests::SharedDataDir() / (folder))) {             \
      GTEST_SKIP() << "real test data missing: " << (::opticap::tests::SharedDataDir() / (folder))  \
                   << " does not exist (clone ../shared beside the repository)";                    \
    }                                                                                               \
  } while (false)
