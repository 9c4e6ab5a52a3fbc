#include "opticap/io/frame_recording.h"

#include <cstdint>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "crc32.h"
#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

FrameRecordingHeader TwoCameras() {
  FrameRecordingHeader header;
  header.cameras.push_back({"cam00", {320, 240}, core::PixelFormat::kMono8, 120.0});
  header.cameras.push_back({"cam01", {160, 120}, core::PixelFormat::kMono16, 119.5});
  return header;
}

// Frame `frame` of a camera: mostly dark with a moving bright spot and, on
// every third frame, full-image noise (the encoder then keeps raw pixels).
core::Image TestFrame(const FrameRecordingCamera& camera, std::int64_t frame) {
  core::Image image(camera.image_size, camera.pixel_format);
  std::mt19937_64 engine(static_cast<std::uint64_t>(frame) * 31 + camera.name.size());
  const bool noisy = frame % 3 == 2;
  const int max = core::MaxGreyLevel(camera.pixel_format);
  for (int y = 0; y < image.Height(); ++y) {
    for (int x = 0; x < image.Width(); ++x) {
      int value = noisy ? static_cast<int>(engine() % static_cast<std::uint64_t>(max + 1)) : 0;
      const int dx = x - static_cast<int>(10 + 3 * frame) % image.Width();
      const int dy = y - image.Height() / 2;
      if (dx * dx + dy * dy < 25) value = max - 7 * (dx * dx + dy * dy);
      if (camera.pixel_format == core::PixelFormat::kMono16) {
        image.Row16(y)[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(value);
      } else {
        image.Row8(y)[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(value);
      }
    }
  }
  return image;
}

struct Written {
  std::vector<FrameRecord> records;
  std::vector<std::uint8_t> bytes;
};

class FrameRecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::FreshTestFolder("frame_recording",
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Eight frames per camera, interleaved; frame 5 of cam01 dropped.
  Written WriteTestRecording(const fs::path& path) {
    const FrameRecordingHeader header = TwoCameras();
    Written written;
    FrameRecordingWriter writer(path, header);
    for (std::int64_t frame = 0; frame < 8; ++frame) {
      for (int camera = 0; camera < 2; ++camera) {
        FrameRecord record;
        record.camera_index = camera;
        record.frame_index = frame;
        record.timestamp_ns = camera == 0 ? frame * 8333333 : -1;
        record.dropped = camera == 1 && frame == 5;
        if (!record.dropped) record.image = TestFrame(header.cameras[static_cast<std::size_t>(camera)], frame);
        writer.Write(record);
        written.records.push_back(std::move(record));
      }
    }
    EXPECT_FALSE(fs::exists(path));
    writer.Close();
    written.bytes = testing::FileBytes(path);
    return written;
  }

  // Reads all of `bytes` (as the file `path`) and expects a FileError naming
  // the file whose message holds `expected`.
  void ExpectCorrupt(const std::vector<std::uint8_t>& bytes, const std::string& expected) {
    const fs::path path = folder_ / "bad.ocfr";
    testing::WriteFileBytes(path, bytes);
    try {
      FrameRecordingReader reader(path);
      FrameRecord record;
      while (reader.Next(record)) {
      }
      ADD_FAILURE() << "read without error; expected '" << expected << "'";
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
      EXPECT_NE(error.problem().find(expected), std::string::npos) << "expected '" << expected << "' in "
                                                                     << error.problem();
      EXPECT_EQ(error.problem().rfind("byte ", 0), 0u) << error.problem();
    }
  }

  fs::path folder_;
};

TEST_F(FrameRecordingTest, RoundTripIsLossless) {
  const fs::path path = folder_ / "take.ocfr";
  const Written written = WriteTestRecording(path);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));

  FrameRecordingReader reader(path);
  ASSERT_EQ(reader.Header().cameras.size(), 2u);
  EXPECT_EQ(reader.Header().cameras[1].name, "cam01");
  EXPECT_EQ(reader.Header().cameras[1].image_size, (core::ImageSize{160, 120}));
  EXPECT_EQ(reader.Header().cameras[1].pixel_format, core::PixelFormat::kMono16);
  EXPECT_EQ(reader.Header().cameras[1].frame_rate_hz, 119.5);
  FrameRecord record;
  std::size_t count = 0;
  while (reader.Next(record)) {
    ASSERT_LT(count, written.records.size());
    const FrameRecord& expected = written.records[count];
    SCOPED_TRACE(count);
    EXPECT_EQ(record.camera_index, expected.camera_index);
    EXPECT_EQ(record.frame_index, expected.frame_index);
    EXPECT_EQ(record.timestamp_ns, expected.timestamp_ns);
    EXPECT_EQ(record.dropped, expected.dropped);
    EXPECT_TRUE(record.image == expected.image);
    ++count;
  }
  EXPECT_EQ(count, written.records.size());
  EXPECT_FALSE(reader.Next(record));
  EXPECT_EQ(reader.Offset(), static_cast<std::int64_t>(written.bytes.size()));

  const FrameRecordingSummary summary = SummarizeFrameRecording(path);
  EXPECT_EQ(summary.records, 16);
  ASSERT_EQ(summary.cameras.size(), 2u);
  EXPECT_EQ(summary.cameras[0].frames, 8);
  EXPECT_EQ(summary.cameras[0].dropped, 0);
  EXPECT_EQ(summary.cameras[1].frames, 8);
  EXPECT_EQ(summary.cameras[1].dropped, 1);
  EXPECT_EQ(summary.cameras[1].first_frame_index, 0);
  EXPECT_EQ(summary.cameras[1].last_frame_index, 7);
  EXPECT_EQ(summary.file_bytes, static_cast<std::int64_t>(written.bytes.size()));
  EXPECT_EQ(summary.pixel_bytes, 8 * 320 * 240 + 7 * 160 * 120 * 2);
  // Dark frames compress; the noisy ones stay raw: the file is well below
  // the raw pixels.
  EXPECT_LT(summary.file_bytes, summary.pixel_bytes / 2);
}

TEST_F(FrameRecordingTest, LayoutIsTheDocumentedOne) {
  const fs::path path = folder_ / "take.ocfr";
  const Written written = WriteTestRecording(path);
  const std::vector<std::uint8_t>& bytes = written.bytes;
  ASSERT_GT(bytes.size(), 100u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "OPTCFRM1");
  EXPECT_EQ(bytes[8], 1);   // version, little-endian
  EXPECT_EQ(bytes[16], 2);  // camera count
  const std::size_t header_size = bytes[12] | (bytes[13] << 8);
  EXPECT_EQ(header_size, 20u + 2 * 18 + 5 + 5 + 4);
  EXPECT_EQ(bytes[20], 5);  // name length
  EXPECT_EQ(std::string(bytes.begin() + 21, bytes.begin() + 26), "cam00");
  const std::uint32_t header_crc = bytes[header_size - 4] | (bytes[header_size - 3] << 8) |
                                   (bytes[header_size - 2] << 16) | (static_cast<std::uint32_t>(bytes[header_size - 1]) << 24);
  EXPECT_EQ(header_crc, ComputeCrc32(std::span<const std::uint8_t>(bytes.data(), header_size - 4)));
  EXPECT_EQ(std::string(bytes.begin() + static_cast<long>(header_size), bytes.begin() + static_cast<long>(header_size) + 4),
            "FRME");
  EXPECT_EQ(ComputeCrc32(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>("123456789"), 9)),
            0xCBF43926u);
}

TEST_F(FrameRecordingTest, EveryTruncationIsAFileErrorWithItsOffset) {
  const Written written = WriteTestRecording(folder_ / "take.ocfr");
  const std::vector<std::uint8_t>& bytes = written.bytes;
  // Every cut through the header and the first two records, then a spread
  // of cuts through the rest. A cut on a record boundary is a shorter valid
  // recording; every other cut is an error.
  std::vector<std::size_t> boundaries;
  {
    FrameRecordingReader reader(folder_ / "take.ocfr");
    boundaries.push_back(static_cast<std::size_t>(reader.Offset()));
    FrameRecord record;
    while (reader.Next(record)) boundaries.push_back(static_cast<std::size_t>(reader.Offset()));
  }
  std::vector<std::size_t> cuts;
  for (std::size_t length = 0; length < boundaries[2] + 50; ++length) cuts.push_back(length);
  for (std::size_t length = boundaries[2]; length < bytes.size(); length += 997) cuts.push_back(length);
  for (const std::size_t boundary : boundaries) cuts.push_back(boundary - 1);
  for (const std::size_t length : cuts) {
    SCOPED_TRACE(length);
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(length));
    if (std::find(boundaries.begin() + 1, boundaries.end(), length) != boundaries.end()) continue;
    if (length == boundaries[0]) continue;  // the header alone: a recording of no frames
    ExpectCorrupt(cut, length < 8 ? (length == 0 ? "empty" : "not an opticap frame recording") : "");
  }
}

TEST_F(FrameRecordingTest, EveryFlippedBitIsDetected) {
  const Written written = WriteTestRecording(folder_ / "take.ocfr");
  std::mt19937_64 engine(5);
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<std::uint8_t> bytes = written.bytes;
    const std::size_t at = trial < 200 ? static_cast<std::size_t>(trial) : engine() % bytes.size();
    bytes[at] ^= static_cast<std::uint8_t>(1u << (engine() % 8));
    SCOPED_TRACE(at);
    ExpectCorrupt(bytes, "");
  }
}

TEST_F(FrameRecordingTest, CorruptionMessagesNameTheRecordAndOffset) {
  const fs::path path = folder_ / "take.ocfr";
  const Written written = WriteTestRecording(path);
  FrameRecordingReader reader(path);
  const std::size_t first = static_cast<std::size_t>(reader.Offset());
  FrameRecord record;
  reader.Next(record);
  const std::size_t second = static_cast<std::size_t>(reader.Offset());

  std::vector<std::uint8_t> bytes = written.bytes;
  bytes[second + 40] ^= 0x10;  // inside record 1's pixels
  ExpectCorrupt(bytes, "record 1: CRC-32 mismatch");

  bytes = written.bytes;
  bytes[first] = 'X';
  ExpectCorrupt(bytes, "byte " + std::to_string(first) + ": record 0: does not start with FRME");

  // Hostile sizes: a payload larger than the frame, a camera beyond the
  // count. They are checked before the payload is read (and its CRC), so
  // nothing large is allocated.
  const auto patch_record = [&](std::size_t offset, std::size_t field, std::uint32_t value) {
    std::vector<std::uint8_t> patched = written.bytes;
    for (int i = 0; i < 4; ++i) patched[offset + field + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(value >> (8 * i));
    return patched;
  };
  ExpectCorrupt(patch_record(first, 28, 0xFFFFFFF0u), "byte " + std::to_string(first + 28) + ": record 0: pixel data of");
  ExpectCorrupt(patch_record(first, 4, 7), "record 0: camera index 7 is not below the camera count 2");

  // Header fields.
  bytes = written.bytes;
  bytes[8] = 2;
  ExpectCorrupt(bytes, "byte 8: format version 2 is not one this reader reads");
  bytes = written.bytes;
  bytes[16] = 0;
  bytes[17] = 0;
  bytes[18] = 0;
  bytes[19] = 0x40;
  ExpectCorrupt(bytes, "byte 16: camera count");
  bytes = written.bytes;
  bytes[14] = 0x7F;
  ExpectCorrupt(bytes, "byte 12: header size");
  bytes = written.bytes;
  bytes[22] = 'X';
  ExpectCorrupt(bytes, "header CRC-32 mismatch");
  ExpectCorrupt({'G', 'I', 'F', '8', '9', 'a', 0, 0, 0, 0}, "byte 0: not an opticap frame recording");
}

TEST_F(FrameRecordingTest, ReadsFromAStream) {
  const Written written = WriteTestRecording(folder_ / "take.ocfr");
  auto stream = std::make_unique<std::istringstream>(std::string(written.bytes.begin(), written.bytes.end()));
  FrameRecordingReader reader(std::move(stream), "memory.ocfr");
  FrameRecord record;
  int count = 0;
  while (reader.Next(record)) ++count;
  EXPECT_EQ(count, 16);
}

TEST_F(FrameRecordingTest, WriterChecksItsInputAndCleansUp) {
  const fs::path path = folder_ / "take.ocfr";
  FrameRecordingHeader header = TwoCameras();
  {
    FrameRecordingWriter writer(path, header);
    FrameRecord record;
    record.camera_index = 0;
    record.frame_index = 0;
    record.image = TestFrame(header.cameras[0], 0);
    writer.Write(record);
    EXPECT_THROW(writer.Write(record), core::FileError);  // frame index not increasing
    record.frame_index = 1;
    record.camera_index = 2;
    EXPECT_THROW(writer.Write(record), core::FileError);  // no such camera
    record.camera_index = 1;
    EXPECT_THROW(writer.Write(record), core::FileError);  // wrong size and format
    record.camera_index = 0;
    record.timestamp_ns = -2;
    EXPECT_THROW(writer.Write(record), core::FileError);
    record.timestamp_ns = -1;
    record.dropped = true;
    EXPECT_THROW(writer.Write(record), core::FileError);  // a dropped frame with pixels
    EXPECT_TRUE(fs::exists(path.string() + ".tmp"));
    // Not closed: the temporary file goes, nothing appears at `path`.
  }
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  EXPECT_FALSE(fs::exists(path));

  FrameRecordingHeader bad = header;
  bad.cameras[1].name = "cam00";
  EXPECT_THROW(FrameRecordingWriter(path, bad), core::FileError);
  bad = header;
  bad.cameras[0].image_size = {0, 10};
  EXPECT_THROW(FrameRecordingWriter(path, bad), core::FileError);
  bad = header;
  bad.cameras[0].frame_rate_hz = -1.0;
  EXPECT_THROW(FrameRecordingWriter(path, bad), core::FileError);
  EXPECT_THROW(FrameRecordingWriter(path, FrameRecordingHeader{}), core::FileError);
  EXPECT_THROW(FrameRecordingWriter(folder_ / "missing" / "take.ocfr", header), core::FileError);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

TEST_F(FrameRecordingTest, MissingFilesAndFoldersAreFileErrors) {
  EXPECT_THROW(FrameRecordingReader(folder_ / "missing.ocfr"), core::FileError);
  EXPECT_THROW(FrameRecordingReader{folder_}, core::FileError);
  testing::WriteFileBytes(folder_ / "empty.ocfr", {});
  EXPECT_THROW(FrameRecordingReader(folder_ / "empty.ocfr"), core::FileError);
}

}  // namespace
}  // namespace opticap::io
