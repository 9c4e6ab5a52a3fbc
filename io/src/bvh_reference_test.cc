// Real BVH files from public sources (../shared/data/bvh, see PROVENANCE.md
// there) against world joint positions from Blender's own BVH importer
// (<file>.joints.csv: frame,joint,x,y,z; frame = index from 0; End Sites as
// "<Parent>/EndSite"; the file's own axes and units, single precision).
//
// Size of a skeleton, for tolerances: the diagonal of the bounding box of
// all joint and End Site positions in the first frame, taken from the
// reference CSV. (The extent of the OFFSET-only reference pose along the up
// axis would not do: the Bandai file's bones point along X in the reference
// pose and its hips' OFFSET lies 4.5 m away from where its position channels
// put them.)

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_summary.h"
#include "opticap/io/bvh_writer.h"

namespace opticap::io {
namespace {

const std::filesystem::path kFolder = std::filesystem::path(OPTICAP_SHARED_DATA_DIR) / "bvh";

std::vector<std::filesystem::path> BvhFiles() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kFolder)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::filesystem::path CsvOf(const std::filesystem::path& bvh) {
  return std::filesystem::path(bvh).replace_extension(".joints.csv");
}

// frame → joint name → position.
using Reference = std::map<int, std::map<std::string, Eigen::Vector3d>>;

Reference ReadReference(const std::filesystem::path& path) {
  std::ifstream stream(path);
  std::string line;
  std::getline(stream, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  EXPECT_EQ(line, "frame,joint,x,y,z") << path;
  Reference reference;
  while (std::getline(stream, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    // frame, joint, x, y, z
    const std::vector<std::string> fields = testing::SplitFields(line, ',');
    EXPECT_GE(fields.size(), 5u) << line;
    if (fields.size() < 5) continue;
    reference[std::stoi(fields[0])][fields[1]] =
        Eigen::Vector3d(std::stod(fields[2]), std::stod(fields[3]), std::stod(fields[4]));
  }
  return reference;
}

double BoundingBoxDiagonal(const std::vector<Eigen::Vector3d>& positions) {
  Eigen::Vector3d low = Eigen::Vector3d::Constant(INFINITY), high = Eigen::Vector3d::Constant(-INFINITY);
  for (const Eigen::Vector3d& position : positions) {
    low = low.cwiseMin(position);
    high = high.cwiseMax(position);
  }
  return (high - low).norm();
}

double BoundingBoxDiagonal(const std::map<std::string, Eigen::Vector3d>& positions) {
  std::vector<Eigen::Vector3d> values;
  for (const auto& [name, position] : positions) values.push_back(position);
  return BoundingBoxDiagonal(values);
}

#define SKIP_WITHOUT_DATA()                                                                          \
  if (!std::filesystem::is_directory(kFolder)) {                                                     \
    GTEST_SKIP() << "real BVH files not found at " << kFolder                                         \
                 << " (set OPTICAP_SHARED_DATA_DIR); this test checks nothing without them";          \
  }

TEST(BvhReference, WorldPositionsMatchBlendersImporter) {
  SKIP_WITHOUT_DATA();
  int compared_files = 0;
  for (const std::filesystem::path& path : BvhFiles()) {
    if (!std::filesystem::exists(CsvOf(path))) continue;
    SCOPED_TRACE(path.filename().string());
    const BvhFile file = ReadBvh(path);
    const Reference reference = ReadReference(CsvOf(path));
    ASSERT_EQ(static_cast<int>(reference.size()), file.frame_count);
    ASSERT_EQ(reference.begin()->first, 0);
    ASSERT_EQ(reference.rbegin()->first, file.frame_count - 1);
    const double height = BoundingBoxDiagonal(reference.begin()->second);
    ASSERT_GT(height, 0.0);

    double max_error = 0.0;
    std::string worst;
    for (const auto& [frame, expected] : reference) {
      const std::vector<Eigen::Vector3d> positions = BvhJointPositions(file, frame);
      ASSERT_EQ(expected.size(), file.joints.size()) << "frame " << frame;
      for (std::size_t j = 0; j < file.joints.size(); ++j) {
        const auto it = expected.find(file.joints[j].name);
        ASSERT_NE(it, expected.end()) << file.joints[j].name << " missing from the reference, frame " << frame;
        const double error = (positions[j] - it->second).norm();
        if (error > max_error) {
          max_error = error;
          worst = file.joints[j].name + " frame " + std::to_string(frame);
        }
      }
    }
    std::cout << path.filename().string() << ": " << reference.size() << " frames, " << file.joints.size()
              << " joints and End Sites, size " << height << " file units; max error " << max_error
              << " file units = " << max_error / height << " of the size (" << worst << ")\n";
    EXPECT_LE(max_error, 1e-4 * height) << worst;
    ++compared_files;
  }
  EXPECT_GE(compared_files, 3) << "expected reference CSVs for at least 3 files in " << kFolder;
}

// Counts from PROVENANCE.md's table.
TEST(BvhReference, ReadsWhatProvenanceDescribes) {
  SKIP_WITHOUT_DATA();
  struct Expected {
    const char* file;
    int frames;
    double rate_hz;
    int joints;
    int end_sites;
    const char* orders;  // "ORDER:count ...", alphabetical
  };
  const Expected expected[] = {
      {"bandai_bow_active_001_zxy_6ch.bvh", 128, 30, 22, 5, "ZXY:22"},
      {"pymo_meredith_walk_xyz_1064f.bvh", 1064, 120, 23, 7, "XYZ:23"},
      {"cmu_12_01_walk_zyx.bvh", 524, 120, 31, 7, "ZYX:31"},
      {"pybvh_example_mixed_orders_zup.bvh", 75, 30, 24, 5, "XYZ:4 XZY:16 YZX:2 ZYX:2"},
  };
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.file);
    const BvhFile file = ReadBvh(kFolder / e.file);
    const BvhSummary summary = SummarizeBvh(file);
    EXPECT_EQ(summary.frame_count, e.frames);
    EXPECT_NEAR(summary.rate_hz, e.rate_hz, 0.01);
    EXPECT_EQ(summary.joint_count, e.joints);
    EXPECT_EQ(summary.end_site_count, e.end_sites);
    EXPECT_EQ(summary.root_count, 1);
    std::map<std::string, int> counts;
    for (const BvhRotationOrderCount& order : summary.rotation_orders) counts[order.order] = order.joint_count;
    std::string orders;
    for (const auto& [order, count] : counts) orders += (orders.empty() ? "" : " ") + order + ":" + std::to_string(count);
    EXPECT_EQ(orders, e.orders);
  }
  // Bandai: six channels on every joint.
  const BvhFile bandai = ReadBvh(kFolder / "bandai_bow_active_001_zxy_6ch.bvh");
  EXPECT_EQ(SummarizeBvh(bandai).position_channel_joint_count, 22);
  EXPECT_EQ(bandai.channel_count, 22 * 6);
}

TEST(BvhReference, ReadsTheFileWithoutReferencePlausibly) {
  SKIP_WITHOUT_DATA();
  const BvhFile file = ReadBvh(kFolder / "pymo_meredith_walk_xyz_1064f.bvh");
  EXPECT_EQ(file.frame_count, 1064);  // as the name says
  EXPECT_DOUBLE_EQ(file.frame_time_s, 0.008333);
  EXPECT_EQ(file.channel_count, 6 + 22 * 3);
  EXPECT_EQ(file.values.size(), 1064u * 72u);
  // The root's OFFSET (11.2666 35.4190 -54.3259) is replaced by its position
  // channels.
  EXPECT_EQ(file.joints[0].offset, Eigen::Vector3d(11.2666, 35.4190, -54.3259));
  const std::vector<Eigen::Vector3d> first = BvhJointPositions(file, 0);
  EXPECT_EQ(first[0], Eigen::Vector3d(file.Value(0, 0, 0), file.Value(0, 0, 1), file.Value(0, 0, 2)));

  // Rigid bones: every joint stays at its OFFSET's length from its parent;
  // the head stays above both feet (the file is Y up); the hips keep their
  // height within a band while walking a path of several body sizes.
  const int head = file.FindJoint("Head");
  const int left_foot = file.FindJoint("LeftFoot");
  const int right_foot = file.FindJoint("RightFoot");
  ASSERT_GE(head, 0);
  ASSERT_GE(left_foot, 0);
  ASSERT_GE(right_foot, 0);
  const double size = BoundingBoxDiagonal(first);
  EXPECT_GT(size, 10.0);
  EXPECT_LT(size, 1000.0);
  double max_bone_error = 0.0;
  double path_length = 0.0;
  double low_hips = INFINITY, high_hips = -INFINITY;
  Eigen::Vector3d previous_root = first[0];
  for (int frame = 0; frame < file.frame_count; ++frame) {
    const std::vector<Eigen::Vector3d> positions = BvhJointPositions(file, frame);
    for (std::size_t j = 1; j < file.joints.size(); ++j) {
      const double length = (positions[j] - positions[file.joints[j].parent]).norm();
      max_bone_error = std::max(max_bone_error, std::abs(length - file.joints[j].offset.norm()));
    }
    EXPECT_GT(positions[head].y(), positions[left_foot].y() + 0.3 * size) << frame;
    EXPECT_GT(positions[head].y(), positions[right_foot].y() + 0.3 * size) << frame;
    path_length += std::hypot(positions[0].x() - previous_root.x(), positions[0].z() - previous_root.z());
    previous_root = positions[0];
    low_hips = std::min(low_hips, positions[0].y());
    high_hips = std::max(high_hips, positions[0].y());
  }
  EXPECT_LT(max_bone_error, 1e-9 * size);
  EXPECT_GT(path_length, 3.0 * size);
  EXPECT_LT(high_hips - low_hips, 0.3 * size);
}

// read → opticap skeleton and motion → write (same orders, units and up
// axis) → read: the same channels and values, and the same world positions.
TEST(BvhReference, RoundTripKeepsChannelValuesAndPositions) {
  SKIP_WITHOUT_DATA();
  for (const std::filesystem::path& path : BvhFiles()) {
    const BvhFile file = ReadBvh(path);
    // Files with position channels on every joint are written back so.
    bool every_joint_moves = true;
    for (const BvhJoint& joint : file.joints) {
      if (!joint.end_site && std::none_of(joint.channels.begin(), joint.channels.end(), IsPosition)) {
        every_joint_moves = false;
      }
    }
    for (const BvhUpAxis up : {BvhUpAxis::kY, BvhUpAxis::kZ}) {
      SCOPED_TRACE(path.filename().string() + " up " + std::string(ToString(up)));
      const BvhMotion motion = MotionFromBvh(file, {0.01, up});
      BvhWriteOptions options;
      options.joint_rotation_orders = motion.rotation_orders;
      options.file_units_per_metre = 100.0;
      options.up_axis = up;
      if (every_joint_moves) options.position_channels = BvhPositionChannels::kEveryJoint;
      std::ostringstream stream;
      WriteBvh(stream, motion.skeleton, motion.motion, options);
      const BvhFile again = ReadBvhFromString(stream.str(), "round_trip.bvh");

      ASSERT_EQ(again.joints.size(), file.joints.size());
      for (std::size_t j = 0; j < file.joints.size(); ++j) {
        EXPECT_EQ(again.joints[j].name, file.joints[j].name);
        EXPECT_EQ(again.joints[j].parent, file.joints[j].parent);
        EXPECT_EQ(again.joints[j].channels, file.joints[j].channels) << file.joints[j].name;
        EXPECT_LT((again.joints[j].offset - file.joints[j].offset).norm(), 1e-12 * (1 + file.joints[j].offset.norm()));
      }
      ASSERT_EQ(again.frame_count, file.frame_count);
      EXPECT_NEAR(again.frame_time_s, file.frame_time_s, 1e-15);
      ASSERT_EQ(again.values.size(), file.values.size());
      double max_value_error = 0.0;
      for (std::size_t i = 0; i < file.values.size(); ++i) {
        max_value_error = std::max(max_value_error, std::abs(again.values[i] - file.values[i]) / (1 + std::abs(file.values[i])));
      }
      EXPECT_LT(max_value_error, 1e-9);

      double max_position_error = 0.0;
      double size = 0.0;
      for (int frame = 0; frame < file.frame_count; ++frame) {
        const std::vector<Eigen::Vector3d> expected = BvhJointPositions(file, frame);
        const std::vector<Eigen::Vector3d> actual = BvhJointPositions(again, frame);
        if (frame == 0) size = BoundingBoxDiagonal(expected);
        for (std::size_t j = 0; j < expected.size(); ++j) {
          max_position_error = std::max(max_position_error, (actual[j] - expected[j]).norm());
        }
      }
      EXPECT_LT(max_position_error, 1e-9 * size);
      std::cout << path.filename().string() << " up " << ToString(up) << ": round trip max channel error "
                << max_value_error << " (relative), max position error " << max_position_error << " file units\n";
    }
  }
}

}  // namespace
}  // namespace opticap::io
