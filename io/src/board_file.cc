#include "opticap/io/board_file.h"

#include <cstdint>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "toml_document.h"

namespace opticap::io {
namespace {

constexpr std::uintmax_t kMaxBoardFileBytes = 1u << 20;  // a board file is a few hundred bytes
constexpr std::string_view kBoardFormatName = "opticap-board";
constexpr std::int64_t kBoardFormatVersion = 1;
constexpr std::int64_t kMaxCount = 10000;  // rows or cols

void ReadMetadata(const std::filesystem::path& path, const toml::table& root) {
  const toml::node* node = root.get("metadata");
  if (node == nullptr) throw core::FileError(path, "metadata: missing (expected a [metadata] table)");
  if (!node->is_table()) throw core::FileError(path, "metadata: expected a table, found " + TomlTypeName(*node));
  const TomlTableReader metadata(path, "metadata.", *node->as_table());
  metadata.RejectUnknownKeys({"format", "version"});
  const std::string format = metadata.String("format", metadata.Require("format"));
  if (format != kBoardFormatName) {
    metadata.Fail("format", SingleQuoted(format) + " is not " + std::string(kBoardFormatName));
  }
  const std::int64_t version = metadata.Integer("version", metadata.Require("version"));
  if (version != kBoardFormatVersion) {
    metadata.Fail("version", std::to_string(version) + " is not supported (this opticap reads version " +
                                 std::to_string(kBoardFormatVersion) + ")");
  }
}

int Count(const TomlTableReader& reader, std::string_view key, std::int64_t min, std::int64_t max) {
  const std::int64_t value = reader.Integer(key, reader.Require(key));
  if (value < min || value > max) {
    reader.Fail(key, std::to_string(value) + " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return static_cast<int>(value);
}

}  // namespace

core::CalibrationBoard ReadBoardFile(const std::filesystem::path& path) {
  const std::string text = ReadTomlText(path, "board file", kMaxBoardFileBytes);
  const toml::table root = ParseToml(text, path);
  const TomlTableReader reader(path, "", root);
  reader.RejectUnknownKeys({"kind", "family", "rows", "cols", "tag_size_m", "tag_spacing", "first_tag_id",
                            "corner_squares", "dictionary", "marker_size_m", "legacy_layout", "metadata"});
  ReadMetadata(path, root);

  core::CalibrationBoard board;
  const std::string kind_name = reader.String("kind", reader.Require("kind"));
  const std::optional<core::BoardKind> kind = core::ParseBoardKind(kind_name);
  if (!kind) reader.Fail("kind", SingleQuoted(kind_name) + " is not aprilgrid, chessboard or charuco");
  board.kind = *kind;

  const int min_count = board.kind == core::BoardKind::kAprilGrid ? 1 : 2;
  board.rows = Count(reader, "rows", min_count, kMaxCount);
  board.cols = Count(reader, "cols", min_count, kMaxCount);
  board.tag_size_m = reader.Number("tag_size_m", reader.Require("tag_size_m"));
  if (!(board.tag_size_m > 0.0)) reader.Fail("tag_size_m", "must be positive");

  // The keys of the other kinds are rejected rather than ignored.
  auto reject = [&reader](std::initializer_list<std::string_view> keys, std::string_view kind_text) {
    for (std::string_view key : keys) {
      if (reader.Find(key) != nullptr) reader.Fail(key, "does not apply to " + std::string(kind_text));
    }
  };
  auto read_first_id = [&reader, &board] {
    board.first_tag_id = 0;
    if (reader.Find("first_tag_id") != nullptr) board.first_tag_id = Count(reader, "first_tag_id", 0, INT32_MAX);
  };
  if (board.kind == core::BoardKind::kChessboard) {
    reject({"family", "tag_spacing", "first_tag_id", "corner_squares", "dictionary", "marker_size_m",
            "legacy_layout"},
           "a chessboard");
  } else if (board.kind == core::BoardKind::kCharuco) {
    reject({"family", "tag_spacing", "corner_squares"}, "a ChArUco board");
    const std::string dictionary = reader.String("dictionary", reader.Require("dictionary"));
    const std::optional<core::ArucoDictionary> parsed = core::ParseArucoDictionary(dictionary);
    if (!parsed) reader.Fail("dictionary", SingleQuoted(dictionary) + " is not one of OpenCV's DICT_ names");
    board.aruco_dictionary = *parsed;
    board.marker_size_m = reader.Number("marker_size_m", reader.Require("marker_size_m"));
    if (!(board.marker_size_m > 0.0)) reader.Fail("marker_size_m", "must be positive");
    read_first_id();
    if (const toml::node* node = reader.Find("legacy_layout")) board.legacy_layout = reader.Boolean("legacy_layout", *node);
  } else {
    reject({"dictionary", "marker_size_m", "legacy_layout"}, "an AprilGrid");
    board.tag_family = reader.String("family", reader.Require("family"));
    if (core::FindAprilTagFamily(board.tag_family) == nullptr) {
      reader.Fail("family", SingleQuoted(board.tag_family) + " is not a libapriltag family");
    }
    board.tag_spacing = reader.Number("tag_spacing", reader.Require("tag_spacing"));
    if (!(board.tag_spacing > 0.0)) reader.Fail("tag_spacing", "must be positive");
    read_first_id();
    if (const toml::node* node = reader.Find("corner_squares")) {
      board.corner_squares = reader.Boolean("corner_squares", *node);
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
  text += "tag_size_m = " + FormatTomlFloat(board.tag_size_m) + "\n";
  if (board.kind == core::BoardKind::kAprilGrid) {
    text += "tag_spacing = " + FormatTomlFloat(board.tag_spacing) + "\n";
    text += "first_tag_id = " + std::to_string(board.first_tag_id) + "\n";
    if (board.corner_squares) text += "corner_squares = true\n";
  }
  if (board.kind == core::BoardKind::kCharuco) {
    text += "dictionary = \"" + std::string(core::ArucoDictionaryName(board.aruco_dictionary)) + "\"\n";
    text += "marker_size_m = " + FormatTomlFloat(board.marker_size_m) + "\n";
    text += "first_tag_id = " + std::to_string(board.first_tag_id) + "\n";
    if (board.legacy_layout) text += "legacy_layout = true\n";
  }
  text += "\n[metadata]\n";
  text += "format = \"" + std::string(kBoardFormatName) + "\"\n";
  text += "version = " + std::to_string(kBoardFormatVersion) + "\n";
  WriteFileAtomically(path, [&text](std::ostream& stream) { stream << text; });
}

}  // namespace opticap::io
