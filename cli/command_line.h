#pragma once
// Parsing of one subcommand's arguments into typed values. A handler declares
// the flags it knows; anything else is a usage error.

#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace opticap::cli {

// A mistake in how the command was called (exit status 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CommandLine {
 public:
  // `args` excludes the program and subcommand names. `value_flags` take a
  // value (`--order ZXY` or `--order=ZXY`); `switch_flags` take none.
  CommandLine(std::string_view command, std::vector<std::string> args,
              std::set<std::string, std::less<>> value_flags,
              std::set<std::string, std::less<>> switch_flags);

  const std::vector<std::string>& Positional() const { return positional_; }
  // Exactly `count` positional arguments, else UsageError naming `what`.
  void ExpectPositional(std::size_t count, std::string_view what) const;

  bool Has(std::string_view flag) const;
  std::optional<std::string> Value(std::string_view flag) const;
  std::optional<double> Number(std::string_view flag) const;  // finite, else UsageError
  std::optional<long long> Integer(std::string_view flag) const;

 private:
  std::string command_;
  std::vector<std::string> positional_;
  std::vector<std::pair<std::string, std::string>> values_;
  std::set<std::string, std::less<>> switches_;
};

}  // namespace opticap::cli
