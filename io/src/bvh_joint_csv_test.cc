#include "opticap/io/bvh_joint_csv.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/io/bvh_reader.h"

namespace opticap::io {
namespace {

// Root with position channels and a Z rotation; a child one unit along X
// whose name holds a comma; its End Site two units along Y.
constexpr const char* kText =
    "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 4 Xposition Yposition Zposition Zrotation\n"
    " JOINT Left,Arm\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 0 2 0\n  }\n }\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.1\n"
    "0 0 0 0\n"
    "1 2 3 90\n";

std::string Csv(const BvhFile& file) {
  std::ostringstream stream;
  WriteBvhJointPositionsCsv(file, stream);
  return stream.str();
}

double Number(const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  EXPECT_EQ(end, text.data() + text.size()) << text;
  EXPECT_EQ(error, std::errc()) << text;
  return value;
}

TEST(BvhJointCsv, OneRowPerJointAndFrameInFileUnits) {
  const BvhFile file = ReadBvhFromString(kText, "arm.bvh");
  const std::vector<std::string> lines = testing::TextLines(Csv(file));
  ASSERT_EQ(lines.size(), 1u + 2 * 3);
  EXPECT_EQ(lines[0], "frame,joint,x,y,z");
  EXPECT_EQ(lines[1], "0,R,0,0,0");
  EXPECT_EQ(lines[2], "0,\"Left,Arm\",1,0,0");
  EXPECT_EQ(lines[3], "0,\"Left,Arm/EndSite\",1,2,0");
  // Frame 1: the root at (1, 2, 3) turned 90° about Z: the arm points along
  // +Y, the End Site along -X from it.
  const std::string prefixes[] = {"1,R,", "1,\"Left,Arm\",", "1,\"Left,Arm/EndSite\","};
  const Eigen::Vector3d expected[] = {{1, 2, 3}, {1, 3, 3}, {-1, 3, 3}};
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(file, 1);
  for (int j = 0; j < 3; ++j) {
    const std::string& line = lines[4 + j];
    ASSERT_EQ(line.substr(0, prefixes[j].size()), prefixes[j]);
    std::stringstream numbers(line.substr(prefixes[j].size()));
    std::string field;
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(std::getline(numbers, field, ','));
      EXPECT_NEAR(Number(field), expected[j][i], 1e-12) << line;
      EXPECT_EQ(Number(field), positions[j][i]) << "not written to full precision: " << line;
    }
  }
}

// A root at (-0, -0, -0) with a child whose name holds a quote: the CSV
// writes the zeros as "0" (not "-0"), quotes the name with the quote
// doubled, and writes 0.1 as "0.1", which reads back to the same double.
TEST(BvhJointCsv, NegativeZeroAndQuotedNamesRoundTrip) {
  const BvhFile file = ReadBvhFromString(
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
      " JOINT Le\"g\n {\n  OFFSET 0.1 -0.25 0\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 0 0 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n-0 -0 -0\n",
      "zero.bvh");
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(file, 0);
  ASSERT_EQ(positions.size(), 3u);
  ASSERT_TRUE(std::signbit(positions[0].x())) << "the root should sit at a negative zero";
  EXPECT_EQ(positions[1], Eigen::Vector3d(Number("0.1"), Number("-0.25"), 0.0));
  EXPECT_EQ(positions[2], positions[1]);
  EXPECT_EQ(testing::TextLines(Csv(file)),
            (std::vector<std::string>{"frame,joint,x,y,z", "0,R,0,0,0", "0,\"Le\"\"g\",0.1,-0.25,0",
                                      "0,\"Le\"\"g/EndSite\",0.1,-0.25,0"}));
}

TEST(BvhJointCsv, WritesFiles) {
  const BvhFile file = ReadBvhFromString(kText, "arm.bvh");
  const std::filesystem::path folder = testing::FreshTestFolder("bvh_joint_csv", "files");
  const std::filesystem::path path = folder / "arm.csv";
  WriteBvhJointPositionsCsv(file, path);
  EXPECT_EQ(testing::FileText(path), Csv(file));
  EXPECT_THROW(WriteBvhJointPositionsCsv(file, folder / "missing" / "arm.csv"), core::FileError);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace opticap::io
