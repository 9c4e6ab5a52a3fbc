#include "opticap/synthetic/scene_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <toml++/toml.h>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::synthetic {
namespace {

namespace fs = std::filesystem;

// Every table of a scene file and its keys, described once and used both to
// read and to write: Describe*(visitor, options) calls visitor(key, field)
// for each field, so the reader and the writer cannot drift apart.
// `base` is the built-in scene a file starts from: read before the rest
// (ParseSceneToml), written as what fixes the scene's kind.
template <class Visitor>
void DescribeScene(Visitor& v, Scene& scene, std::string& base) {
  v("base", base);
  v("name", scene.name);
  v("seed", scene.seed);
  v("marker_diameter_m", scene.marker_diameter_m);
  v("dropped_frame_probability", scene.dropped_frame_probability);
}

template <class Visitor>
void DescribeSubject(Visitor& v, SubjectOptions& subject) {
  v("height_m", subject.height_m);
}

template <class Visitor>
void DescribeMotion(Visitor& v, SceneMotion& motion) {
  v("source", motion.source);
  v("kind", motion.procedural.kind);
  v("frame_count", motion.procedural.frame_count);
  v("path_radius_m", motion.procedural.path_radius_m);
  v("speed_m_per_s", motion.procedural.speed_m_per_s);
  v("file", motion.file);
  v("bvh_metres_per_unit", motion.bvh_metres_per_unit);
}

template <class Visitor>
void DescribeRig(Visitor& v, RigOptions& rig, std::filesystem::path& rig_file) {
  v("file", rig_file);
  v("camera_count", rig.camera_count);
  v("volume_m", rig.volume.size_m);
  v("image_size", rig.image_size);
  v("horizontal_fov_deg", rig.horizontal_fov_deg);
  v("mount_distance_m", rig.mount_distance_m);
  v("mount_height_m", rig.mount_height_m);
  v("principal_point_offset_px", rig.principal_point_offset_px);
  v("focal_jitter", rig.focal_jitter);
  v("distortion", rig.distortion);
  v("k1_min", rig.k1_min);
  v("k1_max", rig.k1_max);
  v("k2_min", rig.k2_min);
  v("k2_max", rig.k2_max);
  v("k3_min", rig.k3_min);
  v("k3_max", rig.k3_max);
  v("tangential_min", rig.tangential_min);
  v("tangential_max", rig.tangential_max);
  v("frame_rate_hz", rig.frame_rate_hz);
  v("max_time_offset_s", rig.max_time_offset_s);
  v("placement_jitter_m", rig.placement_jitter_m);
  v("roll_jitter_deg", rig.roll_jitter_deg);
}

template <class Visitor>
void DescribeImaging(Visitor& v, ImagingOptions& imaging) {
  v("format", imaging.format);
  v("psf_sigma_px", imaging.psf_sigma_px);
  v("peak_level", imaging.peak_level);
  v("reference_distance_m", imaging.reference_distance_m);
  v("distance_falloff", imaging.distance_falloff);
  v("background_level", imaging.background_level);
  v("noise", imaging.noise);
  v("noise_sigma", imaging.noise_sigma);
  v("full_well_electrons", imaging.full_well_electrons);
  v("exposure", imaging.exposure);
  v("clip_whole_pixels", imaging.clip_whole_pixels);
  v("supersampling", imaging.supersampling);
  v("camera_threshold", imaging.camera_threshold);
}

template <class Visitor>
void DescribeVisibility(Visitor& v, VisibilityOptions& visibility) {
  v("body_occlusion", visibility.body_occlusion);
  v("marker_occlusion", visibility.marker_occlusion);
  v("image_margin_px", visibility.image_margin_px);
  v("marker_occlusion_fraction", visibility.marker_occlusion_fraction);
}

template <class Visitor>
void DescribeGhosts(Visitor& v, GhostOptions& ghosts) {
  v("enabled", ghosts.enabled);
  v("static_per_camera", ghosts.static_per_camera);
  v("moving_per_camera", ghosts.moving_per_camera);
  v("radius_px_min", ghosts.radius_px_min);
  v("radius_px_max", ghosts.radius_px_max);
  v("level", ghosts.level);
  v("moving_period_frames", ghosts.moving_period_frames);
}

template <class Visitor>
void DescribeCalibration(Visitor& v, CalibrationSceneOptions& calibration) {
  v("wand_marker_count", calibration.wand_marker_count);
  v("wand_frame_count", calibration.wand_wave.frame_count);
  v("wand_inset_m", calibration.wand_wave.inset_m);
  v("lframe_marker_count", calibration.lframe_marker_count);
  v("lframe_frame_count", calibration.lframe_frame_count);
  v("floor_board", calibration.floor_board);
}

template <class Visitor>
void DescribeBoard(Visitor& v, core::CalibrationBoard& board) {
  v("kind", board.kind);
  v("family", board.tag_family);
  v("rows", board.rows);
  v("cols", board.cols);
  v("tag_size_m", board.tag_size_m);
  v("tag_spacing", board.tag_spacing);
  v("first_tag_id", board.first_tag_id);
  v("corner_squares", board.corner_squares);
  v("dictionary", board.aruco_dictionary);
  v("marker_size_m", board.marker_size_m);
  v("legacy_layout", board.legacy_layout);
}

template <class Visitor>
void DescribeBoardImaging(Visitor& v, BoardImagingOptions& imaging) {
  v("format", imaging.format);
  v("white_level", imaging.white_level);
  v("black_level", imaging.black_level);
  v("background_level", imaging.background_level);
  v("supersampling", imaging.supersampling);
  v("psf_sigma_px", imaging.psf_sigma_px);
  v("noise", imaging.noise);
  v("noise_sigma", imaging.noise_sigma);
}

template <class Visitor>
void DescribeBoardPoses(Visitor& v, BoardPoseOptions& poses) {
  v("views_per_camera", poses.views_per_camera);
  v("shared_views", poses.shared_views);
  v("min_fill", poses.min_fill);
  v("max_fill", poses.max_fill);
  v("max_tilt_deg", poses.max_tilt_deg);
  v("max_roll_deg", poses.max_roll_deg);
  v("max_view_angle_deg", poses.max_view_angle_deg);
  v("min_tag_px", poses.min_tag_px);
  v("floor_clearance_m", poses.floor_clearance_m);
}

// Calls describe(visitor, part) for each table of `scene`, with its name.
template <class Visitor>
void DescribeTables(Visitor& v, Scene& scene, std::string& base) {
  v.Table("scene", [&](auto& t) { DescribeScene(t, scene, base); });
  v.Table("subject", [&](auto& t) { DescribeSubject(t, scene.subject); });
  v.Table("motion", [&](auto& t) { DescribeMotion(t, scene.motion); });
  v.Table("rig", [&](auto& t) { DescribeRig(t, scene.rig, scene.rig_file); });
  v.Table("imaging", [&](auto& t) { DescribeImaging(t, scene.imaging); });
  v.Table("visibility", [&](auto& t) { DescribeVisibility(t, scene.visibility); });
  v.Table("ghosts", [&](auto& t) { DescribeGhosts(t, scene.ghosts); });
  v.Table("calibration", [&](auto& t) { DescribeCalibration(t, scene.calibration); });
  v.Table("calibration.board", [&](auto& t) { DescribeBoard(t, scene.calibration.board); });
  v.Table("calibration.board_imaging", [&](auto& t) { DescribeBoardImaging(t, scene.calibration.board_imaging); });
  v.Table("calibration.board_poses", [&](auto& t) { DescribeBoardPoses(t, scene.calibration.board_poses); });
}

// Text forms of the enumerations.
std::string_view ToText(MotionSource source) { return ToString(source); }
std::string_view ToText(MotionKind kind) { return ToString(kind); }
std::string_view ToText(core::PixelFormat format) { return format == core::PixelFormat::kMono16 ? "mono16" : "mono8"; }
std::string_view ToText(core::BoardKind kind) { return core::BoardKindName(kind); }
std::string_view ToText(core::ArucoDictionary dictionary) { return core::ArucoDictionaryName(dictionary); }

std::optional<MotionSource> FromText(std::string_view text, MotionSource*) {
  for (MotionSource s : {MotionSource::kProcedural, MotionSource::kBvh, MotionSource::kC3dReplay}) {
    if (ToString(s) == text) return s;
  }
  return std::nullopt;
}
std::optional<MotionKind> FromText(std::string_view text, MotionKind*) { return ParseMotionKind(text); }
std::optional<core::PixelFormat> FromText(std::string_view text, core::PixelFormat*) {
  if (text == "mono8") return core::PixelFormat::kMono8;
  if (text == "mono16") return core::PixelFormat::kMono16;
  return std::nullopt;
}
std::optional<core::BoardKind> FromText(std::string_view text, core::BoardKind*) { return core::ParseBoardKind(text); }
std::optional<core::ArucoDictionary> FromText(std::string_view text, core::ArucoDictionary*) {
  return core::ParseArucoDictionary(text);
}
const char* Choices(MotionSource*) { return "procedural, bvh, c3d"; }
const char* Choices(MotionKind*) { return "tpose, rom, walk, jog, jump"; }
const char* Choices(core::PixelFormat*) { return "mono8, mono16"; }
const char* Choices(core::BoardKind*) { return "aprilgrid, chessboard, charuco"; }
const char* Choices(core::ArucoDictionary*) { return "OpenCV's names, e.g. DICT_4X4_50, DICT_5X5_100, DICT_6X6_250, DICT_APRILTAG_36h11"; }

// --- Reading -------------------------------------------------------------

class TableReader {
 public:
  TableReader(const toml::table& table, std::string name, const fs::path& path, const fs::path& base_folder)
      : table_(table), name_(std::move(name)), path_(path), base_folder_(base_folder) {}

  void operator()(std::string_view key, double& value) {
    if (const toml::node* node = Find(key)) value = Number(*node, key);
  }
  void operator()(std::string_view key, std::optional<double>& value) {
    if (const toml::node* node = Find(key)) value = Number(*node, key);
  }
  void operator()(std::string_view key, int& value) {
    if (const toml::node* node = Find(key)) {
      const std::int64_t integer = Integer(*node, key);
      if (integer < std::numeric_limits<int>::min() || integer > std::numeric_limits<int>::max()) {
        Fail(key, "is out of range");
      }
      value = static_cast<int>(integer);
    }
  }
  void operator()(std::string_view key, std::uint64_t& value) {
    if (const toml::node* node = Find(key)) {
      const std::int64_t integer = Integer(*node, key);
      if (integer < 0) Fail(key, "must be >= 0");
      value = static_cast<std::uint64_t>(integer);
    }
  }
  void operator()(std::string_view key, bool& value) {
    if (const toml::node* node = Find(key)) {
      const auto flag = node->value<bool>();
      if (!node->is_boolean() || !flag) Fail(key, "must be true or false");
      value = *flag;
    }
  }
  void operator()(std::string_view key, std::string& value) {
    if (const toml::node* node = Find(key)) value = Text(*node, key);
  }
  void operator()(std::string_view key, fs::path& value) {
    if (const toml::node* node = Find(key)) {
      const fs::path file = Text(*node, key);
      value = file.is_absolute() || file.empty() ? file : base_folder_ / file;
    }
  }
  void operator()(std::string_view key, Eigen::Vector3d& value) {
    if (const toml::node* node = Find(key)) {
      const toml::array* array = node->as_array();
      if (!array || array->size() != 3) Fail(key, "must be an array of 3 numbers");
      for (int i = 0; i < 3; ++i) value[i] = Number(*array->get(static_cast<std::size_t>(i)), key);
    }
  }
  void operator()(std::string_view key, core::ImageSize& value) {
    if (const toml::node* node = Find(key)) {
      const toml::array* array = node->as_array();
      if (!array || array->size() != 2) Fail(key, "must be [width, height]");
      const std::int64_t width = Integer(*array->get(0), key);
      const std::int64_t height = Integer(*array->get(1), key);
      if (width <= 0 || height <= 0 || width > 65536 || height > 65536) Fail(key, "sides must be in 1..65536");
      value = {static_cast<int>(width), static_cast<int>(height)};
    }
  }
  template <class Enum>
    requires std::is_enum_v<Enum>
  void operator()(std::string_view key, Enum& value) {
    if (const toml::node* node = Find(key)) {
      const std::string text = Text(*node, key);
      const std::optional<Enum> parsed = FromText(text, static_cast<Enum*>(nullptr));
      if (!parsed) Fail(key, "is '" + text + "', not one of " + Choices(static_cast<Enum*>(nullptr)));
      value = *parsed;
    }
  }

  // Throws for any key of the table no Describe function named.
  void RejectUnknownKeys() const {
    for (const auto& [key, node] : table_) {
      if (node.is_table()) continue;  // sub-tables are checked on their own
      if (!used_.contains(std::string(key.str()))) {
        throw core::FileError(path_, "[" + name_ + "] has no key '" + std::string(key.str()) + "'");
      }
    }
  }

 private:
  const toml::node* Find(std::string_view key) {
    used_.insert(std::string(key));
    return table_.get(key);
  }
  [[noreturn]] void Fail(std::string_view key, const std::string& problem) const {
    throw core::FileError(path_, "[" + name_ + "] " + std::string(key) + " " + problem);
  }
  double Number(const toml::node& node, std::string_view key) const {
    double value = 0.0;
    if (const auto floating = node.value_exact<double>()) {
      value = *floating;
    } else if (const auto integer = node.value_exact<std::int64_t>()) {
      value = static_cast<double>(*integer);
    } else {
      Fail(key, "must be a number");
    }
    if (!std::isfinite(value)) Fail(key, "must be finite");
    return value;
  }
  std::int64_t Integer(const toml::node& node, std::string_view key) const {
    const auto integer = node.value_exact<std::int64_t>();
    if (!integer) Fail(key, "must be an integer");
    return *integer;
  }
  std::string Text(const toml::node& node, std::string_view key) const {
    const auto text = node.value_exact<std::string>();
    if (!text) Fail(key, "must be a string");
    return *text;
  }

  const toml::table& table_;
  std::string name_;
  const fs::path& path_;
  const fs::path& base_folder_;
  std::set<std::string, std::less<>> used_;
};

class SceneReader {
 public:
  SceneReader(const toml::table& root, const fs::path& path) : root_(root), path_(path), folder_(path.parent_path()) {}

  template <class Describe>
  void Table(std::string_view dotted_name, const Describe& describe) {
    known_.insert(std::string(dotted_name));
    const toml::node* node = root_.at_path(dotted_name).node();
    if (!node) return;
    const toml::table* table = node->as_table();
    if (!table) throw core::FileError(path_, "'" + std::string(dotted_name) + "' must be a table");
    TableReader reader(*table, std::string(dotted_name), path_, folder_);
    describe(reader);
    reader.RejectUnknownKeys();
  }

  // Throws for a table no Describe function named.
  void RejectUnknownTables() const { CheckTables(root_, ""); }

 private:
  void CheckTables(const toml::table& table, const std::string& prefix) const {
    for (const auto& [key, node] : table) {
      if (!node.is_table()) {
        if (prefix.empty()) throw core::FileError(path_, "key '" + std::string(key.str()) + "' must be in a table");
        continue;
      }
      const std::string name = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
      if (!known_.contains(name)) throw core::FileError(path_, "unknown table [" + name + "]");
      CheckTables(*node.as_table(), name);
    }
  }

  const toml::table& root_;
  const fs::path& path_;
  fs::path folder_;
  std::set<std::string, std::less<>> known_;
};

toml::table ParseToml(std::string_view text, const fs::path& path) {
#if TOML_EXCEPTIONS
  try {
    return toml::parse(text, path.string());
  } catch (const toml::parse_error& error) {
    std::string description(error.description());
    std::replace(description.begin(), description.end(), '\n', ' ');
    throw core::FileError(path, "TOML syntax error at line " + std::to_string(error.source().begin.line) + ": " +
                                    description);
  }
#else
  toml::parse_result result = toml::parse(text, path.string());
  if (!result) {
    std::string description(result.error().description());
    std::replace(description.begin(), description.end(), '\n', ' ');
    throw core::FileError(path, "TOML syntax error at line " + std::to_string(result.error().source().begin.line) +
                                    ": " + description);
  }
  return std::move(result).table();
#endif
}

// --- Writing -------------------------------------------------------------

std::string FormatNumber(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

std::string Quoted(std::string_view text) {
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      quoted += '\\';
      quoted += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\u%04x", static_cast<unsigned char>(c));
      quoted += escape;
    } else {
      quoted += c;
    }
  }
  return quoted + "\"";
}

class TableWriter {
 public:
  explicit TableWriter(std::string& out) : out_(out) {}

  void operator()(std::string_view key, double value) { Line(key, FormatNumber(value)); }
  void operator()(std::string_view key, const std::optional<double>& value) {
    if (value) Line(key, FormatNumber(*value));
  }
  void operator()(std::string_view key, int value) { Line(key, std::to_string(value)); }
  void operator()(std::string_view key, std::uint64_t value) { Line(key, std::to_string(value)); }
  void operator()(std::string_view key, bool value) { Line(key, value ? "true" : "false"); }
  void operator()(std::string_view key, const std::string& value) { Line(key, Quoted(value)); }
  void operator()(std::string_view key, const fs::path& value) {
    if (!value.empty()) Line(key, Quoted(value.string()));
  }
  void operator()(std::string_view key, const Eigen::Vector3d& value) {
    std::string array = "[";
    for (int i = 0; i < 3; ++i) {
      if (i > 0) array += ", ";
      array += FormatNumber(value[i]);
    }
    array += ']';
    Line(key, array);
  }
  void operator()(std::string_view key, const core::ImageSize& value) {
    std::string array = "[";
    array += std::to_string(value.width_px);
    array += ", ";
    array += std::to_string(value.height_px);
    array += ']';
    Line(key, array);
  }
  template <class Enum>
    requires std::is_enum_v<Enum>
  void operator()(std::string_view key, Enum value) {
    Line(key, Quoted(ToText(value)));
  }

 private:
  void Line(std::string_view key, const std::string& value) {
    out_ += key;
    out_ += " = ";
    out_ += value;
    out_ += '\n';
  }
  std::string& out_;
};

class SceneWriter {
 public:
  explicit SceneWriter(std::string& out) : out_(out) {}
  template <class Describe>
  void Table(std::string_view name, const Describe& describe) {
    if (!out_.empty()) out_ += '\n';
    out_ += "[";
    out_ += name;
    out_ += "]\n";
    TableWriter writer(out_);
    describe(writer);
  }

 private:
  std::string& out_;
};

}  // namespace

Scene ParseSceneToml(std::string_view text, const fs::path& display_path) {
  const toml::table root = ParseToml(text, display_path);
  // The built-in scene the file starts from.
  std::string base = "walk";
  if (const toml::node* node = root.at_path("scene.base").node()) {
    const auto name = node->value_exact<std::string>();
    if (!name) throw core::FileError(display_path, "[scene] base must be a string");
    base = *name;
  }
  Scene scene;
  try {
    scene = BuiltInScene(base);
  } catch (const core::Error& error) {
    throw core::FileError(display_path, std::string("[scene] base: ") + error.what());
  }
  if (base == "calibration") scene.kind = SceneKind::kCalibration;
  SceneReader reader(root, display_path);
  DescribeTables(reader, scene, base);
  reader.RejectUnknownTables();
  // A file that does not name its scene names it.
  if (!root.at_path("scene.name").node()) scene.name = display_path.stem().string();
  try {
    scene.Check();
  } catch (const core::FileError&) {
    throw;
  } catch (const core::Error& error) {
    throw core::FileError(display_path, error.what());
  }
  return scene;
}

Scene ReadSceneFile(const fs::path& path) {
  std::error_code status;
  if (fs::is_directory(path, status)) throw core::FileError(path, "is a folder, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::FileError(path, "cannot open the scene file");
  // Scene files are short; a huge one is a mistake.
  constexpr std::uintmax_t kMaxBytes = 1 << 20;
  if (fs::file_size(path, status) > kMaxBytes) throw core::FileError(path, "is over 1 MiB, too large for a scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseSceneToml(text.str(), path);
}

std::string FormatSceneToml(const Scene& scene_in) {
  Scene scene = scene_in;
  std::string out =
      "# opticap synthetic scene (docs/synthetic.md). `opticap synth --scene` with this file\n"
      "# renders the same capture again.\n";
  std::string tables;
  SceneWriter writer(tables);
  std::string base = scene.kind == SceneKind::kCalibration ? "calibration" : "walk";
  DescribeTables(writer, scene, base);
  return out + tables;
}

void WriteSceneFile(const Scene& scene, const fs::path& path) {
  const std::string text = FormatSceneToml(scene);
  io::WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace opticap::synthetic
