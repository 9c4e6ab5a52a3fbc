#include "opticap/io/body_template_file.h"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <system_error>
#include <vector>

#include <toml++/toml.h>

#include "opticap/core/error.h"
#include "opticap/core/euler.h"
#include "toml_document.h"

namespace opticap::io {
namespace {

constexpr std::uintmax_t kMaxBodyTemplateFileBytes = 4u << 20;  // the CMU template is ~10 kB
constexpr std::string_view kBodyTemplateFormatName = "opticap-body-template";
constexpr std::int64_t kBodyTemplateFormatVersion = 1;
// Bounds past which a number is a mistake, not a body.
constexpr double kMaxLengthM = 10.0;
constexpr double kMaxMarkerRadiusM = 0.1;
constexpr double kMaxAngleDeg = 360.0;
constexpr double kMaxWeight = 1e6;
constexpr std::size_t kMaxJoints = 1000;
constexpr std::size_t kMaxMarkers = 10000;
constexpr std::size_t kMaxCapsules = 10000;
constexpr std::size_t kMaxNameLength = 256;
// How far an axis may be from unit length: as core::BodyTemplate::Check.
constexpr double kUnitTolerance = 1e-9;
// Degrees to radians as the built-in templates convert them, so that a
// file's limits give the same radians.
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

constexpr std::array<core::JointType, 5> kJointTypes = {core::JointType::kFreeRoot, core::JointType::kBall,
                                                        core::JointType::kUniversal, core::JointType::kHinge,
                                                        core::JointType::kFixed};

std::optional<core::JointType> ParseJointType(std::string_view text) {
  for (const core::JointType type : kJointTypes) {
    if (core::ToString(type) == text) return type;
  }
  return std::nullopt;
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

bool SameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return SameBits(a.x(), b.x()) && SameBits(a.y(), b.y()) && SameBits(a.z(), b.z());
}

bool IsDefault(const core::JointLimits& limits) {
  const core::JointLimits defaults;
  return limits.enabled == defaults.enabled && limits.order == defaults.order &&
         SameBits(limits.min_rad, defaults.min_rad) && SameBits(limits.max_rad, defaults.max_rad);
}

// "joints[3] " or, once the name is known, "joints[3] (LeftLeg) ": how
// messages name an entry of an array of tables. (Built by appending: GCC 12
// warns, wrongly, about some std::string temporaries.)
std::string EntryPrefix(std::string_view array, std::size_t index, std::string_view name = {}) {
  std::string prefix(array);
  prefix += '[';
  prefix += std::to_string(index);
  prefix += "] ";
  if (!name.empty()) {
    prefix += '(';
    prefix += Printable(name);
    prefix += ") ";
  }
  return prefix;
}

std::string ReadName(const TomlTableReader& reader, std::string_view key, bool may_be_empty = false) {
  const std::string name = reader.String(key, reader.Require(key));
  if (name.empty() && !may_be_empty) reader.Fail(key, "is empty");
  if (name.size() > kMaxNameLength) reader.Fail(key, "is longer than " + std::to_string(kMaxNameLength) + " bytes");
  for (const char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7F) reader.Fail(key, SingleQuoted(name) + " holds a control character");
  }
  return name;
}

// " (line N)", the line of `key` in `table`, or "" when the parser did not
// record one: for messages that point at two places in a file.
std::string AtLine(const toml::table& table, std::string_view key) {
  const toml::node* node = table.get(key);
  if (node == nullptr || node->source().begin.line == 0) return "";
  std::string text = " (line ";
  text += std::to_string(node->source().begin.line);
  text += ')';
  return text;
}

// Adds the name of tables[index] (of the array of tables `array`, read by
// `reader`) to `names`; fails, naming both entries and their lines, when an
// earlier entry has it.
void AddUniqueName(std::map<std::string, std::size_t, std::less<>>& names, const std::string& name,
                   std::string_view array, const std::vector<const toml::table*>& tables, std::size_t index,
                   const TomlTableReader& reader) {
  const auto [at, inserted] = names.emplace(name, index);
  if (inserted) return;
  std::string problem = SingleQuoted(name);
  problem += AtLine(*tables[index], "name");
  problem += " is the name of ";
  problem += array;
  problem += '[';
  problem += std::to_string(at->second);
  problem += ']';
  problem += AtLine(*tables[at->second], "name");
  problem += " too";
  reader.Fail("name", problem);
}

Eigen::Vector3d ReadVector(const TomlTableReader& reader, std::string_view key, const toml::node& node) {
  const std::vector<double> values = reader.Numbers(key, node, {3});
  return {values[0], values[1], values[2]};
}

// A point or offset in metres, each coordinate within kMaxLengthM.
Eigen::Vector3d ReadPosition(const TomlTableReader& reader, std::string_view key) {
  const Eigen::Vector3d position = ReadVector(reader, key, reader.Require(key));
  if (!(position.cwiseAbs().maxCoeff() <= kMaxLengthM)) {
    reader.Fail(key, "a coordinate is beyond " + FormatTomlFloat(kMaxLengthM) + " m");
  }
  return position;
}

// A number in [min, max] (or (min, max] when min_exclusive).
double ReadBounded(const TomlTableReader& reader, std::string_view key, const toml::node& node, double min,
                   double max, bool min_exclusive) {
  const double value = reader.Number(key, node);
  if (value > max || value < min || (min_exclusive && value == min)) {
    reader.Fail(key, FormatTomlFloat(value) + " is outside " + (min_exclusive ? "(" : "[") + FormatTomlFloat(min) +
                         ", " + FormatTomlFloat(max) + "]");
  }
  return value;
}

Eigen::Vector3d ReadAxis(const TomlTableReader& reader, std::string_view key, const toml::node& node) {
  const Eigen::Vector3d axis = ReadVector(reader, key, node);
  const double length = axis.norm();
  if (length == 0.0) reader.Fail(key, "is zero (an axis needs a direction)");
  if (!(std::abs(length - 1.0) <= kUnitTolerance)) {
    reader.Fail(key, "is not a unit vector (length " + FormatTomlFloat(length) + "); write it normalised");
  }
  return axis;
}

// The entries of an array of tables ([[key]]); none when the key is absent.
std::vector<const toml::table*> TableArray(const std::filesystem::path& path, const toml::table& root,
                                           std::string_view key, std::size_t max_count) {
  std::vector<const toml::table*> tables;
  const toml::node* node = root.get(key);
  if (node == nullptr) return tables;
  const toml::array* array = node->as_array();
  const std::string name(key);
  if (array == nullptr) {
    throw core::FileError(path,
                          name + ": expected an array of tables ([[" + name + "]]), found " + TomlTypeName(*node));
  }
  if (array->size() > max_count) {
    throw core::FileError(path, name + ": " + std::to_string(array->size()) + " entries, more than " +
                                    std::to_string(max_count));
  }
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& entry = (*array)[i];
    if (!entry.is_table()) {
      throw core::FileError(path, name + "[" + std::to_string(i) + "]: expected a table, found " + TomlTypeName(entry));
    }
    tables.push_back(entry.as_table());
  }
  return tables;
}

struct TemplateHeader {
  std::string name;
  std::string marker_set_name;
  double height_m = 0.0;
  double marker_radius_m = 0.0;
};

TemplateHeader ReadHeader(const std::filesystem::path& path, const toml::table& root) {
  const toml::node* node = root.get("template");
  if (node == nullptr) throw core::FileError(path, "template: missing (expected a [template] table)");
  if (!node->is_table()) throw core::FileError(path, "template: expected a table, found " + TomlTypeName(*node));
  const TomlTableReader reader(path, "template.", *node->as_table());
  reader.RejectUnknownKeys({"format", "version", "name", "marker_set", "height_m", "marker_radius_m"});
  if (const toml::node* format = reader.Find("format")) {
    const std::string name = reader.String("format", *format);
    if (name != kBodyTemplateFormatName) reader.Fail("format", SingleQuoted(name) + " is not " + std::string(kBodyTemplateFormatName));
    const std::int64_t version = reader.Integer("version", reader.Require("version"));
    if (version != kBodyTemplateFormatVersion) {
      reader.Fail("version", std::to_string(version) + " is not supported (this opticap reads version " +
                                 std::to_string(kBodyTemplateFormatVersion) + ")");
    }
  } else if (reader.Find("version") != nullptr) {
    reader.Fail("version", "given without format");
  }
  TemplateHeader header;
  header.name = ReadName(reader, "name");
  header.marker_set_name = reader.Find("marker_set") ? ReadName(reader, "marker_set", true) : header.name;
  header.height_m = ReadBounded(reader, "height_m", reader.Require("height_m"), 0.0, kMaxLengthM, true);
  header.marker_radius_m =
      ReadBounded(reader, "marker_radius_m", reader.Require("marker_radius_m"), 0.0, kMaxMarkerRadiusM, false);
  return header;
}

std::string AngleProblem(double deg) {
  return FormatTomlFloat(deg) + " is outside [-" + FormatTomlFloat(kMaxAngleDeg) + ", " +
         FormatTomlFloat(kMaxAngleDeg) + "] degrees";
}

core::JointLimits ReadLimits(const TomlTableReader& joint_reader, const std::filesystem::path& path,
                             const std::string& prefix, core::JointType type) {
  const toml::node& node = joint_reader.Require("limits");
  if (!node.is_table()) joint_reader.Fail("limits", "expected a table, found " + TomlTypeName(node));
  const TomlTableReader reader(path, prefix + "limits.", *node.as_table());
  reader.RejectUnknownKeys({"enabled", "order", "min_deg", "max_deg"});
  core::JointLimits limits;
  limits.enabled = true;
  if (const toml::node* enabled = reader.Find("enabled")) limits.enabled = reader.Boolean("enabled", *enabled);
  if (const toml::node* order = reader.Find("order")) {
    const std::string text = reader.String("order", *order);
    const std::optional<core::EulerOrder> parsed = core::ParseEulerOrder(text);
    if (!parsed) reader.Fail("order", SingleQuoted(text) + " is not an Euler order (XYZ, ZXY, ...)");
    limits.order = *parsed;
  }
  // A hinge may list its one angle, a universal joint its two.
  const auto angles = [&](std::string_view key) {
    const toml::node& values = reader.Require(key);
    if (type == core::JointType::kHinge) return reader.Numbers(key, values, {1, 3});
    if (type == core::JointType::kUniversal) return reader.Numbers(key, values, {2, 3});
    return reader.Numbers(key, values, {3});
  };
  const std::vector<double> min_deg = angles("min_deg");
  const std::vector<double> max_deg = angles("max_deg");
  if (min_deg.size() != max_deg.size()) reader.Fail("max_deg", "must have as many values as min_deg");
  limits.min_rad.setZero();
  limits.max_rad.setZero();
  for (std::size_t i = 0; i < min_deg.size(); ++i) {
    // (Built by appending: GCC 12 warns, wrongly, about "[" + std::string.)
    std::string index = "[";
    index += std::to_string(i);
    index += ']';
    if (!(std::abs(min_deg[i]) <= kMaxAngleDeg)) reader.Fail("min_deg" + index, AngleProblem(min_deg[i]));
    if (!(std::abs(max_deg[i]) <= kMaxAngleDeg)) reader.Fail("max_deg" + index, AngleProblem(max_deg[i]));
    if (min_deg[i] > max_deg[i]) reader.Fail("min_deg" + index, "is greater than max_deg" + index);
    limits.min_rad[static_cast<int>(i)] = min_deg[i] * kRadPerDeg;
    limits.max_rad[static_cast<int>(i)] = max_deg[i] * kRadPerDeg;
  }
  return limits;
}

// Every joint's name, checked and unique, before the joints themselves:
// a parent named later is then told apart from one named nowhere.
std::map<std::string, std::size_t, std::less<>> JointNames(const std::filesystem::path& path,
                                                           const std::vector<const toml::table*>& tables) {
  std::map<std::string, std::size_t, std::less<>> names;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const TomlTableReader reader(path, EntryPrefix("joints", i), *tables[i]);
    AddUniqueName(names, ReadName(reader, "name"), "joints", tables, i, reader);
  }
  return names;
}

core::Joint ReadJoint(const std::filesystem::path& path, std::size_t index, const toml::table& table,
                      const std::map<std::string, std::size_t, std::less<>>& names) {
  core::Joint joint;
  joint.name = ReadName(TomlTableReader(path, EntryPrefix("joints", index), table), "name");
  const std::string prefix = EntryPrefix("joints", index, joint.name);
  const TomlTableReader reader(path, prefix, table);
  reader.RejectUnknownKeys({"name", "parent", "offset_m", "type", "axis_a", "axis_b", "limits"});

  const std::string parent = ReadName(reader, "parent", true);
  if (parent.empty()) {
    if (index != 0) reader.Fail("parent", "is empty, but only the first joint may be the root");
  } else {
    const auto found = names.find(parent);
    if (found == names.end()) reader.Fail("parent", SingleQuoted(parent) + " is no joint of the template");
    if (found->second == index) reader.Fail("parent", SingleQuoted(parent) + " is the joint itself");
    if (found->second > index) {
      reader.Fail("parent", SingleQuoted(parent) + " comes after its child (joints[" + std::to_string(found->second) +
                                "]); list parents first");
    }
    joint.parent = static_cast<int>(found->second);
  }

  joint.offset_in_parent = ReadPosition(reader, "offset_m");

  const std::string type_name = reader.String("type", reader.Require("type"));
  const std::optional<core::JointType> type = ParseJointType(type_name);
  if (!type) reader.Fail("type", SingleQuoted(type_name) + " is not free, ball, universal, hinge or fixed");
  joint.type = *type;

  const bool needs_a = joint.type == core::JointType::kHinge || joint.type == core::JointType::kUniversal;
  const bool needs_b = joint.type == core::JointType::kUniversal;
  if (const toml::node* axis = needs_a ? &reader.Require("axis_a") : reader.Find("axis_a")) {
    joint.axis_a = ReadAxis(reader, "axis_a", *axis);
  }
  if (const toml::node* axis = needs_b ? &reader.Require("axis_b") : reader.Find("axis_b")) {
    joint.axis_b = ReadAxis(reader, "axis_b", *axis);
  }
  if (reader.Find("limits") != nullptr) joint.limits = ReadLimits(reader, path, prefix, joint.type);
  return joint;
}

int JointOf(const TomlTableReader& reader, const core::Skeleton& skeleton) {
  const std::string name = ReadName(reader, "joint");
  const int joint = skeleton.FindJoint(name);
  if (joint < 0) reader.Fail("joint", SingleQuoted(name) + " is no joint of the template");
  return joint;
}

core::MarkerSet ReadMarkers(const std::filesystem::path& path, const toml::table& root,
                            const core::Skeleton& skeleton, std::string name) {
  core::MarkerSet marker_set;
  marker_set.name = std::move(name);
  std::map<std::string, std::size_t, std::less<>> names;
  const std::vector<const toml::table*> tables = TableArray(path, root, "markers", kMaxMarkers);
  for (std::size_t i = 0; i < tables.size(); ++i) {
    core::MarkerAttachment marker;
    marker.name = ReadName(TomlTableReader(path, EntryPrefix("markers", i), *tables[i]), "name");
    const TomlTableReader reader(path, EntryPrefix("markers", i, marker.name), *tables[i]);
    reader.RejectUnknownKeys({"name", "joint", "offset_m", "weight"});
    AddUniqueName(names, marker.name, "markers", tables, i, reader);
    marker.joint = JointOf(reader, skeleton);
    marker.offset_in_joint = ReadPosition(reader, "offset_m");
    if (const toml::node* weight = reader.Find("weight")) {
      marker.weight = ReadBounded(reader, "weight", *weight, 0.0, kMaxWeight, false);
    }
    marker_set.markers.push_back(std::move(marker));
  }
  return marker_set;
}

std::vector<core::BodyCapsule> ReadCapsules(const std::filesystem::path& path, const toml::table& root,
                                            const core::Skeleton& skeleton) {
  std::vector<core::BodyCapsule> capsules;
  const std::vector<const toml::table*> tables = TableArray(path, root, "capsules", kMaxCapsules);
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const TomlTableReader reader(path, EntryPrefix("capsules", i), *tables[i]);
    reader.RejectUnknownKeys({"joint", "a_m", "b_m", "radius_m"});
    core::BodyCapsule capsule;
    capsule.joint = JointOf(reader, skeleton);
    capsule.a_in_joint = ReadPosition(reader, "a_m");
    capsule.b_in_joint = ReadPosition(reader, "b_m");
    capsule.radius_m = ReadBounded(reader, "radius_m", reader.Require("radius_m"), 0.0, kMaxLengthM, true);
    capsules.push_back(capsule);
  }
  return capsules;
}

// The text of a value in degrees whose conversion to radians (as the reader
// makes it) gives `rad` exactly: the shortest decimal that does, else the
// nearest degree value (when no double does, which a template read from a
// file or built in never has).
std::string DegreesText(double rad) {
  const double guess = rad / kRadPerDeg;
  if (!std::isfinite(guess)) return FormatTomlFloat(guess);  // throws
  for (int precision = 1; precision <= 17; ++precision) {
    char buffer[64];
    const auto written = std::to_chars(buffer, buffer + sizeof(buffer), guess, std::chars_format::general, precision);
    double value = 0.0;
    const auto parsed = std::from_chars(buffer, written.ptr, value);
    if (written.ec == std::errc() && parsed.ec == std::errc() && SameBits(value * kRadPerDeg, rad)) {
      return FormatTomlFloat(value);
    }
  }
  double up = guess, down = guess;
  for (int step = 0; step < 8; ++step) {
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
    if (SameBits(up * kRadPerDeg, rad)) return FormatTomlFloat(up);
    if (SameBits(down * kRadPerDeg, rad)) return FormatTomlFloat(down);
  }
  return FormatTomlFloat(guess);
}

std::string VectorText(const Eigen::Vector3d& v) { return FormatTomlFloats({v.x(), v.y(), v.z()}); }

// How many of a joint's limit angles to write: a hinge's one or a universal
// joint's two when the rest are the +0 a reader fills in, else all three.
int LimitCount(const core::Joint& joint) {
  const core::JointLimits& limits = joint.limits;
  const auto zero_from = [&](int first) {
    for (int i = first; i < 3; ++i) {
      if (!SameBits(limits.min_rad[i], 0.0) || !SameBits(limits.max_rad[i], 0.0)) return false;
    }
    return true;
  };
  if (joint.type == core::JointType::kHinge && zero_from(1)) return 1;
  if (joint.type == core::JointType::kUniversal && zero_from(2)) return 2;
  return 3;
}

std::string LimitsText(const core::Joint& joint) {
  const core::JointLimits& limits = joint.limits;
  const int count = LimitCount(joint);
  std::string min_text = "[", max_text = "[";
  for (int i = 0; i < count; ++i) {
    if (i > 0) {
      min_text += ", ";
      max_text += ", ";
    }
    min_text += DegreesText(limits.min_rad[i]);
    max_text += DegreesText(limits.max_rad[i]);
  }
  return std::string("{ enabled = ") + (limits.enabled ? "true" : "false") + ", order = \"" +
         std::string(core::ToString(limits.order)) + "\", min_deg = " + min_text + "], max_deg = " + max_text + "] }";
}

std::string FormatUnchecked(const core::BodyTemplate& body) {
  const core::Skeleton& skeleton = body.skeleton;
  std::ostringstream out;
  out << "# opticap body template: skeleton, marker set and body capsules (docs/formats.md,\n"
         "# \"Body template file\"). Lengths in metres, limits in degrees. Joint offsets\n"
         "# are in the parent's frame, marker offsets and capsule ends in their joint's,\n"
         "# all in the T-pose (every local rotation the identity); world Z up.\n";
  out << "\n[template]\n";
  out << "format = \"" << kBodyTemplateFormatName << "\"\n";
  out << "version = " << kBodyTemplateFormatVersion << "\n";
  out << "name = " << TomlQuoted(body.name) << "\n";
  if (body.marker_set.name != body.name) out << "marker_set = " << TomlQuoted(body.marker_set.name) << "\n";
  out << "height_m = " << FormatTomlFloat(body.height_m) << "\n";
  out << "marker_radius_m = " << FormatTomlFloat(body.marker_radius_m) << "\n";
  for (const core::Joint& joint : skeleton.joints()) {
    out << "\n[[joints]]\n";
    out << "name = " << TomlQuoted(joint.name) << "\n";
    out << "parent = " << TomlQuoted(joint.parent < 0 ? std::string() : skeleton.joint(joint.parent).name) << "\n";
    out << "offset_m = " << VectorText(joint.offset_in_parent) << "\n";
    out << "type = \"" << core::ToString(joint.type) << "\"\n";
    const bool uses_a = joint.type == core::JointType::kHinge || joint.type == core::JointType::kUniversal;
    const bool uses_b = joint.type == core::JointType::kUniversal;
    if (uses_a || !SameBits(joint.axis_a, Eigen::Vector3d::UnitX())) {
      out << "axis_a = " << VectorText(joint.axis_a) << "\n";
    }
    if (uses_b || !SameBits(joint.axis_b, Eigen::Vector3d::UnitY())) {
      out << "axis_b = " << VectorText(joint.axis_b) << "\n";
    }
    if (!IsDefault(joint.limits)) out << "limits = " << LimitsText(joint) << "\n";
  }
  for (const core::MarkerAttachment& marker : body.marker_set.markers) {
    out << "\n[[markers]]\n";
    out << "name = " << TomlQuoted(marker.name) << "\n";
    out << "joint = " << TomlQuoted(skeleton.joint(marker.joint).name) << "\n";
    out << "offset_m = " << VectorText(marker.offset_in_joint) << "\n";
    out << "weight = " << FormatTomlFloat(marker.weight) << "\n";
  }
  for (const core::BodyCapsule& capsule : body.capsules) {
    out << "\n[[capsules]]\n";
    out << "joint = " << TomlQuoted(skeleton.joint(capsule.joint).name) << "\n";
    out << "a_m = " << VectorText(capsule.a_in_joint) << "\n";
    out << "b_m = " << VectorText(capsule.b_in_joint) << "\n";
    out << "radius_m = " << FormatTomlFloat(capsule.radius_m) << "\n";
  }
  return out.str();
}

std::string Joined(const std::vector<std::string_view>& names) {
  std::string text;
  for (const std::string_view name : names) {
    if (!text.empty()) text += ", ";
    text += name;
  }
  return text;
}

}  // namespace

core::BodyTemplate ParseBodyTemplateToml(std::string_view text, const std::filesystem::path& path) {
  const toml::table root = ParseToml(text, path);
  TomlTableReader(path, "", root).RejectUnknownKeys({"template", "joints", "markers", "capsules"});
  const TemplateHeader header = ReadHeader(path, root);

  const std::vector<const toml::table*> joint_tables = TableArray(path, root, "joints", kMaxJoints);
  if (joint_tables.empty()) throw core::FileError(path, "joints: missing (expected [[joints]] tables)");
  const auto names = JointNames(path, joint_tables);
  std::vector<core::Joint> joints;
  for (std::size_t i = 0; i < joint_tables.size(); ++i) joints.push_back(ReadJoint(path, i, *joint_tables[i], names));

  core::BodyTemplate body;
  try {
    body.name = header.name;
    body.height_m = header.height_m;
    body.marker_radius_m = header.marker_radius_m;
    body.skeleton = core::Skeleton(std::move(joints));
    body.marker_set = ReadMarkers(path, root, body.skeleton, header.marker_set_name);
    body.capsules = ReadCapsules(path, root, body.skeleton);
    body.Check();
  } catch (const core::FileError&) {
    throw;
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  return body;
}

core::BodyTemplate ReadBodyTemplateFile(const std::filesystem::path& path) {
  return ParseBodyTemplateToml(ReadTomlText(path, "body template file", kMaxBodyTemplateFileBytes), path);
}

std::string FormatBodyTemplateToml(const core::BodyTemplate& body) {
  body.Check();
  const std::string text = FormatUnchecked(body);
  // What is written must read back: the reader's bounds apply to writing too.
  try {
    ParseBodyTemplateToml(text, "(formatted)");
  } catch (const core::FileError& error) {
    throw core::Error("body template '" + body.name + "' cannot be written: " + error.problem());
  }
  return text;
}

void WriteBodyTemplateFile(const core::BodyTemplate& body, const std::filesystem::path& path) {
  WriteTomlFile(path, [&body] { return FormatBodyTemplateToml(body); });
}

core::BodyTemplate LoadBodyTemplate(std::string_view name_or_path) {
  for (const std::string_view name : core::BuiltInBodyTemplateNames()) {
    if (name_or_path == name) return core::BuiltInBodyTemplate(name);
  }
  const std::filesystem::path path{std::string(name_or_path)};
  std::error_code status;
  if (std::filesystem::exists(path, status) || path.extension() == ".toml") return ReadBodyTemplateFile(path);
  throw core::Error(SingleQuoted(name_or_path) + " is neither a built-in body template (" +
                    Joined(core::BuiltInBodyTemplateNames()) + ") nor a file");
}

}  // namespace opticap::io
