#include "opticap/io/board_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

#include <toml++/toml.h>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::io {
namespace {

constexpr std::uintmax_t kMaxBoardFileBytes = 1u << 20;  // a board file is a few hundred bytes
constexpr std::string_view kFormatName = "opticap-board";
constexpr std::int64_t kFormatVersion = 1;
constexpr std::int64_t kMaxCount = 10000;  // rows or cols

// `text` with control and non-ASCII bytes shown as '?', cut to 80
// characters, for one-line messages.
std::string Printable(std::string_view text) {
  std::string printable(text.substr(0, 80));
  for (char& c : printable) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7F) c = '?';
  }
  if (text.size() > 80) printable += "...";
  return printable;
}

// 'text', printable. (Built by appending: GCC 12 warns, wrongly, about
// "'" + std::string temporaries.)
std::string Quoted(std::string_view text) {
  std::string quoted = "'";
  quoted += Printable(text);
  quoted += '\'';
  return quoted;
}

std::string NodeTypeName(const toml::node& node) {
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

// Reads typed values from one table; every failure is a FileError naming
// the file and the key (prefixed by the table's name for a sub-table).
class KeyReader {
 public:
  KeyReader(const std::filesystem::path& path, std::string prefix, const toml::table& table)
      : path_(path), prefix_(std::move(prefix)), table_(table) {}

  [[noreturn]] void Fail(std::string_view key, const std::string& problem) const {
    throw core::FileError(path_, prefix_ + std::string(key) + ": " + problem);
  }

  // Rejects any key not in `known`.
  void RejectUnknownKeys(std::initializer_list<std::string_view> known) const {
    for (const auto& [key, node] : table_) {
      (void)node;
      if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
        Fail(Printable(key.str()), "unknown key");
      }
    }
  }

  const toml::node* Find(std::string_view key) const { return table_.get(key); }

  const toml::node& Require(std::string_view key) const {
    const toml::node* node = table_.get(key);
    if (node == nullptr) Fail(key, "missing");
    return *node;
  }

  std::string String(std::string_view key) const {
    const toml::node& node = Require(key);
    if (!node.is_string()) Fail(key, "expected a string, found " + NodeTypeName(node));
    return node.as_string()->get();
  }

  std::int64_t Integer(std::string_view key, const toml::node& node) const {
    if (!node.is_integer()) Fail(key, "expected an integer, found " + NodeTypeName(node));
    return node.as_integer()->get();
  }

  // An integer or a float, finite.
  double Number(std::string_view key) const {
    const toml::node& node = Require(key);
    double value = 0.0;
    if (node.is_integer()) {
      value = static_cast<double>(node.as_integer()->get());
    } else if (node.is_floating_point()) {
      value = node.as_floating_point()->get();
    } else {
      Fail(key, "expected a number, found " + NodeTypeName(node));
    }
    if (!std::isfinite(value)) Fail(key, "is not finite");
    return value;
  }

 private:
  const std::filesystem::path& path_;
  std::string prefix_;
  const toml::table& table_;
};

std::string ReadFileText(const std::filesystem::path& path) {
  std::error_code status;
  if (!std::filesystem::exists(path, status)) throw core::FileError(path, "no such file");
  if (std::filesystem::is_directory(path, status)) throw core::FileError(path, "is a folder, not a board file");
  if (!std::filesystem::is_regular_file(path, status)) throw core::FileError(path, "is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, status);
  if (status) throw core::FileError(path, "cannot read its size: " + status.message());
  if (size > kMaxBoardFileBytes) {
    throw core::FileError(path, "is " + std::to_string(size) + " bytes, more than a board file can be (" +
                                    std::to_string(kMaxBoardFileBytes) + ")");
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw core::FileError(path, "cannot be opened");
  std::string text(static_cast<std::size_t>(size), '\0');
  stream.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(stream.gcount()) != size) throw core::FileError(path, "cannot be read");
  return text;
}

[[noreturn]] void FailSyntax(const std::filesystem::path& path, const toml::parse_error& error) {
  std::string description(error.description());
  std::replace(description.begin(), description.end(), '\n', ' ');
  throw core::FileError(path, "TOML syntax error at line " + std::to_string(error.source().begin.line) +
                                  ", column " + std::to_string(error.source().begin.column) + ": " +
                                  Printable(description));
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

void ReadMetadata(const std::filesystem::path& path, const toml::table& root) {
  const toml::node* node = root.get("metadata");
  if (node == nullptr) throw core::FileError(path, "metadata: missing (expected a [metadata] table)");
  if (!node->is_table()) throw core::FileError(path, "metadata: expected a table, found " + NodeTypeName(*node));
  const KeyReader metadata(path, "metadata.", *node->as_table());
  metadata.RejectUnknownKeys({"format", "version"});
  const std::string format = metadata.String("format");
  if (format != kFormatName) {
    metadata.Fail("format", Quoted(format) + " is not " + std::string(kFormatName));
  }
  const std::int64_t version = metadata.Integer("version", metadata.Require("version"));
  if (version != kFormatVersion) {
    metadata.Fail("version", std::to_string(version) + " is not supported (this opticap reads version " +
                                 std::to_string(kFormatVersion) + ")");
  }
}

int Count(const KeyReader& reader, std::string_view key, std::int64_t min, std::int64_t max) {
  const std::int64_t value = reader.Integer(key, reader.Require(key));
  if (value < min || value > max) {
    reader.Fail(key, std::to_string(value) + " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return static_cast<int>(value);
}

// Shortest text that reads back to the same double, always with a '.' or an
// exponent so that TOML reads a float.
std::string FormatDouble(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

core::CalibrationBoard ReadBoardFile(const std::filesystem::path& path) {
  const std::string text = ReadFileText(path);
  const toml::table root = ParseToml(text, path);
  const KeyReader reader(path, "", root);
  reader.RejectUnknownKeys(
      {"kind", "family", "rows", "cols", "tag_size_m", "tag_spacing", "first_tag_id", "metadata"});
  ReadMetadata(path, root);

  core::CalibrationBoard board;
  const std::string kind_name = reader.String("kind");
  const std::optional<core::BoardKind> kind = core::ParseBoardKind(kind_name);
  if (!kind) reader.Fail("kind", Quoted(kind_name) + " is not aprilgrid or chessboard");
  board.kind = *kind;

  const int min_count = board.kind == core::BoardKind::kChessboard ? 2 : 1;
  board.rows = Count(reader, "rows", min_count, kMaxCount);
  board.cols = Count(reader, "cols", min_count, kMaxCount);
  board.tag_size_m = reader.Number("tag_size_m");
  if (!(board.tag_size_m > 0.0)) reader.Fail("tag_size_m", "must be positive");

  if (board.kind == core::BoardKind::kChessboard) {
    for (std::string_view key : {"family", "tag_spacing", "first_tag_id"}) {
      if (reader.Find(key) != nullptr) reader.Fail(key, "does not apply to a chessboard");
    }
  } else {
    board.tag_family = reader.String("family");
    if (core::FindAprilTagFamily(board.tag_family) == nullptr) {
      reader.Fail("family", Quoted(board.tag_family) + " is not a libapriltag family");
    }
    board.tag_spacing = reader.Number("tag_spacing");
    if (!(board.tag_spacing > 0.0)) reader.Fail("tag_spacing", "must be positive");
    board.first_tag_id = 0;
    if (reader.Find("first_tag_id") != nullptr) {
      board.first_tag_id = Count(reader, "first_tag_id", 0, INT32_MAX);
    }
  }
  try {
    board.Check();
  } catch (const core::Error& error) {
    // Check's message starts with "board <field>:", the key's name.
    std::string message = error.what();
    if (message.rfind("board ", 0) == 0) message.erase(0, 6);
    throw core::FileError(path, message);
  }
  return board;
}

void WriteBoardFile(const core::CalibrationBoard& board, const std::filesystem::path& path) {
  try {
    board.Check();
  } catch (const core::Error& error) {
    throw core::FileError(path, std::string("cannot write the board: ") + error.what());
  }
  std::string text = "# opticap calibration board (docs/formats.md, \"Calibration board file\")\n";
  text += "kind = \"" + std::string(core::BoardKindName(board.kind)) + "\"\n";
  if (board.kind == core::BoardKind::kAprilGrid) text += "family = \"" + board.tag_family + "\"\n";
  text += "rows = " + std::to_string(board.rows) + "\n";
  text += "cols = " + std::to_string(board.cols) + "\n";
  text += "tag_size_m = " + FormatDouble(board.tag_size_m) + "\n";
  if (board.kind == core::BoardKind::kAprilGrid) {
    text += "tag_spacing = " + FormatDouble(board.tag_spacing) + "\n";
    text += "first_tag_id = " + std::to_string(board.first_tag_id) + "\n";
  }
  text += "\n[metadata]\n";
  text += "format = \"" + std::string(kFormatName) + "\"\n";
  text += "version = " + std::to_string(kFormatVersion) + "\n";
  WriteFileAtomically(path, [&text](std::ostream& stream) { stream << text; });
}

}  // namespace opticap::io
