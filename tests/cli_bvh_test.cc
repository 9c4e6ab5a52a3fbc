// `opticap convert` on the real BVH files: world joint positions against
// Blender's own importer (../shared/data/bvh/<file>.joints.csv), and
// re-export with another order, scale and up axis.

#include <charconv>
#include <cstdio>
#include <cmath>
#include <map>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "csv_table.h"
#include "run_command.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

double ParseDouble(const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) throw std::runtime_error("not a number: " + text);
  return value;
}

using JointPositions = std::map<std::pair<int, std::string>, Eigen::Vector3d>;

JointPositions ReadJointCsv(const std::filesystem::path& path) {
  const CsvTable table = ReadCsv(path);
  if (table.header != std::vector<std::string>{"frame", "joint", "x", "y", "z"}) {
    throw std::runtime_error(path.string() + ": unexpected header");
  }
  JointPositions positions;
  for (const auto& row : table.rows) {
    positions[{std::stoi(row[0]), row[1]}] = {ParseDouble(row[2]), ParseDouble(row[3]), ParseDouble(row[4])};
  }
  return positions;
}

// The skeleton's height: the extent of frame 0's joints along the file's up
// axis (known per file; every file here but the Z-up one is Y up).
double Height(const JointPositions& positions, int up_axis) {
  double low = INFINITY, high = -INFINITY;
  for (const auto& [key, position] : positions) {
    if (key.first != 0) continue;
    low = std::min(low, position[up_axis]);
    high = std::max(high, position[up_axis]);
  }
  return high - low;
}

int UpAxisOf(const std::filesystem::path& bvh) {
  return bvh.filename().string().find("_zup") != std::string::npos ? 2 : 1;
}

struct Comparison {
  std::size_t compared = 0;
  std::size_t missing = 0;
  double max_error = 0.0;
};

Comparison Compare(const JointPositions& expected, const JointPositions& actual,
                   const Eigen::Matrix3d& actual_from_expected = Eigen::Matrix3d::Identity(), double scale = 1.0) {
  Comparison comparison;
  for (const auto& [key, position] : expected) {
    const auto found = actual.find(key);
    if (found == actual.end()) {
      ++comparison.missing;
      continue;
    }
    ++comparison.compared;
    comparison.max_error = std::max(comparison.max_error, (actual_from_expected * position * scale - found->second).norm());
  }
  return comparison;
}

TEST(CliBvh, JointPositionsMatchBlendersImporter) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("bvh");
  const auto folder = MakeTempFolder("opticap-bvh-csv");
  int files = 0;
  for (const auto& bvh : SharedDataFiles("bvh", ".bvh")) {
    const auto reference = std::filesystem::path(bvh).replace_extension(".joints.csv");
    if (!std::filesystem::exists(reference)) continue;
    SCOPED_TRACE(bvh.filename().string());
    ++files;
    const auto csv = folder / "joints.csv";
    const CommandResult result = RunOpticap({"convert", bvh.string(), csv.string()});
    ASSERT_EQ(result.exit_status, 0) << result.err;
    const JointPositions expected = ReadJointCsv(reference);
    const JointPositions actual = ReadJointCsv(csv);
    const Comparison comparison = Compare(expected, actual);
    const double height = Height(expected, UpAxisOf(bvh));
    ASSERT_GT(height, 0.0);
    EXPECT_EQ(comparison.missing, 0u);
    EXPECT_EQ(actual.size(), expected.size());
    EXPECT_LE(comparison.max_error, 1e-4 * height)
        << "max error " << comparison.max_error << " for height " << height;
    std::printf("%-40s %zu positions, height %.4g, max error %.3g (%.2e of height)\n",
                bvh.filename().string().c_str(), comparison.compared, height, comparison.max_error,
                comparison.max_error / height);
  }
  EXPECT_GE(files, 3);
  std::filesystem::remove_all(folder);
}

// Re-export with another Euler order, a scale and the other up axis, then
// read back: the same world joint positions, scaled and turned as asked.
TEST(CliBvh, ReexportKeepsWorldJointPositions) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("bvh");
  const auto folder = MakeTempFolder("opticap-bvh-bvh");
  for (const auto& bvh : SharedDataFiles("bvh", ".bvh")) {
    SCOPED_TRACE(bvh.filename().string());
    const bool z_up = UpAxisOf(bvh) == 2;
    const auto original_csv = folder / "original.csv";
    ASSERT_EQ(RunOpticap({"convert", bvh.string(), original_csv.string()}).exit_status, 0);
    const JointPositions original = ReadJointCsv(original_csv);
    const double height = Height(original, UpAxisOf(bvh));

    struct Case {
      std::vector<std::string> options;
      double scale;
      bool flip;  // output up axis differs from the input's
    };
    const std::vector<Case> cases = {
        {{"--order", "XYZ"}, 1.0, false},
        {{"--order", "ZYX", "--scale", "10"}, 10.0, false},
        {{"--up", z_up ? "y" : "z", "--input-up", z_up ? "z" : "y"}, 1.0, true},
        {{}, 1.0, false},
    };
    for (const Case& c : cases) {
      SCOPED_TRACE(::testing::PrintToString(c.options));
      const auto out = folder / "out.bvh";
      const auto out_csv = folder / "out.csv";
      std::vector<std::string> args = {"convert", bvh.string(), out.string()};
      args.insert(args.end(), c.options.begin(), c.options.end());
      const CommandResult result = RunOpticap(args);
      ASSERT_EQ(result.exit_status, 0) << result.err;
      ASSERT_EQ(RunOpticap({"convert", out.string(), out_csv.string()}).exit_status, 0);
      // Y-up → Z-up is (x, y, z) → (x, -z, y); Z-up → Y-up is its inverse.
      Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
      if (c.flip) {
        const Eigen::Matrix3d z_from_y = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
        turn = z_up ? Eigen::Matrix3d(z_from_y.transpose()) : z_from_y;
      }
      const Comparison comparison = Compare(original, ReadJointCsv(out_csv), turn, c.scale);
      EXPECT_EQ(comparison.missing, 0u);
      EXPECT_LE(comparison.max_error, 1e-9 * height * c.scale) << comparison.max_error;
    }
  }
  std::filesystem::remove_all(folder);
}

TEST(CliBvh, InfoReportsTheHierarchy) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("bvh");
  const CommandResult result =
      RunOpticap({"info", "--json", (SharedDataDir() / "bvh" / "cmu_12_01_walk_zyx.bvh").string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  const nlohmann::json info = nlohmann::json::parse(result.out);
  // From the provenance table: 524 frames at 120 fps, 31 joints, 7 End Sites, ZYX.
  EXPECT_EQ(info["frames"], 524);
  EXPECT_EQ(info["joints"], 31);
  EXPECT_EQ(info["end_sites"], 7);
  EXPECT_NEAR(info["rate_hz"].get<double>(), 120.0, 0.01);
  ASSERT_EQ(info["rotation_orders"].size(), 1u);
  EXPECT_EQ(info["rotation_orders"][0]["order"], "ZYX");
  // root 6 + 30 joints × 3
  EXPECT_EQ(info["channels"], 96);
}

}  // namespace
}  // namespace opticap::tests
