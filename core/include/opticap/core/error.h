#pragma once
// Errors opticap reports to its callers. Library code throws; the CLI turns
// an Error into one line on stderr and a non-zero exit status.

#include <filesystem>
#include <stdexcept>
#include <string>

namespace opticap::core {

// Anything that stops an operation: bad input, an inconsistent option, an
// I/O failure. what() is one line, fit to show a user as it is.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An Error about one file: what() reads "<path>: <problem>".
class FileError : public Error {
 public:
  FileError(const std::filesystem::path& path, const std::string& problem);

  const std::filesystem::path& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::filesystem::path path_;
  std::string problem_;
};

}  // namespace opticap::core
