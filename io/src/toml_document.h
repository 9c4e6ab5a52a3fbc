#pragma once
// What the TOML files of io (board, rig and body template files) share:
// reading a small file's text, parsing it into a table, reading typed values
// from a table with errors that name the file and the key, and writing
// floats, strings and messages the same way.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace opticap::io {

// `text` with control and non-ASCII bytes shown as '?', cut to 80
// characters, for one-line messages.
std::string Printable(std::string_view text);

// 'text', printable, for messages.
std::string SingleQuoted(std::string_view text);

// "a table", "an integer", …: what a node holds, for messages.
std::string TomlTypeName(const toml::node& node);

// The whole of a regular file of at most `max_bytes`. Throws
// core::FileError naming `path` when it is missing, a folder ("is a folder,
// not a <kind>"), larger than `max_bytes` or cannot be read.
std::string ReadTomlText(const std::filesystem::path& path, std::string_view kind, std::uintmax_t max_bytes);

// `text` parsed as TOML. A syntax error is a core::FileError naming `path`,
// the line and the column.
toml::table ParseToml(std::string_view text, const std::filesystem::path& path);

// Shortest text that reads back to the same double, always with a '.' or an
// exponent so that TOML reads a float. Throws core::Error when `value` is
// not finite (TOML's nan and inf are not for opticap's files).
std::string FormatTomlFloat(double value);

// "[a, b, …]" of FormatTomlFloat values.
std::string FormatTomlFloats(std::initializer_list<double> values);

// `text` as a TOML basic string: in double quotes, with '"' and '\\'
// escaped and control bytes written as \uXXXX.
std::string TomlQuoted(std::string_view text);

// Writes the text `format` returns to `path` through WriteFileAtomically. A
// core::Error from `format` (a value it cannot write) becomes a
// core::FileError naming `path`, and nothing is written.
void WriteTomlFile(const std::filesystem::path& path, const std::function<std::string()>& format);

// Reads typed values from one table; every failure is a core::FileError
// naming the file and the key, after `prefix` (the table's name, written as
// the file's messages name a table: "metadata.", "[cam_0] ").
class TomlTableReader {
 public:
  TomlTableReader(const std::filesystem::path& path, std::string prefix, const toml::table& table)
      : path_(path), prefix_(std::move(prefix)), table_(table) {}

  [[noreturn]] void Fail(std::string_view key, const std::string& problem) const;

  // Rejects any key not in `known`.
  void RejectUnknownKeys(std::initializer_list<std::string_view> known) const;

  const toml::node* Find(std::string_view key) const { return table_.get(key); }
  const toml::node& Require(std::string_view key) const;

  std::string String(std::string_view key, const toml::node& node) const;
  std::int64_t Integer(std::string_view key, const toml::node& node) const;
  bool Boolean(std::string_view key, const toml::node& node) const;
  // An integer or a float, finite.
  double Number(std::string_view key, const toml::node& node) const;
  // A whole number, written as an integer or as a float with no fraction
  // (Pose2Sim writes image sizes as floats).
  std::int64_t WholeNumber(std::string_view key, const toml::node& node) const;
  // An array whose length is one of `lengths`.
  const toml::array& Array(std::string_view key, const toml::node& node,
                           std::initializer_list<std::size_t> lengths) const;
  // An array of numbers (each as Number) whose length is one of `lengths`.
  std::vector<double> Numbers(std::string_view key, const toml::node& node,
                              std::initializer_list<std::size_t> lengths) const;

 private:
  const std::filesystem::path& path_;
  std::string prefix_;
  const toml::table& table_;
};

}  // namespace opticap::io
