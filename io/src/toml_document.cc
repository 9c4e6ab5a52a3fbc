#include "toml_document.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <system_error>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::io {
namespace {

[[noreturn]] void FailSyntax(const std::filesystem::path& path, const toml::parse_error& error) {
  std::string description(error.description());
  std::replace(description.begin(), description.end(), '\n', ' ');
  throw core::FileError(path, "TOML syntax error at line " + std::to_string(error.source().begin.line) +
                                  ", column " + std::to_string(error.source().begin.column) + ": " +
                                  Printable(description));
}

}  // namespace

std::string Printable(std::string_view text) {
  std::string printable(text.substr(0, 80));
  for (char& c : printable) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7F) c = '?';
  }
  if (text.size() > 80) printable += "...";
  return printable;
}

// Built by appending: GCC 12 warns, wrongly, about "'" + std::string
// temporaries.
std::string SingleQuoted(std::string_view text) {
  std::string quoted = "'";
  quoted += Printable(text);
  quoted += '\'';
  return quoted;
}

std::string TomlTypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

std::string ReadTomlText(const std::filesystem::path& path, std::string_view kind, std::uintmax_t max_bytes) {
  std::error_code status;
  const std::filesystem::file_status file = std::filesystem::status(path, status);
  if (!std::filesystem::exists(file)) throw core::FileError(path, "no such file");
  if (std::filesystem::is_directory(file)) throw core::FileError(path, "is a folder, not a " + std::string(kind));
  if (!std::filesystem::is_regular_file(file)) throw core::FileError(path, "is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, status);
  if (status) throw core::FileError(path, "cannot read its size: " + status.message());
  if (size > max_bytes) {
    throw core::FileError(path, "is " + std::to_string(size) + " bytes, more than a " + std::string(kind) +
                                    " can be (" + std::to_string(max_bytes) + ")");
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw core::FileError(path, "cannot be opened");
  std::string text(static_cast<std::size_t>(size), '\0');
  stream.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(stream.gcount()) != size) throw core::FileError(path, "cannot be read");
  return text;
}

toml::table ParseToml(std::string_view text, const std::filesystem::path& path) {
#if TOML_EXCEPTIONS
  try {
    return toml::parse(text, path.string());
  } catch (const toml::parse_error& error) {
    FailSyntax(path, error);
  }
#else
  toml::parse_result result = toml::parse(text, path.string());
  if (!result) FailSyntax(path, result.error());
  return std::move(result).table();
#endif
}

std::string FormatTomlFloat(double value) {
  if (!std::isfinite(value)) throw core::Error("a value to write is not finite");
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error != std::errc()) throw core::Error("cannot format a number");
  std::string text(buffer, end);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string FormatTomlFloats(std::initializer_list<double> values) {
  std::string text = "[";
  for (const double value : values) {
    if (text.size() > 1) text += ", ";
    text += FormatTomlFloat(value);
  }
  return text + "]";
}

std::string TomlQuoted(std::string_view text) {
  std::string quoted = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      quoted += '\\';
      quoted += c;
    } else if (byte < 0x20 || byte == 0x7F) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\u%04X", byte);
      quoted += escape;
    } else {
      quoted += c;
    }
  }
  return quoted + "\"";
}

void WriteTomlFile(const std::filesystem::path& path, const std::function<std::string()>& format) {
  std::string text;
  try {
    text = format();
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

void TomlTableReader::Fail(std::string_view key, const std::string& problem) const {
  throw core::FileError(path_, prefix_ + std::string(key) + ": " + problem);
}

void TomlTableReader::RejectUnknownKeys(std::initializer_list<std::string_view> known) const {
  for (const auto& [key, node] : table_) {
    (void)node;
    if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
      Fail(Printable(key.str()), "unknown key");
    }
  }
}

const toml::node& TomlTableReader::Require(std::string_view key) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr) Fail(key, "missing");
  return *node;
}

std::string TomlTableReader::String(std::string_view key, const toml::node& node) const {
  if (!node.is_string()) Fail(key, "expected a string, found " + TomlTypeName(node));
  return node.as_string()->get();
}

std::int64_t TomlTableReader::Integer(std::string_view key, const toml::node& node) const {
  if (!node.is_integer()) Fail(key, "expected an integer, found " + TomlTypeName(node));
  return node.as_integer()->get();
}

bool TomlTableReader::Boolean(std::string_view key, const toml::node& node) const {
  if (!node.is_boolean()) Fail(key, "expected true or false, found " + TomlTypeName(node));
  return node.as_boolean()->get();
}

double TomlTableReader::Number(std::string_view key, const toml::node& node) const {
  double value = 0.0;
  if (node.is_integer()) {
    value = static_cast<double>(node.as_integer()->get());
  } else if (node.is_floating_point()) {
    value = node.as_floating_point()->get();
  } else {
    Fail(key, "expected a number, found " + TomlTypeName(node));
  }
  if (!std::isfinite(value)) Fail(key, "is not finite");
  return value;
}

std::int64_t TomlTableReader::WholeNumber(std::string_view key, const toml::node& node) const {
  if (node.is_integer()) return node.as_integer()->get();
  const double value = Number(key, node);
  if (value != std::floor(value) || std::abs(value) > 9.0e15) Fail(key, "expected a whole number");
  return static_cast<std::int64_t>(value);
}

const toml::array& TomlTableReader::Array(std::string_view key, const toml::node& node,
                                          std::initializer_list<std::size_t> lengths) const {
  if (!node.is_array()) Fail(key, "expected an array, found " + TomlTypeName(node));
  const toml::array& array = *node.as_array();
  if (std::find(lengths.begin(), lengths.end(), array.size()) == lengths.end()) {
    std::string expected;
    for (const std::size_t length : lengths) {
      if (!expected.empty()) expected += length == *(lengths.end() - 1) ? " or " : ", ";
      expected += std::to_string(length);
    }
    Fail(key, "expected " + expected + " values, found " + std::to_string(array.size()));
  }
  return array;
}

std::vector<double> TomlTableReader::Numbers(std::string_view key, const toml::node& node,
                                             std::initializer_list<std::size_t> lengths) const {
  const toml::array& array = Array(key, node, lengths);
  std::vector<double> values;
  for (std::size_t i = 0; i < array.size(); ++i) {
    values.push_back(Number(std::string(key) + "[" + std::to_string(i) + "]", array[i]));
  }
  return values;
}

}  // namespace opticap::io
