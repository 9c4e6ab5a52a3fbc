#include "opticap/io/rig_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <set>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>
#include <toml++/toml.h>

#include "opticap/core/error.h"
#include "opticap/core/natural_order.h"
#include "opticap/io/atomic_file.h"
#include "rodrigues.h"
#include "toml_document.h"

namespace opticap::io {
namespace {

constexpr std::uintmax_t kMaxRigFileBytes = 16u << 20;  // a rig of 1000 cameras is ~1 MB
constexpr std::int64_t kMaxImageSide = 1 << 20;
constexpr int kRigFormatVersion = 1;
constexpr std::string_view kRigFormatName = "opticap-rig";
// How far quaternion_wxyz may be from the rotation the Rodrigues vector
// gives (largest difference of rotation-matrix entries): far above the
// rounding of a file opticap wrote, far below any real edit.
constexpr double kQuaternionAgreement = 1e-9;

// "[name] ", printable: how messages name a table. (Built by appending: GCC
// 12 warns, wrongly, about "[" + std::string temporaries.)
std::string TablePrefix(std::string_view table_name) {
  std::string prefix = "[";
  prefix += Printable(table_name);
  prefix += "] ";
  return prefix;
}

// [cam_N.calibration]: what the calibration that wrote the file measured.
core::CameraCalibrationQuality ReadCalibrationQuality(const std::filesystem::path& path, const std::string& table_name,
                                                      const toml::table& table) {
  const TomlTableReader reader(path, TablePrefix(table_name + ".calibration"), table);
  reader.RejectUnknownKeys(
      {"image_rms_px", "world_rms_mm", "observations", "coverage", "position_sigma_mm", "orientation_sigma_deg"});
  core::CameraCalibrationQuality quality;
  const auto non_negative = [&reader](std::string_view key) {
    const double value = reader.Number(key, reader.Require(key));
    if (value < 0.0) reader.Fail(key, "must not be negative");
    return value;
  };
  quality.image_rms_px = non_negative("image_rms_px");
  quality.world_rms_mm = non_negative("world_rms_mm");
  quality.observations = reader.WholeNumber("observations", reader.Require("observations"));
  if (quality.observations < 0) reader.Fail("observations", "must not be negative");
  quality.coverage = non_negative("coverage");
  if (quality.coverage > 1.0) reader.Fail("coverage", "must be at most 1");
  for (const auto& [key, sigma] : {std::pair{"position_sigma_mm", &quality.position_sigma_mm},
                                   std::pair{"orientation_sigma_deg", &quality.orientation_sigma_deg}}) {
    const std::vector<double> values = reader.Numbers(key, reader.Require(key), {3});
    for (int i = 0; i < 3; ++i) {
      if (values[static_cast<std::size_t>(i)] < 0.0) reader.Fail(key, "must not be negative");
      (*sigma)[i] = values[static_cast<std::size_t>(i)];
    }
  }
  return quality;
}

core::Camera ReadCamera(const std::filesystem::path& path, const std::string& table_name, const toml::table& table) {
  const TomlTableReader reader(path, TablePrefix(table_name), table);
  core::Camera camera;

  camera.name = reader.String("name", reader.Require("name"));
  if (camera.name.empty()) reader.Fail("name", "is empty");

  const toml::array& size = reader.Array("size", reader.Require("size"), {2});
  const std::int64_t width = reader.WholeNumber("size[0]", size[0]);
  const std::int64_t height = reader.WholeNumber("size[1]", size[1]);
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide) {
    reader.Fail("size", "width and height must be in [1, " + std::to_string(kMaxImageSide) + "], found " +
                            std::to_string(width) + " x " + std::to_string(height));
  }
  camera.image_size = {static_cast<int>(width), static_cast<int>(height)};

  const toml::array& rows = reader.Array("matrix", reader.Require("matrix"), {3});
  std::array<std::array<double, 3>, 3> k{};
  for (std::size_t r = 0; r < 3; ++r) {
    const std::vector<double> row = reader.Numbers("matrix[" + std::to_string(r) + "]", rows[r], {3});
    std::copy(row.begin(), row.end(), k[r].begin());
  }
  if (k[1][0] != 0.0 || k[2][0] != 0.0 || k[2][1] != 0.0 || k[2][2] != 1.0) {
    reader.Fail("matrix", "expected [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]");
  }
  if (!(k[0][0] > 0.0) || !(k[1][1] > 0.0)) reader.Fail("matrix", "focal lengths fx, fy must be positive");
  camera.intrinsics = {k[0][0], k[1][1], k[0][2], k[1][2], k[0][1]};

  std::size_t expected_coefficients = 0;  // any of 4, 5, 8 when no model is named
  if (const toml::node* model = reader.Find("model")) {
    const std::string name = reader.String("model", *model);
    if (name == "opencv5") {
      expected_coefficients = 5;
    } else if (name == "opencv8") {
      expected_coefficients = 8;
    } else {
      reader.Fail("model", "unknown camera model '" + Printable(name) + "' (expected opencv5 or opencv8)");
    }
  }
  const std::vector<double> coefficients = reader.Numbers("distortions", reader.Require("distortions"), {4, 5, 8});
  if (expected_coefficients != 0 && coefficients.size() != expected_coefficients) {
    reader.Fail("distortions", "model " + std::string(expected_coefficients == 5 ? "opencv5" : "opencv8") +
                                   " has " + std::to_string(expected_coefficients) + " coefficients, found " +
                                   std::to_string(coefficients.size()));
  }
  camera.distortion = core::Distortion::FromCoefficients(coefficients.data(), static_cast<int>(coefficients.size()));

  const std::vector<double> rotation = reader.Numbers("rotation", reader.Require("rotation"), {3});
  const Eigen::Vector3d rodrigues(rotation[0], rotation[1], rotation[2]);
  const Eigen::Quaterniond from_rodrigues = QuaternionFromRodrigues(rodrigues);
  if (!from_rodrigues.coeffs().allFinite() || !(std::abs(from_rodrigues.norm() - 1.0) < 1e-9)) {
    reader.Fail("rotation", "is not a usable Rodrigues vector");
  }
  camera.cam_from_world.rotation = from_rodrigues;
  if (const toml::node* quaternion_node = reader.Find("quaternion_wxyz")) {
    const std::vector<double> q = reader.Numbers("quaternion_wxyz", *quaternion_node, {4});
    const Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
    if (!(std::abs(quaternion.norm() - 1.0) < 1e-9)) reader.Fail("quaternion_wxyz", "is not a unit quaternion");
    const double difference =
        (quaternion.toRotationMatrix() - from_rodrigues.toRotationMatrix()).cwiseAbs().maxCoeff();
    if (!(difference < kQuaternionAgreement)) {
      reader.Fail("quaternion_wxyz", "disagrees with rotation (edited by another tool?); remove one of them");
    }
    camera.cam_from_world.rotation = quaternion;
  }

  const std::vector<double> translation = reader.Numbers("translation", reader.Require("translation"), {3});
  camera.cam_from_world.translation = {translation[0], translation[1], translation[2]};

  if (const toml::node* fisheye = reader.Find("fisheye")) {
    if (reader.Boolean("fisheye", *fisheye)) reader.Fail("fisheye", "fisheye lenses are not supported");
  }
  if (const toml::node* offset = reader.Find("time_offset_s")) {
    camera.time_offset_s = reader.Number("time_offset_s", *offset);
  }
  if (const toml::node* calibration = reader.Find("calibration")) {
    if (!calibration->is_table()) reader.Fail("calibration", "expected a table, found " + TomlTypeName(*calibration));
    camera.calibration = ReadCalibrationQuality(path, table_name, *calibration->as_table());
  }
  return camera;
}

void ReadMetadata(const std::filesystem::path& path, const toml::node& node, core::Rig& rig) {
  if (!node.is_table()) throw core::FileError(path, "metadata: expected a table, found " + TomlTypeName(node));
  const TomlTableReader reader(path, "[metadata] ", *node.as_table());
  if (const toml::node* format = reader.Find("format")) {
    const std::string name = reader.String("format", *format);
    if (name != kRigFormatName) reader.Fail("format", SingleQuoted(name) + " is not " + std::string(kRigFormatName));
    const std::int64_t version = reader.WholeNumber("version", reader.Require("version"));
    if (version < 1) reader.Fail("version", "must be 1 or more");
    if (version > kRigFormatVersion) {
      reader.Fail("version", std::to_string(version) + " is newer than this reader (" +
                                 std::to_string(kRigFormatVersion) + "); update opticap");
    }
  }
  if (const toml::node* units = reader.Find("units")) {
    const std::string name = reader.String("units", *units);
    if (name != "m") reader.Fail("units", SingleQuoted(name) + " is not supported (translations are in metres, \"m\")");
  }
  if (const toml::node* rate = reader.Find("frame_rate_hz")) {
    rig.frame_rate_hz = reader.Number("frame_rate_hz", *rate);
    if (rig.frame_rate_hz < 0.0) reader.Fail("frame_rate_hz", "must not be negative");
  }
}

std::string CheckedRigProblem(const core::Rig& rig) {
  if (rig.cameras.empty()) return "a rig file needs at least one camera";
  try {
    rig.Check();
  } catch (const core::Error& error) {
    return error.what();
  }
  return {};
}

}  // namespace

core::Rig ParseRigToml(std::string_view text, const std::filesystem::path& path) {
  const toml::table document = ParseToml(text, path);

  std::vector<std::pair<std::string, const toml::table*>> camera_tables;
  core::Rig rig;
  for (const auto& [key, node] : document) {
    const std::string name(key.str());
    if (name == "metadata") {
      ReadMetadata(path, node, rig);
    } else if (node.is_table() && node.as_table()->contains("matrix")) {
      camera_tables.emplace_back(name, node.as_table());
    } else if (node.is_table()) {
      // A camera whose matrix went missing must not vanish from the rig.
      for (const char* key : {"distortions", "rotation", "translation", "size"}) {
        if (node.as_table()->contains(key)) {
          throw core::FileError(path,
                                TablePrefix(name) + "matrix: missing (the table has the other keys of a camera)");
        }
      }
    }
  }
  if (camera_tables.empty()) throw core::FileError(path, "no camera tables (tables with a 'matrix' key)");
  std::stable_sort(camera_tables.begin(), camera_tables.end(),
                   [](const auto& a, const auto& b) { return core::NaturalLess(a.first, b.first); });

  std::set<std::string> names;
  for (const auto& [table_name, table] : camera_tables) {
    core::Camera camera = ReadCamera(path, table_name, *table);
    if (!names.insert(camera.name).second) {
      throw core::FileError(path, TablePrefix(table_name) + "name: " + SingleQuoted(camera.name) +
                                      " is the name of an earlier camera too");
    }
    camera.id = core::CameraId(static_cast<std::int32_t>(rig.cameras.size()));
    rig.cameras.push_back(std::move(camera));
  }
  if (const std::string problem = CheckedRigProblem(rig); !problem.empty()) throw core::FileError(path, problem);
  return rig;
}

core::Rig ReadRigFile(const std::filesystem::path& path) {
  return ParseRigToml(ReadTomlText(path, "rig file", kMaxRigFileBytes), path);
}

std::string FormatRigToml(const core::Rig& rig) {
  if (const std::string problem = CheckedRigProblem(rig); !problem.empty()) throw core::Error(problem);
  std::ostringstream out;
  out << "# opticap rig calibration: one table per camera, in the layout anipose and\n"
         "# Pose2Sim read. rotation (Rodrigues vector, radians) and translation\n"
         "# (metres) are cam_from_world: p_in_cam = R p_in_world + t, as OpenCV.\n"
         "# World frame right-handed, Z up, floor z = 0. See docs/formats.md.\n";
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const core::Camera& camera = rig.cameras[i];
    const core::Intrinsics& k = camera.intrinsics;
    const core::Distortion& d = camera.distortion;
    const Eigen::Quaterniond& q = camera.cam_from_world.rotation;
    const Eigen::Vector3d rodrigues = RodriguesFromQuaternion(q);
    const Eigen::Vector3d& t = camera.cam_from_world.translation;
    const bool rational = d.CoefficientCount() == 8;
    out << "\n[cam_" << i << "]\n";
    out << "name = " << TomlQuoted(camera.name) << "\n";
    out << "size = [" << camera.image_size.width_px << ", " << camera.image_size.height_px << "]\n";
    out << "matrix = [" << FormatTomlFloats({k.fx_px, k.skew, k.cx_px}) << ", "
        << FormatTomlFloats({0.0, k.fy_px, k.cy_px}) << ", " << FormatTomlFloats({0.0, 0.0, 1.0}) << "]\n";
    out << "distortions = "
        << (rational ? FormatTomlFloats({d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6})
                     : FormatTomlFloats({d.k1, d.k2, d.p1, d.p2, d.k3}))
        << "\n";
    out << "rotation = " << FormatTomlFloats({rodrigues.x(), rodrigues.y(), rodrigues.z()}) << "\n";
    out << "translation = " << FormatTomlFloats({t.x(), t.y(), t.z()}) << "\n";
    out << "fisheye = false\n";
    out << "model = \"" << (rational ? "opencv8" : "opencv5") << "\"\n";
    out << "quaternion_wxyz = " << FormatTomlFloats({q.w(), q.x(), q.y(), q.z()}) << "\n";
    out << "time_offset_s = " << FormatTomlFloat(camera.time_offset_s) << "\n";
    if (const std::optional<core::CameraCalibrationQuality>& quality = camera.calibration) {
      const Eigen::Vector3d& p = quality->position_sigma_mm;
      const Eigen::Vector3d& o = quality->orientation_sigma_deg;
      out << "\n[cam_" << i << ".calibration]  # opticap: what the calibration measured\n";
      out << "image_rms_px = " << FormatTomlFloat(quality->image_rms_px) << "\n";
      out << "world_rms_mm = " << FormatTomlFloat(quality->world_rms_mm) << "\n";
      out << "observations = " << quality->observations << "\n";
      out << "coverage = " << FormatTomlFloat(quality->coverage) << "\n";
      out << "position_sigma_mm = " << FormatTomlFloats({p.x(), p.y(), p.z()}) << "\n";
      out << "orientation_sigma_deg = " << FormatTomlFloats({o.x(), o.y(), o.z()}) << "\n";
    }
  }
  out << "\n[metadata]\n";
  out << "format = \"" << kRigFormatName << "\"\n";
  out << "version = " << kRigFormatVersion << "\n";
  out << "frame_rate_hz = " << FormatTomlFloat(rig.frame_rate_hz) << "\n";
  out << "units = \"m\"\n";
  return out.str();
}

void WriteRigFile(const core::Rig& rig, const std::filesystem::path& path) {
  WriteTomlFile(path, [&rig] { return FormatRigToml(rig); });
}

void WriteRigOpenCvYaml(const core::Rig& rig, const std::filesystem::path& path) {
  if (const std::string problem = CheckedRigProblem(rig); !problem.empty()) throw core::FileError(path, problem);
  std::string text;
  try {
    cv::FileStorage storage(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    storage << "format" << std::string(kRigFormatName);
    storage << "version" << kRigFormatVersion;
    storage << "frame_rate_hz" << rig.frame_rate_hz;
    storage << "camera_count" << static_cast<int>(rig.cameras.size());
    storage << "cameras" << "[";
    for (const core::Camera& camera : rig.cameras) {
      const Eigen::Matrix3d k = camera.intrinsics.Matrix();
      const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
      const Eigen::Vector3d rodrigues = RodriguesFromQuaternion(camera.cam_from_world.rotation);
      const Eigen::Vector3d& t = camera.cam_from_world.translation;
      const std::array<double, 8> all = camera.distortion.Coefficients();
      cv::Mat camera_matrix(3, 3, CV_64F), rotation_matrix(3, 3, CV_64F);
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) {
          camera_matrix.at<double>(row, col) = k(row, col);
          rotation_matrix.at<double>(row, col) = r(row, col);
        }
      }
      const int count = camera.distortion.CoefficientCount();
      cv::Mat distortion(1, count, CV_64F);
      for (int i = 0; i < count; ++i) distortion.at<double>(0, i) = all[static_cast<std::size_t>(i)];
      const cv::Mat rvec = (cv::Mat_<double>(3, 1) << rodrigues.x(), rodrigues.y(), rodrigues.z());
      const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
      storage << "{";
      storage << "name" << camera.name;
      storage << "image_width" << camera.image_size.width_px;
      storage << "image_height" << camera.image_size.height_px;
      storage << "camera_matrix" << camera_matrix;
      storage << "distortion_coefficients" << distortion;
      storage << "rvec" << rvec;
      storage << "tvec" << tvec;
      storage << "rotation_matrix" << rotation_matrix;
      storage << "time_offset_s" << camera.time_offset_s;
      storage << "}";
    }
    storage << "]";
    text = storage.releaseAndGetString();
  } catch (const cv::Exception& error) {
    throw core::FileError(path, std::string("OpenCV cannot write the rig: ") + error.what());
  }
  WriteFileAtomically(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

}  // namespace opticap::io
