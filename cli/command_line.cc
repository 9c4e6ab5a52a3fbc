#include "command_line.h"

#include <charconv>
#include <cmath>

namespace opticap::cli {

CommandLine::CommandLine(std::string_view command, std::vector<std::string> args,
                         std::set<std::string, std::less<>> value_flags,
                         std::set<std::string, std::less<>> switch_flags)
    : command_(command) {
  bool only_positional = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (only_positional || arg.size() < 2 || arg.rfind("--", 0) != 0) {
      if (!only_positional && arg.size() >= 2 && arg[0] == '-' && arg[1] != '-' && !std::isdigit(static_cast<unsigned char>(arg[1]))) {
        throw UsageError(command_ + ": unknown option '" + arg + "'");
      }
      positional_.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positional = true;
      continue;
    }
    std::string name = arg;
    std::optional<std::string> inline_value;
    if (const auto equals = arg.find('='); equals != std::string::npos) {
      name = arg.substr(0, equals);
      inline_value = arg.substr(equals + 1);
    }
    if (value_flags.contains(name)) {
      if (inline_value) {
        values_.emplace_back(name, *inline_value);
      } else if (i + 1 < args.size()) {
        values_.emplace_back(name, args[++i]);
      } else {
        throw UsageError(command_ + ": option '" + name + "' needs a value");
      }
    } else if (switch_flags.contains(name) && !inline_value) {
      switches_.insert(name);
    } else {
      throw UsageError(command_ + ": unknown option '" + arg + "'");
    }
  }
}

void CommandLine::ExpectPositional(std::size_t count, std::string_view what) const {
  if (positional_.size() != count) {
    throw UsageError(command_ + ": expected " + std::string(what) + " (got " +
                     std::to_string(positional_.size()) + " arguments)");
  }
}

bool CommandLine::Has(std::string_view flag) const { return switches_.contains(flag) || Value(flag).has_value(); }

std::optional<std::string> CommandLine::Value(std::string_view flag) const {
  std::optional<std::string> last;
  for (const auto& [name, value] : values_) {
    if (name == flag) last = value;
  }
  return last;
}

std::optional<double> CommandLine::Number(std::string_view flag) const {
  const auto text = Value(flag);
  if (!text) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (error != std::errc() || end != text->data() + text->size() || !std::isfinite(value)) {
    throw UsageError(command_ + ": option '" + std::string(flag) + "' needs a number, got '" + *text + "'");
  }
  return value;
}

std::optional<long long> CommandLine::Integer(std::string_view flag) const {
  const auto text = Value(flag);
  if (!text) return std::nullopt;
  long long value = 0;
  const auto [end, error] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (error != std::errc() || end != text->data() + text->size()) {
    throw UsageError(command_ + ": option '" + std::string(flag) + "' needs an integer, got '" + *text + "'");
  }
  return value;
}

}  // namespace opticap::cli
