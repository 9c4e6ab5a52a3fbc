#include "opticap/io/trc_writer.h"

#include <gtest/gtest.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

fs::path FreshFolder(const std::string& name) { return testing::FreshTestFolder("trc_writer", name); }

C3dPointSample At(float x, float y, float z) { return {.x = x, .y = y, .z = z, .word4 = 0.0f, .residual = 0.0f, .valid = true}; }

C3dPointSample Missing() { return C3dPointSample{}; }

// Markers A and B, 3 frames at 50 Hz from frame 7; A missing at frame 1, B
// (the last marker) at frame 2.
C3dFile SmallFile(const std::string& units = "mm") {
  C3dFile file;
  file.header.frame_rate_hz = 50.0f;
  file.header.first_frame = 7;
  file.groups.push_back(testing::MakeGroup(
      1, "POINT", "", {testing::TextColumns("LABELS", {"A", "B"}, 2), C3dParameter::Text("UNITS", units, "")}));
  file.data.frame_count = 3;
  file.data.point_count = 2;
  file.data.points = {At(1, 2, 3),   At(4.5f, 5, 6), Missing(),
                      At(7, 8, 9),   At(10, 11, 12), Missing()};
  return file;
}

// OpenSim's reading of a TRC line: fields between tabs, nothing after a
// final tab.
std::vector<std::string> OpenSimFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    if (tab == std::string::npos) break;
    fields.push_back(line.substr(start, tab - start));
    start = tab + 1;
  }
  if (start < line.size()) fields.push_back(line.substr(start));
  return fields;
}

TEST(TrcWriter, ExactContentOfASmallFile) {
  std::ostringstream out;
  WriteTrc(SmallFile(), out, "take.trc");
  EXPECT_EQ(out.str(),
            "PathFileType\t4\t(X/Y/Z)\ttake.trc\n"
            "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
            "50\t50\t3\t2\tmm\t50\t7\t3\n"
            "Frame#\tTime\tA\t\t\tB\t\t\t\n"
            "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\n"
            "\n"
            "1\t0\t1\t2\t3\t4.5\t5\t6\t\n"
            "2\t0.02\t\t\t\t7\t8\t9\t\n"
            "3\t0.04\t10\t11\t12\t\t\t\t\n");
}

// Float samples are written as the shortest text that reads back to the
// same float ("0.1", not the double 0.10000000149011612), the time as the
// shortest double.
TEST(TrcWriter, SamplesReadBackToTheSameFloats) {
  C3dFile file = SmallFile();
  file.header.frame_rate_hz = 30.0f;
  file.data.points = {At(0.1f, -1e-7f, 123456.789f), At(1.0f / 3.0f, -0.0f, 3.4e38f), Missing(),
                      At(7, 8, 9),                   At(10, 11, 12),               Missing()};
  std::ostringstream out;
  WriteTrc(file, out, "take.trc");
  std::istringstream in(out.str());
  std::string line;
  for (int i = 0; i < 6; ++i) std::getline(in, line);  // header and empty line
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> fields = OpenSimFields(line);
  ASSERT_EQ(fields.size(), 8u);
  EXPECT_EQ(fields[2], "0.1");
  for (int k = 0; k < 6; ++k) {
    const C3dPointSample& sample = file.data.points[static_cast<std::size_t>(k / 3)];
    const float expected = k % 3 == 0 ? sample.x : k % 3 == 1 ? sample.y : sample.z;
    float value = 0.0f;
    const std::string& field = fields[static_cast<std::size_t>(2 + k)];
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    EXPECT_EQ(error, std::errc()) << field;
    EXPECT_EQ(end, field.data() + field.size()) << field;
    EXPECT_EQ(value, expected) << field;
  }
  ASSERT_TRUE(std::getline(in, line));
  double time_s = 0.0;
  const std::string time_text = OpenSimFields(line)[1];
  std::from_chars(time_text.data(), time_text.data() + time_text.size(), time_s);
  EXPECT_EQ(time_s, 1.0 / 30.0) << time_text;
}

TEST(TrcWriter, EveryDataRowHasTheFieldCountOpenSimExpects) {
  std::ostringstream out;
  WriteTrc(SmallFile(), out, "take.trc");
  std::istringstream in(out.str());
  std::string line;
  for (int i = 0; i < 6; ++i) std::getline(in, line);  // header and empty line
  int rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(OpenSimFields(line).size(), 2u + 3u * 2u) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 3);
}

TEST(TrcWriter, UnitsAreCanonical) {
  std::ostringstream out;
  WriteTrc(SmallFile("mete"), out, "x.trc");
  EXPECT_NE(out.str().find("\t2\tm\t50\t"), std::string::npos) << out.str();
}

TEST(TrcWriter, NeedsARate) {
  C3dFile file = SmallFile();
  file.header.frame_rate_hz = 0.0f;
  std::ostringstream out;
  EXPECT_THROW(WriteTrc(file, out, "x.trc"), core::Error);
  const fs::path folder = FreshFolder("rate");
  EXPECT_THROW(WriteTrc(file, folder / "x.trc"), core::FileError);
  EXPECT_TRUE(fs::is_empty(folder));
}

TEST(TrcWriter, WritesAFileNamedInItsFirstLine) {
  const fs::path folder = FreshFolder("file");
  const fs::path path = folder / "walk.trc";
  WriteTrc(SmallFile(), path);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "PathFileType\t4\t(X/Y/Z)\twalk.trc");
  EXPECT_THROW(WriteTrc(SmallFile(), folder / "missing" / "walk.trc"), core::FileError);
}

TEST(TrcWriterRealData, RowsAndSamplesMatchTheReference) {
  const fs::path data = testing::RealC3dFolder();
  if (!fs::is_directory(data)) GTEST_SKIP() << "no real C3D files in " << data << " (OPTICAP_SHARED_DATA_DIR)";
  const fs::path folder = FreshFolder("real");
  for (const std::string name : {"sample01_Eb015pr.c3d", "85_02.c3d"}) {
    SCOPED_TRACE(name);
    std::ifstream json_stream((data / name).string() + ".json");
    ASSERT_TRUE(json_stream);
    const nlohmann::json reference = nlohmann::json::parse(json_stream);
    const int markers = reference["points"]["count"].get<int>();
    const fs::path trc = folder / (name + ".trc");
    WriteTrc(ReadC3d(data / name), trc);
    const std::vector<std::string> lines = testing::TextLines(testing::FileText(trc));
    ASSERT_GE(lines.size(), 6u);
    const std::vector<std::string> values = OpenSimFields(lines[2]);
    ASSERT_EQ(values.size(), 8u);
    EXPECT_EQ(std::stoi(values[2]), reference["frames"]["count"].get<int>());
    EXPECT_EQ(std::stoi(values[3]), markers);
    EXPECT_EQ(values[4], "mm");
    EXPECT_EQ(std::stod(values[0]), reference["points"]["rate"].get<double>());
    EXPECT_EQ(std::stoi(values[6]), reference["header"]["first_frame"].get<int>());
    EXPECT_TRUE(lines[5].empty());
    const std::size_t rows = lines.size() - 6;
    EXPECT_EQ(rows, reference["frames"]["count"].get<std::size_t>());
    std::int64_t present = 0;
    for (std::size_t r = 6; r < lines.size(); ++r) {
      const std::vector<std::string> fields = OpenSimFields(lines[r]);
      ASSERT_EQ(fields.size(), 2u + 3u * static_cast<std::size_t>(markers)) << "row " << r;
      EXPECT_EQ(std::stoul(fields[0]), r - 5);
      for (int m = 0; m < markers; ++m) {
        if (!fields[2 + 3 * static_cast<std::size_t>(m)].empty()) ++present;
      }
    }
    EXPECT_EQ(present, reference["total_samples"].get<std::int64_t>() - reference["missing_samples"].get<std::int64_t>());
    // Frame 0's coordinates are the reference's.
    const auto& sample_frame = reference["sample_frames"][0];
    const std::vector<std::string> first = OpenSimFields(lines[6]);
    for (int m = 0; m < markers; ++m) {
      const std::size_t mi = static_cast<std::size_t>(m);
      if (!sample_frame["valid"][mi].get<bool>()) continue;
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(std::stof(first[2 + 3 * mi + k]), sample_frame["xyz"][mi][k].get<float>()) << m;
      }
    }
  }
}

}  // namespace
}  // namespace opticap::io
