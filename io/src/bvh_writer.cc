#include "opticap/io/bvh_writer.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <Eigen/Geometry>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/bvh_file.h"

namespace opticap::io {
namespace {

constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

// How one skeleton joint appears in the file.
struct JointLayout {
  bool end_site = false;
  bool positions = false;
  core::EulerOrder order = core::EulerOrder::kZXY;
  int first_value = 0;  // among a frame's values
};

class NumberFormat {
 public:
  explicit NumberFormat(int significant_digits) : digits_(significant_digits) {}

  std::string_view operator()(double value) {
    value += 0.0;  // -0 is written as 0
    const auto result = digits_ == 0
                            ? std::to_chars(buffer_, buffer_ + sizeof buffer_, value)
                            : std::to_chars(buffer_, buffer_ + sizeof buffer_, value, std::chars_format::general, digits_);
    return std::string_view(buffer_, static_cast<std::size_t>(result.ptr - buffer_));
  }

 private:
  int digits_;
  char buffer_[64];
};

void CheckName(const std::string& name) {
  bool ok = !name.empty() && name.front() != ' ' && name.back() != ' ';
  for (std::size_t i = 0; ok && i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7f || c == '{' || c == '}' || (c == ' ' && name[i + 1] == ' ')) ok = false;
  }
  if (!ok) {
    throw core::Error("BVH writer: joint name '" + name +
                      "' cannot be written (empty, braces, control characters, or leading, trailing or repeated blanks)");
  }
}

void CheckFinite(double value, const std::string& what) {
  if (!std::isfinite(value)) throw core::Error("BVH writer: " + what + " is not finite");
}

// Everything the file holds, computed and checked before anything is written.
struct BvhLayout {
  std::vector<std::vector<int>> children;
  std::vector<JointLayout> joints;
  int frame_count = 0;
  int value_count = 0;               // per frame
  std::vector<double> values;        // frames × value_count
  std::vector<Eigen::Vector3d> offsets;  // file units and axes
  double frame_time_s = 0.0;
};

BvhLayout Prepare(const core::Skeleton& skeleton, const core::Motion& motion, const BvhWriteOptions& options) {
  options.Check();
  const int count = skeleton.JointCount();
  if (count == 0) throw core::Error("BVH writer: the skeleton has no joints");
  if (!options.joint_rotation_orders.empty() && static_cast<int>(options.joint_rotation_orders.size()) != count) {
    throw core::Error("BVH writer: " + std::to_string(options.joint_rotation_orders.size()) +
                      " joint rotation orders for " + std::to_string(count) + " joints");
  }
  if (!std::isfinite(motion.rate_hz) || motion.rate_hz <= 0.0) {
    throw core::Error("BVH writer: motion rate " + std::to_string(motion.rate_hz) + " Hz is not finite and > 0");
  }
  for (int f = 0; f < motion.FrameCount(); ++f) {
    const core::Pose& pose = motion.frames[f];
    if (static_cast<int>(pose.local_rotations.size()) != count ||
        static_cast<int>(pose.local_translations.size()) != count) {
      throw core::Error("BVH writer: frame " + std::to_string(f) + " has " +
                        std::to_string(pose.local_rotations.size()) + " rotations and " +
                        std::to_string(pose.local_translations.size()) + " translations for " +
                        std::to_string(count) + " joints");
    }
  }

  BvhLayout layout;
  layout.frame_count = motion.FrameCount();
  layout.frame_time_s = 1.0 / motion.rate_hz;
  CheckFinite(layout.frame_time_s, "frame time");
  layout.children.resize(count);
  for (int j = 0; j < count; ++j) {
    const int parent = skeleton.joint(j).parent;
    if (parent >= 0) layout.children[parent].push_back(j);
  }

  const Eigen::Matrix3d file_from_world = FileFromWorld(options.up_axis);
  const Eigen::Quaterniond file_from_world_rotation(file_from_world);
  const double scale = options.file_units_per_metre;
  layout.joints.resize(count);
  layout.offsets.resize(count);
  // End Sites: fixed leaves named as the reader names End Sites, counted in
  // child order per parent.
  for (int parent = 0; parent < count; ++parent) {
    int end_sites = 0;
    for (const int child : layout.children[parent]) {
      const core::Joint& joint = skeleton.joint(child);
      const std::string expected_name =
          skeleton.joint(parent).name + "/EndSite" + (end_sites > 0 ? std::to_string(end_sites + 1) : "");
      if (joint.type == core::JointType::kFixed && layout.children[child].empty() && joint.name == expected_name) {
        layout.joints[child].end_site = true;
        ++end_sites;
      }
    }
  }
  for (int j = 0; j < count; ++j) {
    const core::Joint& joint = skeleton.joint(j);
    JointLayout& out = layout.joints[j];
    if (!out.end_site) CheckName(joint.name);
    layout.offsets[j] = file_from_world * (joint.offset_in_parent * scale);
    for (int i = 0; i < 3; ++i) CheckFinite(layout.offsets[j][i], "offset of joint '" + joint.name + "' in file units");
    out.order = options.rotation_order;
    if (!options.joint_rotation_orders.empty() && options.joint_rotation_orders[j]) {
      out.order = *options.joint_rotation_orders[j];
    }
    if (out.end_site) continue;
    out.positions = joint.parent < 0 || options.position_channels == BvhPositionChannels::kEveryJoint;
    for (int f = 0; f < motion.FrameCount() && !out.positions; ++f) {
      out.positions = motion.frames[f].local_translations[j] != joint.offset_in_parent;
    }
  }

  // Values in file order: depth first from each root.
  std::vector<int> order;
  order.reserve(count);
  std::vector<std::pair<int, std::size_t>> stack;  // joint, next child
  for (int root = 0; root < count; ++root) {
    if (skeleton.joint(root).parent >= 0) continue;
    stack.emplace_back(root, 0);
    order.push_back(root);
    while (!stack.empty()) {
      auto& [joint, next] = stack.back();
      if (next == layout.children[joint].size()) {
        stack.pop_back();
        continue;
      }
      const int child = layout.children[joint][next++];
      order.push_back(child);
      stack.emplace_back(child, 0);
    }
  }
  for (const int j : order) {
    JointLayout& out = layout.joints[j];
    if (out.end_site) continue;
    out.first_value = layout.value_count;
    layout.value_count += out.positions ? 6 : 3;
  }

  layout.values.resize(static_cast<std::size_t>(motion.FrameCount()) * static_cast<std::size_t>(layout.value_count));
  for (int f = 0; f < motion.FrameCount(); ++f) {
    const core::Pose& pose = motion.frames[f];
    double* row = layout.values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(layout.value_count);
    for (int j = 0; j < count; ++j) {
      const JointLayout& out = layout.joints[j];
      if (out.end_site) continue;
      const std::string& name = skeleton.joint(j).name;
      double* values = row + out.first_value;
      if (out.positions) {
        const Eigen::Vector3d translation = file_from_world * (pose.local_translations[j] * scale);
        for (int i = 0; i < 3; ++i) {
          CheckFinite(translation[i], "translation of joint '" + name + "' in frame " + std::to_string(f));
          *values++ = translation[i];
        }
      }
      const Eigen::Quaterniond& rotation = pose.local_rotations[j];
      if (!rotation.coeffs().allFinite() || rotation.norm() == 0.0) {
        throw core::Error("BVH writer: rotation of joint '" + name + "' in frame " + std::to_string(f) +
                          " is not a finite non-zero quaternion");
      }
      const Eigen::Quaterniond in_file = file_from_world_rotation * rotation.normalized() *
                                         file_from_world_rotation.conjugate();
      const Eigen::Vector3d angles = core::EulerFromQuaternion(out.order, in_file) * kDegreesPerRadian;
      for (int i = 0; i < 3; ++i) *values++ = angles[i];
    }
  }
  return layout;
}

constexpr std::string_view kAxisLetters = "XYZ";

void WriteHierarchy(std::ostream& stream, const core::Skeleton& skeleton, const BvhLayout& layout,
                    NumberFormat& number) {
  const auto indent = [&](std::size_t depth) {
    for (std::size_t i = 0; i < depth; ++i) stream << '\t';
  };
  const auto write_offset = [&](int j, std::size_t depth) {
    indent(depth);
    stream << "OFFSET";
    for (int i = 0; i < 3; ++i) stream << ' ' << number(layout.offsets[j][i]);
    stream << '\n';
  };
  // Opens a joint's block: keyword, name, brace, OFFSET, CHANNELS.
  const auto open = [&](int j, std::size_t depth) {
    const JointLayout& out = layout.joints[j];
    indent(depth);
    if (out.end_site) {
      stream << "End Site\n";
    } else {
      stream << (skeleton.joint(j).parent < 0 ? "ROOT " : "JOINT ") << skeleton.joint(j).name << '\n';
    }
    indent(depth);
    stream << "{\n";
    write_offset(j, depth + 1);
    if (out.end_site) return;
    indent(depth + 1);
    stream << "CHANNELS " << (out.positions ? "6 Xposition Yposition Zposition" : "3");
    for (int i = 0; i < 3; ++i) stream << ' ' << kAxisLetters[core::EulerAxis(out.order, i)] << "rotation";
    stream << '\n';
  };

  stream << "HIERARCHY\n";
  std::vector<std::pair<int, std::size_t>> stack;  // joint, next child
  for (int root = 0; root < skeleton.JointCount(); ++root) {
    if (skeleton.joint(root).parent >= 0) continue;
    open(root, 0);
    stack.emplace_back(root, 0);
    while (!stack.empty()) {
      const std::size_t depth = stack.size();
      auto& [joint, next] = stack.back();
      if (next == layout.children[joint].size()) {
        stack.pop_back();
        indent(depth - 1);
        stream << "}\n";
        continue;
      }
      const int child = layout.children[joint][next++];
      open(child, depth);
      stack.emplace_back(child, 0);
    }
  }
}

void WriteLayout(std::ostream& stream, const core::Skeleton& skeleton, const BvhLayout& layout,
                 const BvhWriteOptions& options) {
  NumberFormat number(options.significant_digits);
  WriteHierarchy(stream, skeleton, layout, number);
  stream << "MOTION\n";
  stream << "Frames: " << layout.frame_count << '\n';
  stream << "Frame Time: " << number(layout.frame_time_s) << '\n';
  const auto width = static_cast<std::size_t>(layout.value_count);
  std::string line;
  for (int f = 0; f < layout.frame_count; ++f) {
    line.clear();
    const double* row = layout.values.data() + static_cast<std::size_t>(f) * width;
    for (std::size_t i = 0; i < width; ++i) {
      if (i != 0) line.push_back(' ');
      line += number(row[i]);
    }
    line.push_back('\n');
    stream.write(line.data(), static_cast<std::streamsize>(line.size()));
  }
}

}  // namespace

void BvhWriteOptions::Check() const {
  if (!std::isfinite(file_units_per_metre) || file_units_per_metre <= 0.0) {
    throw core::Error("BVH writer: file units per metre must be a finite number > 0, not " +
                      std::to_string(file_units_per_metre));
  }
  if (significant_digits < 0 || significant_digits > 17) {
    throw core::Error("BVH writer: significant digits must be 0 (shortest round trip) or 1 to 17, not " +
                      std::to_string(significant_digits));
  }
}

void WriteBvh(std::ostream& stream, const core::Skeleton& skeleton, const core::Motion& motion,
              const BvhWriteOptions& options) {
  WriteLayout(stream, skeleton, Prepare(skeleton, motion, options), options);
}

void WriteBvh(const std::filesystem::path& path, const core::Skeleton& skeleton, const core::Motion& motion,
              const BvhWriteOptions& options) {
  // Everything is checked before the disk is touched.
  const BvhLayout layout = Prepare(skeleton, motion, options);
  WriteFileAtomically(path, [&](std::ostream& stream) { WriteLayout(stream, skeleton, layout, options); });
}

}  // namespace opticap::io
