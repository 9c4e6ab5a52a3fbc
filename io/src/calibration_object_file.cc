#include "opticap/io/calibration_object_file.h"

#include <cstdint>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "opticap/core/error.h"
#include "toml_document.h"

namespace opticap::io {
namespace {

constexpr std::uintmax_t kMaxObjectFileBytes = 1u << 20;  // a few hundred bytes in practice
constexpr std::int64_t kObjectFileVersion = 1;
constexpr std::size_t kMaxObjectMarkers = 1000;

void ReadObjectMetadata(const std::filesystem::path& path, const toml::table& root, std::string_view format_name) {
  const toml::node* node = root.get("metadata");
  if (node == nullptr) throw core::FileError(path, "metadata: missing (expected a [metadata] table)");
  if (!node->is_table()) throw core::FileError(path, "metadata: expected a table, found " + TomlTypeName(*node));
  const TomlTableReader metadata(path, "metadata.", *node->as_table());
  metadata.RejectUnknownKeys({"format", "version"});
  const std::string format = metadata.String("format", metadata.Require("format"));
  if (format != format_name) metadata.Fail("format", SingleQuoted(format) + " is not " + std::string(format_name));
  const std::int64_t version = metadata.Integer("version", metadata.Require("version"));
  if (version != kObjectFileVersion) {
    metadata.Fail("version", std::to_string(version) + " is not supported (this opticap reads version " +
                                 std::to_string(kObjectFileVersion) + ")");
  }
}

// Calls `read(reader, index)` for each table of the array `markers`.
template <typename ReadMarker>
void ForEachMarker(const std::filesystem::path& path, const TomlTableReader& root, ReadMarker read) {
  const toml::node& node = root.Require("markers");
  const toml::array* markers = node.as_array();
  if (markers == nullptr || markers->empty()) {
    root.Fail("markers", "expected an array of tables ([[markers]]) with one table per marker");
  }
  if (markers->size() > kMaxObjectMarkers) root.Fail("markers", "more than " + std::to_string(kMaxObjectMarkers) + " markers");
  for (std::size_t i = 0; i < markers->size(); ++i) {
    const std::string prefix = "markers[" + std::to_string(i) + "].";
    const toml::table* table = (*markers)[i].as_table();
    if (table == nullptr) throw core::FileError(path, prefix.substr(0, prefix.size() - 1) + ": expected a table");
    read(TomlTableReader(path, prefix, *table), i);
  }
}

template <typename Object>
Object Checked(const std::filesystem::path& path, Object object) {
  try {
    object.Check();
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  return object;
}

std::string MetadataText(std::string_view format_name) {
  return "\n[metadata]\nformat = \"" + std::string(format_name) + "\"\nversion = " +
         std::to_string(kObjectFileVersion) + "\n";
}

}  // namespace

core::CalibrationWand ReadWandFile(const std::filesystem::path& path) {
  const std::string text = ReadTomlText(path, "wand file", kMaxObjectFileBytes);
  const toml::table root = ParseToml(text, path);
  const TomlTableReader reader(path, "", root);
  reader.RejectUnknownKeys({"collinearity_tolerance_px", "ratio_tolerance", "markers", "metadata"});
  ReadObjectMetadata(path, root, "opticap-wand");
  core::CalibrationWand wand;
  if (const toml::node* node = reader.Find("collinearity_tolerance_px")) {
    wand.collinearity_tolerance_px = reader.Number("collinearity_tolerance_px", *node);
  }
  if (const toml::node* node = reader.Find("ratio_tolerance")) wand.ratio_tolerance = reader.Number("ratio_tolerance", *node);
  ForEachMarker(path, reader, [&wand](const TomlTableReader& marker, std::size_t) {
    marker.RejectUnknownKeys({"name", "position_m"});
    wand.marker_names.push_back(marker.String("name", marker.Require("name")));
    wand.positions_m.push_back(marker.Number("position_m", marker.Require("position_m")));
  });
  return Checked(path, std::move(wand));
}

core::CalibrationLFrame ReadLFrameFile(const std::filesystem::path& path) {
  const std::string text = ReadTomlText(path, "L-frame file", kMaxObjectFileBytes);
  const toml::table root = ParseToml(text, path);
  const TomlTableReader reader(path, "", root);
  reader.RejectUnknownKeys({"markers", "metadata"});
  ReadObjectMetadata(path, root, "opticap-lframe");
  core::CalibrationLFrame lframe;
  ForEachMarker(path, reader, [&lframe](const TomlTableReader& marker, std::size_t) {
    marker.RejectUnknownKeys({"name", "position_m"});
    lframe.marker_names.push_back(marker.String("name", marker.Require("name")));
    const std::vector<double> xyz = marker.Numbers("position_m", marker.Require("position_m"), {3});
    lframe.p_in_lframe.emplace_back(xyz[0], xyz[1], xyz[2]);
  });
  return Checked(path, std::move(lframe));
}

void WriteWandFile(const core::CalibrationWand& wand, const std::filesystem::path& path) {
  WriteTomlFile(path, [&wand] {
    wand.Check();
    std::string text = "# opticap calibration wand (docs/formats.md, \"Wand and L-frame files\")\n";
    text += "collinearity_tolerance_px = " + FormatTomlFloat(wand.collinearity_tolerance_px) + "\n";
    text += "ratio_tolerance = " + FormatTomlFloat(wand.ratio_tolerance) + "\n";
    for (int m = 0; m < wand.MarkerCount(); ++m) {
      text += "\n[[markers]]\nname = " + TomlQuoted(wand.marker_names[static_cast<std::size_t>(m)]) + "\n";
      text += "position_m = " + FormatTomlFloat(wand.positions_m[static_cast<std::size_t>(m)]) + "\n";
    }
    return text + MetadataText("opticap-wand");
  });
}

void WriteLFrameFile(const core::CalibrationLFrame& lframe, const std::filesystem::path& path) {
  WriteTomlFile(path, [&lframe] {
    lframe.Check();
    std::string text = "# opticap L-frame (docs/formats.md, \"Wand and L-frame files\")\n";
    for (int m = 0; m < lframe.MarkerCount(); ++m) {
      const Eigen::Vector3d& p = lframe.p_in_lframe[static_cast<std::size_t>(m)];
      text += "\n[[markers]]\nname = " + TomlQuoted(lframe.marker_names[static_cast<std::size_t>(m)]) + "\n";
      text += "position_m = " + FormatTomlFloats({p.x(), p.y(), p.z()}) + "\n";
    }
    return text + MetadataText("opticap-lframe");
  });
}

}  // namespace opticap::io
