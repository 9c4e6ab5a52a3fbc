#include "opticap/io/marker_csv.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;
using testing::FileText;

fs::path FreshFolder(const std::string& name) { return testing::FreshTestFolder("marker_csv", name); }

C3dPointSample Sample(float x, float y, float z, bool valid, float residual) {
  return {.x = x, .y = y, .z = z, .word4 = valid ? 0.0f : -1.0f, .residual = residual, .valid = valid};
}

// Labels "A", "B,1" (needs quoting), "" (gets a name), 2 frames.
C3dFile SmallFile() {
  C3dFile file;
  file.header.frame_rate_hz = 100.0f;
  file.groups.push_back(testing::MakeGroup(1, "POINT", "", {testing::TextColumns("LABELS", {"A", "B,1", ""}, 3)}));
  file.data.frame_count = 2;
  file.data.point_count = 3;
  file.data.points = {
      Sample(1.5f, -2.25f, 1000.0f, true, 0.5f),   // frame 0
      Sample(9.0f, 9.0f, 9.0f, false, -1.0f),
      Sample(0.1f, 2e-8f, -0.0f, true, -1.0f),     // residual not stated
      Sample(3.0f, 4.0f, 5.0f, true, 0.0f),         // frame 1
      Sample(123456.79f, 1e10f, -0.3f, true, 1.25f),
      Sample(0.0f, 0.0f, 0.0f, false, -1.0f),
  };
  return file;
}

TEST(MarkerCsv, ExactContentOfASmallFile) {
  std::ostringstream out;
  WriteMarkerCsv(SmallFile(), out);
  // 123456.79f is 123456.7890625, shortest "123456.79"; 1e10f is exactly
  // 10000000000, shortest "1e+10"; 0.1f and -0.3f print as written.
  EXPECT_EQ(out.str(),
            "frame,name,x,y,z,residual\n"
            "0,A,1.5,-2.25,1000,0.5\n"
            "0,point_3,0.1,2e-08,-0,\n"
            "1,A,3,4,5,0\n"
            "1,\"B,1\",123456.79,1e+10,-0.3,1.25\n");
}

TEST(MarkerCsv, NumbersReadBackToTheSameFloats) {
  C3dFile file = SmallFile();
  // Awkward values: thirds, large and tiny magnitudes, the largest float.
  file.data.points[0].x = 1.0f / 3.0f;
  file.data.points[0].y = 3.4028235e38f;
  file.data.points[0].z = 1.17549435e-38f;
  file.data.points[3].x = -2.0f / 3.0f;
  std::ostringstream out;
  WriteMarkerCsv(file, out);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  std::vector<float> values;
  while (std::getline(in, line)) {
    // The last three numeric fields before the residual: x, y, z.
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) {
        fields.push_back(field);
        field.clear();
      } else {
        field.push_back(c);
      }
    }
    fields.push_back(field);
    ASSERT_EQ(fields.size(), 6u) << line;
    for (int k = 2; k < 5; ++k) values.push_back(std::strtof(fields[static_cast<std::size_t>(k)].c_str(), nullptr));
  }
  ASSERT_EQ(values.size(), 12u);
  EXPECT_EQ(values[0], 1.0f / 3.0f);
  EXPECT_EQ(values[1], 3.4028235e38f);
  EXPECT_EQ(values[2], 1.17549435e-38f);
  EXPECT_EQ(values[6], -2.0f / 3.0f);
}

TEST(MarkerCsv, WritesAtomicallyAndReportsAMissingFolder) {
  const fs::path folder = FreshFolder("file");
  const fs::path path = folder / "markers.csv";
  WriteMarkerCsv(SmallFile(), path);
  EXPECT_EQ(FileText(path).substr(0, 26), "frame,name,x,y,z,residual\n");
  EXPECT_THROW(WriteMarkerCsv(SmallFile(), folder / "missing" / "markers.csv"), core::FileError);
  C3dFile broken = SmallFile();
  broken.data.points.pop_back();
  EXPECT_THROW(WriteMarkerCsv(broken, path), core::FileError);
  EXPECT_EQ(FileText(path).substr(0, 26), "frame,name,x,y,z,residual\n");  // old file kept
}

TEST(MarkerCsvRealData, OneRowPerValidSample) {
  const fs::path data = testing::RealC3dFolder();
  if (!fs::is_directory(data)) GTEST_SKIP() << "no real C3D files in " << data << " (OPTICAP_SHARED_DATA_DIR)";
  const fs::path folder = FreshFolder("real");
  for (const std::string name : {"sample01_Eb015pr.c3d", "85_02.c3d", "sample00_MotionAnalysis_Walk1.c3d"}) {
    SCOPED_TRACE(name);
    std::ifstream json_stream((data / name).string() + ".json");
    ASSERT_TRUE(json_stream);
    const nlohmann::json reference = nlohmann::json::parse(json_stream);
    const fs::path csv = folder / (name + ".csv");
    WriteMarkerCsv(ReadC3d(data / name), csv);
    std::ifstream in(csv);
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line, "frame,name,x,y,z,residual");
    std::int64_t rows = 0;
    std::vector<std::string> frame0;
    while (std::getline(in, line)) {
      ++rows;
      if (line.rfind("0,", 0) == 0) frame0.push_back(line);
    }
    EXPECT_EQ(rows, reference["total_samples"].get<std::int64_t>() - reference["missing_samples"].get<std::int64_t>());
    // Frame 0's rows: the valid samples of the reference's frame 0, in order.
    const auto& sample_frame = reference["sample_frames"][0];
    ASSERT_EQ(sample_frame["index"].get<int>(), 0);
    std::size_t row = 0;
    for (std::size_t p = 0; p < sample_frame["valid"].size(); ++p) {
      if (!sample_frame["valid"][p].get<bool>()) continue;
      ASSERT_LT(row, frame0.size());
      // frame, name, x, y, z, residual
      const std::vector<std::string> fields = testing::SplitFields(frame0[row++], ',');
      ASSERT_GE(fields.size(), 5u) << frame0[row - 1];
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(std::strtof(fields[2 + k].c_str(), nullptr), sample_frame["xyz"][p][k].get<float>()) << p;
      }
    }
    EXPECT_EQ(row, frame0.size());
  }
}

}  // namespace
}  // namespace opticap::io
