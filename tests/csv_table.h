#pragma once
// A small CSV reader for tests: a header row and string cells, with RFC 4180
// quoting.

#include <filesystem>
#include <string>
#include <vector>

namespace opticap::tests {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  int Column(const std::string& name) const;  // -1 when absent
};

// Throws std::runtime_error when the file cannot be read or a row is malformed.
CsvTable ReadCsv(const std::filesystem::path& path);

}  // namespace opticap::tests
