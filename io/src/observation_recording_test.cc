#include "opticap/io/observation_recording.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "crc32.h"
#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

ObservationRecordingHeader TwoCameras() {
  ObservationRecordingHeader header;
  header.cameras.push_back({"cam00", {1280, 1024}, 120.0});
  header.cameras.push_back({"cam,01", {640, 480}, 0.0});  // a name the CSV must quote
  return header;
}

// A double with arbitrary low bits in [0, scale): bit-exact round trips
// must keep every one of them.
double Scattered(std::mt19937_64& engine, double scale) {
  return std::ldexp(static_cast<double>(engine() >> 11), -53) * scale;
}

// Six frames per camera, interleaved; frame 3 of cam,01 dropped, frame 4 of
// cam00 empty; values with every mantissa bit in use, -0.0 and a subnormal.
std::vector<core::CameraFrame> TestFrames() {
  std::mt19937_64 engine(11);
  std::vector<core::CameraFrame> frames;
  for (std::int64_t frame = 0; frame < 6; ++frame) {
    for (int camera = 0; camera < 2; ++camera) {
      core::CameraFrame record;
      record.camera = core::CameraId(camera);
      record.frame = frame;
      record.timestamp_ns = camera == 0 ? frame * 8333333 + 17 : -1;
      record.dropped = camera == 1 && frame == 3;
      const int count = record.dropped || (camera == 0 && frame == 4) ? 0 : static_cast<int>(1 + frame % 4);
      for (int i = 0; i < count; ++i) {
        core::Centroid centroid;
        centroid.position_px = {Scattered(engine, 1280.0) - 0.5, Scattered(engine, 1024.0) - 0.5};
        centroid.diameter_px = Scattered(engine, 20.0);
        centroid.intensity = Scattered(engine, 1e6);
        centroid.roundness = Scattered(engine, 1.0);
        centroid.merged = i % 3 == 2;
        record.centroids.push_back(centroid);
      }
      frames.push_back(std::move(record));
    }
  }
  frames[0].centroids[0].position_px.x() = -0.0;
  frames[0].centroids[0].diameter_px = std::numeric_limits<double>::denorm_min();
  frames[0].centroids[0].roundness = 1.0;
  return frames;
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

::testing::AssertionResult SameFrame(const core::CameraFrame& a, const core::CameraFrame& b) {
  if (a.camera != b.camera || a.frame != b.frame || a.timestamp_ns != b.timestamp_ns || a.dropped != b.dropped ||
      a.centroids.size() != b.centroids.size()) {
    return ::testing::AssertionFailure() << "camera, frame, timestamp, dropped or count differ";
  }
  for (std::size_t i = 0; i < a.centroids.size(); ++i) {
    const core::Centroid& p = a.centroids[i];
    const core::Centroid& q = b.centroids[i];
    if (!SameBits(p.position_px.x(), q.position_px.x()) || !SameBits(p.position_px.y(), q.position_px.y()) ||
        !SameBits(p.diameter_px, q.diameter_px) || !SameBits(p.intensity, q.intensity) ||
        !SameBits(p.roundness, q.roundness) || p.merged != q.merged) {
      return ::testing::AssertionFailure() << "centroid " << i << " differs";
    }
  }
  return ::testing::AssertionSuccess();
}

class ObservationRecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::FreshTestFolder("observation_recording",
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::vector<std::uint8_t> WriteTestRecording(const fs::path& path) {
    ObservationRecordingWriter writer(path, TwoCameras());
    for (const core::CameraFrame& frame : TestFrames()) writer.Write(frame);
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(writer.RecordCount(), 12);
    writer.Close();
    return testing::FileBytes(path);
  }

  // Reads all of `bytes` (as the file bad.ocob) and expects a FileError
  // naming the file whose message starts "byte " and holds `expected`.
  void ExpectCorrupt(const std::vector<std::uint8_t>& bytes, const std::string& expected) {
    const fs::path path = folder_ / "bad.ocob";
    testing::WriteFileBytes(path, bytes);
    try {
      ObservationRecordingReader reader(path);
      core::CameraFrame frame;
      while (reader.Next(frame)) {
      }
      ADD_FAILURE() << "read without error; expected '" << expected << "'";
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
      EXPECT_NE(error.problem().find(expected), std::string::npos)
          << "expected '" << expected << "' in " << error.problem();
      EXPECT_EQ(error.problem().rfind("byte ", 0), 0u) << error.problem();
    }
  }

  fs::path folder_;
};

TEST_F(ObservationRecordingTest, RoundTripIsBitExact) {
  const fs::path path = folder_ / "take.ocob";
  const std::vector<std::uint8_t> bytes = WriteTestRecording(path);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  const std::vector<core::CameraFrame> expected = TestFrames();

  ObservationRecordingReader reader(path);
  ASSERT_EQ(reader.Header().cameras.size(), 2u);
  EXPECT_EQ(reader.Header().cameras[1].name, "cam,01");
  EXPECT_EQ(reader.Header().cameras[0].image_size, (core::ImageSize{1280, 1024}));
  EXPECT_EQ(reader.Header().cameras[0].frame_rate_hz, 120.0);
  EXPECT_EQ(reader.Header().cameras[1].frame_rate_hz, 0.0);
  core::CameraFrame frame;
  std::size_t count = 0;
  while (reader.Next(frame)) {
    ASSERT_LT(count, expected.size());
    EXPECT_TRUE(SameFrame(frame, expected[count])) << "record " << count;
    ++count;
  }
  EXPECT_EQ(count, expected.size());
  EXPECT_FALSE(reader.Next(frame));
  EXPECT_EQ(reader.Offset(), static_cast<std::int64_t>(bytes.size()));
  EXPECT_TRUE(std::signbit(expected[0].centroids[0].position_px.x()));

  // Writing the same frames again gives the same bytes.
  EXPECT_EQ(WriteTestRecording(folder_ / "again.ocob"), bytes);
}

TEST_F(ObservationRecordingTest, SummaryCountsFramesDroppedAndCentroids) {
  const fs::path path = folder_ / "take.ocob";
  const std::vector<std::uint8_t> bytes = WriteTestRecording(path);
  const ObservationRecordingSummary summary = SummarizeObservationRecording(path);
  EXPECT_EQ(summary.records, 12);
  ASSERT_EQ(summary.cameras.size(), 2u);
  std::int64_t centroids[2] = {0, 0};
  std::int64_t merged[2] = {0, 0};
  for (const core::CameraFrame& frame : TestFrames()) {
    centroids[frame.camera.value()] += static_cast<std::int64_t>(frame.centroids.size());
    for (const core::Centroid& centroid : frame.centroids) merged[frame.camera.value()] += centroid.merged;
  }
  for (int camera = 0; camera < 2; ++camera) {
    SCOPED_TRACE(camera);
    EXPECT_EQ(summary.cameras[camera].frames, 6);
    EXPECT_EQ(summary.cameras[camera].dropped, camera == 1 ? 1 : 0);
    EXPECT_EQ(summary.cameras[camera].centroids, centroids[camera]);
    EXPECT_EQ(summary.cameras[camera].merged, merged[camera]);
    EXPECT_EQ(summary.cameras[camera].first_frame_index, 0);
    EXPECT_EQ(summary.cameras[camera].last_frame_index, 5);
  }
  EXPECT_GT(merged[0] + merged[1], 0);
  EXPECT_EQ(summary.centroids, centroids[0] + centroids[1]);
  EXPECT_EQ(summary.file_bytes, static_cast<std::int64_t>(bytes.size()));
}

TEST_F(ObservationRecordingTest, LayoutIsTheDocumentedOne) {
  const std::vector<std::uint8_t> bytes = WriteTestRecording(folder_ / "take.ocob");
  ASSERT_GT(bytes.size(), 100u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "OPTCOBS1");
  EXPECT_EQ(bytes[8], 1);   // version, little-endian
  EXPECT_EQ(bytes[16], 2);  // camera count
  const std::size_t header_size = bytes[12] | (bytes[13] << 8);
  EXPECT_EQ(header_size, 20u + 2 * 17 + 5 + 6 + 4);
  EXPECT_EQ(bytes[20], 5);
  EXPECT_EQ(std::string(bytes.begin() + 21, bytes.begin() + 26), "cam00");
  EXPECT_EQ(bytes[26] | (bytes[27] << 8), 1280);  // width
  const auto at = [&](std::size_t offset) { return bytes.begin() + static_cast<long>(offset); };
  const auto u32 = [&](std::size_t offset) {
    return static_cast<std::uint32_t>(bytes[offset] | (bytes[offset + 1] << 8) | (bytes[offset + 2] << 16)) |
           (static_cast<std::uint32_t>(bytes[offset + 3]) << 24);
  };
  EXPECT_EQ(u32(header_size - 4), ComputeCrc32(std::span<const std::uint8_t>(bytes.data(), header_size - 4)));
  // Record 0: cam00, frame 0, one centroid of 41 bytes.
  const std::size_t record = header_size;
  EXPECT_EQ(std::string(at(record), at(record + 4)), "OBSV");
  EXPECT_EQ(u32(record + 4), 0u);
  EXPECT_EQ(u32(record + 16), 17u);  // timestamp, low word
  EXPECT_EQ(u32(record + 28), 1u);   // centroid count
  const std::size_t record_size = 32 + 41 + 4;
  EXPECT_EQ(u32(record + record_size - 4),
            ComputeCrc32(std::span<const std::uint8_t>(bytes.data() + record, record_size - 4)));
  EXPECT_EQ(std::string(at(record + record_size), at(record + record_size + 4)), "OBSV");
  // u = -0.0: only the sign bit set.
  EXPECT_EQ(u32(record + 32), 0u);
  EXPECT_EQ(u32(record + 36), 0x80000000u);
}

TEST_F(ObservationRecordingTest, EveryTruncationIsAFileErrorWithItsOffset) {
  const fs::path path = folder_ / "take.ocob";
  const std::vector<std::uint8_t> bytes = WriteTestRecording(path);
  std::vector<std::size_t> boundaries;
  {
    ObservationRecordingReader reader(path);
    boundaries.push_back(static_cast<std::size_t>(reader.Offset()));
    core::CameraFrame frame;
    while (reader.Next(frame)) boundaries.push_back(static_cast<std::size_t>(reader.Offset()));
  }
  ASSERT_EQ(boundaries.back(), bytes.size());
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    if (std::find(boundaries.begin(), boundaries.end(), length) != boundaries.end()) continue;
    SCOPED_TRACE(length);
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(length));
    ExpectCorrupt(cut, length == 0 ? "empty" : length < 8 ? "not an opticap observation recording" : "");
  }
  // A cut on a record boundary is a shorter recording.
  const std::vector<std::uint8_t> shorter(bytes.begin(), bytes.begin() + static_cast<long>(boundaries[3]));
  testing::WriteFileBytes(folder_ / "short.ocob", shorter);
  EXPECT_EQ(SummarizeObservationRecording(folder_ / "short.ocob").records, 3);
}

TEST_F(ObservationRecordingTest, EveryFlippedBitIsDetected) {
  const std::vector<std::uint8_t> written = WriteTestRecording(folder_ / "take.ocob");
  std::mt19937_64 engine(5);
  for (std::size_t at = 0; at < written.size(); ++at) {
    std::vector<std::uint8_t> bytes = written;
    bytes[at] ^= static_cast<std::uint8_t>(1u << (engine() % 8));
    SCOPED_TRACE(at);
    ExpectCorrupt(bytes, "");
  }
}

TEST_F(ObservationRecordingTest, HostileFieldsAreRejectedBeforeAllocating) {
  const fs::path path = folder_ / "take.ocob";
  const std::vector<std::uint8_t> written = WriteTestRecording(path);
  ObservationRecordingReader reader(path);
  const std::size_t first = static_cast<std::size_t>(reader.Offset());
  core::CameraFrame frame;
  reader.Next(frame);
  const std::size_t second = static_cast<std::size_t>(reader.Offset());

  // Re-seals a record after patching it, so the field checks (not the CRC)
  // must catch the defect.
  const auto patched = [&](std::size_t field, std::uint32_t value, bool reseal) {
    std::vector<std::uint8_t> bytes = written;
    for (int i = 0; i < 4; ++i) {
      bytes[first + field + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(value >> (8 * i));
    }
    if (reseal) {
      const std::size_t size = second - first - 4;
      const std::uint32_t crc = ComputeCrc32(std::span<const std::uint8_t>(bytes.data() + first, size));
      for (int i = 0; i < 4; ++i) {
        bytes[first + size + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
      }
    }
    return bytes;
  };
  ExpectCorrupt(patched(28, 0xFFFFFFF0u, false), "byte " + std::to_string(first + 28) + ": record 0: centroid count");
  ExpectCorrupt(patched(28, 1000000, false), "byte " + std::to_string(first) + ": record 0: cut short");
  ExpectCorrupt(patched(4, 7, false), "record 0: camera index 7 is not below the camera count 2");
  ExpectCorrupt(patched(24, 0x02, false), "record 0: unknown flags 2");
  ExpectCorrupt(patched(24, 0x01, false), "record 0: a dropped frame with 1 centroids");
  // Fields the CRC covers: a negative frame index, a NaN position, a
  // roundness of 1.5, a negative timestamp (high words patched).
  ExpectCorrupt(patched(12, 0x80000000u, true), "record 0: frame index");
  ExpectCorrupt(patched(36, 0x7FF80000u, true), "record 0: centroid 0: centroid position is not finite");
  ExpectCorrupt(patched(32 + 32 + 4, 0x3FF80000u, true), "record 0: centroid 0: centroid roundness");  // 1.5
  ExpectCorrupt(patched(16 + 4, 0x80000000u, true), "record 0: timestamp");

  std::vector<std::uint8_t> bytes = written;
  bytes[first] = 'X';
  ExpectCorrupt(bytes, "byte " + std::to_string(first) + ": record 0: does not start with OBSV");
  bytes = written;
  bytes[second + 40] ^= 0x10;
  ExpectCorrupt(bytes, "record 1: CRC-32 mismatch");

  // Header fields.
  bytes = written;
  bytes[8] = 2;
  ExpectCorrupt(bytes, "byte 8: format version 2 is not one this reader reads");
  bytes = written;
  bytes[19] = 0x40;
  ExpectCorrupt(bytes, "byte 16: camera count");
  bytes = written;
  bytes[14] = 0x7F;
  ExpectCorrupt(bytes, "byte 12: header size");
  bytes = written;
  bytes[22] = 'X';
  ExpectCorrupt(bytes, "header CRC-32 mismatch");
  ExpectCorrupt({'O', 'P', 'T', 'C', 'F', 'R', 'M', '1', 0, 0}, "byte 0: not an opticap observation recording");
}

TEST_F(ObservationRecordingTest, CsvExportHasOneRowPerCentroid) {
  const fs::path path = folder_ / "take.ocob";
  WriteTestRecording(path);
  WriteObservationCsv(path, folder_ / "take.csv");
  EXPECT_FALSE(fs::exists(folder_ / "take.csv.tmp"));
  const std::vector<std::string> lines = testing::TextLines(testing::FileText(folder_ / "take.csv"));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "camera,frame,timestamp_ns,u,v,diameter_px,intensity,roundness,merged");

  std::vector<std::string> expected_lines;
  const auto number = [](double value) {
    char buffer[32];
    return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
  };
  for (const core::CameraFrame& frame : TestFrames()) {
    const std::string start = std::string(frame.camera.value() == 0 ? "cam00" : "\"cam,01\"") + "," +
                              std::to_string(frame.frame) + "," + std::to_string(frame.timestamp_ns);
    if (frame.dropped) expected_lines.push_back(start + ",,,,,,");
    for (const core::Centroid& c : frame.centroids) {
      expected_lines.push_back(start + "," + number(c.position_px.x()) + "," + number(c.position_px.y()) + "," +
                               number(c.diameter_px) + "," + number(c.intensity) + "," + number(c.roundness) + "," +
                               (c.merged ? "1" : "0"));
    }
  }
  ASSERT_EQ(lines.size(), expected_lines.size() + 1);
  for (std::size_t i = 0; i < expected_lines.size(); ++i) EXPECT_EQ(lines[i + 1], expected_lines[i]);
  EXPECT_EQ(lines[1].rfind("cam00,0,17,-0,", 0), 0u) << lines[1];
  // Every number reads back to the same double.
  const std::vector<std::string> fields = testing::SplitFields(lines[2], ',');
  ASSERT_EQ(fields.size(), 10u);  // the quoted name splits in two here
  double u = 0.0;
  std::from_chars(fields[4].data(), fields[4].data() + fields[4].size(), u);
  EXPECT_TRUE(SameBits(u, TestFrames()[1].centroids[0].position_px.x()));

  // A corrupt recording leaves no CSV behind.
  std::vector<std::uint8_t> bytes = testing::FileBytes(path);
  bytes[bytes.size() - 1] ^= 1;
  testing::WriteFileBytes(folder_ / "bad.ocob", bytes);
  EXPECT_THROW(WriteObservationCsv(folder_ / "bad.ocob", folder_ / "bad.csv"), core::FileError);
  EXPECT_FALSE(fs::exists(folder_ / "bad.csv"));
}

TEST_F(ObservationRecordingTest, ReadsFromAStream) {
  const std::vector<std::uint8_t> bytes = WriteTestRecording(folder_ / "take.ocob");
  auto stream = std::make_unique<std::istringstream>(std::string(bytes.begin(), bytes.end()));
  ObservationRecordingReader reader(std::move(stream), "memory.ocob");
  core::CameraFrame frame;
  int count = 0;
  while (reader.Next(frame)) ++count;
  EXPECT_EQ(count, 12);
}

TEST_F(ObservationRecordingTest, WriterChecksItsInputAndCleansUp) {
  const fs::path path = folder_ / "take.ocob";
  const ObservationRecordingHeader header = TwoCameras();
  {
    ObservationRecordingWriter writer(path, header);
    core::CameraFrame frame;
    frame.camera = core::CameraId(0);
    frame.centroids.resize(2);
    writer.Write(frame);
    EXPECT_THROW(writer.Write(frame), core::FileError);  // frame index not increasing
    frame.frame = 1;
    frame.camera = core::CameraId(2);
    EXPECT_THROW(writer.Write(frame), core::FileError);  // no such camera
    frame.camera = core::CameraId(0);
    frame.timestamp_ns = -2;
    EXPECT_THROW(writer.Write(frame), core::FileError);
    frame.timestamp_ns = -1;
    frame.dropped = true;
    EXPECT_THROW(writer.Write(frame), core::FileError);  // a dropped frame with centroids
    frame.dropped = false;
    frame.centroids[1].position_px.y() = std::numeric_limits<double>::infinity();
    EXPECT_THROW(writer.Write(frame), core::FileError);
    frame.centroids[1].position_px.y() = 0.0;
    frame.centroids[1].diameter_px = -1.0;
    EXPECT_THROW(writer.Write(frame), core::FileError);
    frame.centroids[1].diameter_px = 1.0;
    frame.centroids[1].intensity = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(writer.Write(frame), core::FileError);
    frame.centroids[1].intensity = 1.0;
    frame.centroids[1].roundness = 1.5;
    EXPECT_THROW(writer.Write(frame), core::FileError);
    frame.centroids[1].roundness = 0.5;
    writer.Write(frame);  // the failed writes left nothing behind
    EXPECT_EQ(writer.RecordCount(), 2);
    EXPECT_TRUE(fs::exists(path.string() + ".tmp"));
  }
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  EXPECT_FALSE(fs::exists(path));

  ObservationRecordingHeader bad = header;
  bad.cameras[1].name = "cam00";
  EXPECT_THROW(ObservationRecordingWriter(path, bad), core::FileError);
  bad = header;
  bad.cameras[0].image_size = {0, 10};
  EXPECT_THROW(ObservationRecordingWriter(path, bad), core::FileError);
  bad = header;
  bad.cameras[0].frame_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ObservationRecordingWriter(path, bad), core::FileError);
  bad = header;
  bad.cameras[0].name = std::string(256, 'c');
  EXPECT_THROW(ObservationRecordingWriter(path, bad), core::FileError);
  EXPECT_THROW(ObservationRecordingWriter(path, ObservationRecordingHeader{}), core::FileError);
  EXPECT_THROW(ObservationRecordingWriter(folder_ / "missing" / "take.ocob", header), core::FileError);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

TEST_F(ObservationRecordingTest, MissingFilesAndFoldersAreFileErrors) {
  EXPECT_THROW(ObservationRecordingReader(folder_ / "missing.ocob"), core::FileError);
  EXPECT_THROW(ObservationRecordingReader{folder_}, core::FileError);
  testing::WriteFileBytes(folder_ / "empty.ocob", {});
  EXPECT_THROW(ObservationRecordingReader(folder_ / "empty.ocob"), core::FileError);
}

}  // namespace
}  // namespace opticap::io
