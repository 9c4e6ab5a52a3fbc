#pragma once
// Runs the opticap executable from a test and captures what it printed.

#include <filesystem>
#include <string>
#include <vector>

namespace opticap::tests {

struct CommandResult {
  int exit_status = -1;
  std::string out;
  std::string err;
};

// Runs `opticap args...` (the binary named by OPTICAP_CLI_PATH) with stdin
// closed, waiting for it to end.
CommandResult RunOpticap(const std::vector<std::string>& args);

// A fresh empty folder under the system temp folder, removed by the caller.
std::filesystem::path MakeTempFolder(const std::string& prefix);

}  // namespace opticap::tests
