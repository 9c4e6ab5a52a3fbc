#include "record_file.h"

#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "crc32.h"
#include "io_test_support.h"
#include "little_endian.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

// A format of the framing that neither recording is: three bytes of its own
// per camera, tighter limits.
constexpr RecordFileFormat kTestFormat{
    .name = "test recording",
    .article = "a",
    .file_magic = {'O', 'P', 'T', 'C', 'T', 'S', 'T', '1'},
    .record_magic = {'T', 'S', 'T', 'R'},
    .version = 7,
    .max_cameras = 4,
    .max_side_px = 100,
    .max_pixels = 5000,
    .camera_field_bytes = 3,
};

std::vector<RecordFileCamera> TestCameras() {
  return {{"left", {100, 50}, 30.0, {1, 2, 3}, 0}, {"right one", {64, 64}, 0.0, {9, 8, 7}, 0}};
}

struct TestRecord {
  RecordHead head;
  std::vector<std::uint8_t> payload;
};

std::vector<TestRecord> TestRecords() {
  return {{{.camera_index = 0, .frame_index = 0, .timestamp_ns = 5, .format_byte = 2, .count = 3}, {10, 20, 30}},
          {{.camera_index = 1, .frame_index = 4, .timestamp_ns = -1, .dropped = true}, {}},
          {{.camera_index = 0, .frame_index = 1, .timestamp_ns = 6, .count = 1}, {0xFF}}};
}

std::string ProblemOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const core::FileError& error) {
    return error.problem();
  }
  return "no error";
}

class RecordFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::FreshTestFolder("record_file", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    path_ = folder_ / "take.tst";
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::vector<std::uint8_t> WriteTestFile() {
    RecordFileWriter writer(path_, kTestFormat, TestCameras());
    for (const TestRecord& record : TestRecords()) writer.Write(record.head, record.payload);
    EXPECT_TRUE(fs::exists(path_.string() + ".tmp"));
    writer.Close();
    EXPECT_FALSE(fs::exists(path_.string() + ".tmp"));
    return testing::FileBytes(path_);
  }

  RecordFileReader Reader(const std::vector<std::uint8_t>& bytes) {
    return RecordFileReader(std::make_unique<std::istringstream>(std::string(bytes.begin(), bytes.end())), path_,
                            kTestFormat);
  }

  fs::path folder_;
  fs::path path_;
};

TEST_F(RecordFileTest, HeaderAndRecordsHaveTheSharedLayout) {
  const std::vector<std::uint8_t> bytes = WriteTestFile();
  // Header: magic, version, size, count; per camera name length, name,
  // width, height, the format's 3 bytes, rate; CRC.
  const std::size_t header_size = 20 + (1 + 4 + 4 + 4 + 3 + 8) + (1 + 9 + 4 + 4 + 3 + 8) + 4;
  ASSERT_GT(bytes.size(), header_size);
  EXPECT_EQ(std::memcmp(bytes.data(), "OPTCTST1", 8), 0);
  EXPECT_EQ(GetLe32(&bytes[8]), 7u);
  EXPECT_EQ(GetLe32(&bytes[12]), header_size);
  EXPECT_EQ(GetLe32(&bytes[16]), 2u);
  EXPECT_EQ(bytes[20], 4u);
  EXPECT_EQ(GetLe32(&bytes[25]), 100u);
  EXPECT_EQ(GetLe32(&bytes[29]), 50u);
  EXPECT_EQ(bytes[33], 1u);
  EXPECT_EQ(bytes[35], 3u);
  EXPECT_EQ(GetLeDouble(&bytes[36]), 30.0);
  EXPECT_EQ(GetLe32(&bytes[header_size - 4]),
            ComputeCrc32(std::span<const std::uint8_t>(bytes.data(), header_size - 4)));

  std::size_t at = header_size;
  for (const TestRecord& record : TestRecords()) {
    SCOPED_TRACE(at);
    ASSERT_LE(at + 36 + record.payload.size(), bytes.size());
    EXPECT_EQ(std::memcmp(&bytes[at], "TSTR", 4), 0);
    EXPECT_EQ(GetLe32(&bytes[at + 4]), static_cast<std::uint32_t>(record.head.camera_index));
    EXPECT_EQ(static_cast<std::int64_t>(GetLe64(&bytes[at + 8])), record.head.frame_index);
    EXPECT_EQ(static_cast<std::int64_t>(GetLe64(&bytes[at + 16])), record.head.timestamp_ns);
    EXPECT_EQ(bytes[at + 24], record.head.dropped ? 1u : 0u);
    EXPECT_EQ(bytes[at + 25], record.head.format_byte);
    EXPECT_EQ(GetLe16(&bytes[at + 26]), 0u);
    EXPECT_EQ(GetLe32(&bytes[at + 28]), record.head.count);
    const std::size_t crc_at = at + 32 + record.payload.size();
    EXPECT_EQ(GetLe32(&bytes[crc_at]), ComputeCrc32(std::span<const std::uint8_t>(&bytes[at], crc_at - at)));
    at = crc_at + 4;
  }
  EXPECT_EQ(at, bytes.size());
}

TEST_F(RecordFileTest, ReaderGivesBackCamerasHeadsAndPayloads) {
  RecordFileReader reader = Reader(WriteTestFile());
  const std::vector<RecordFileCamera> cameras = TestCameras();
  ASSERT_EQ(reader.Cameras().size(), cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    EXPECT_EQ(reader.Cameras()[i].name, cameras[i].name);
    EXPECT_EQ(reader.Cameras()[i].image_size, cameras[i].image_size);
    EXPECT_EQ(reader.Cameras()[i].frame_rate_hz, cameras[i].frame_rate_hz);
    EXPECT_EQ(reader.Cameras()[i].fields, cameras[i].fields);
  }
  EXPECT_EQ(reader.Cameras()[0].fields_offset, 20 + 1 + 4 + 8);

  RecordHead head;
  for (const TestRecord& record : TestRecords()) {
    ASSERT_TRUE(reader.NextHead(head));
    EXPECT_EQ(head.camera_index, record.head.camera_index);
    EXPECT_EQ(head.frame_index, record.head.frame_index);
    EXPECT_EQ(head.timestamp_ns, record.head.timestamp_ns);
    EXPECT_EQ(head.dropped, record.head.dropped);
    EXPECT_EQ(head.format_byte, record.head.format_byte);
    EXPECT_EQ(head.count, record.head.count);
    const std::span<const std::uint8_t> payload = reader.ReadPayload(record.payload.size());
    EXPECT_EQ(std::vector<std::uint8_t>(payload.begin(), payload.end()), record.payload);
  }
  EXPECT_FALSE(reader.NextHead(head));
  EXPECT_EQ(reader.RecordCount(), 3);
  EXPECT_EQ(reader.Offset(), static_cast<std::int64_t>(fs::file_size(path_)));
}

TEST_F(RecordFileTest, FailuresNameTheRecordAndTheByte) {
  const std::vector<std::uint8_t> bytes = WriteTestFile();
  const std::int64_t first = GetLe32(&bytes[12]);
  RecordFileReader reader = Reader(bytes);
  RecordHead head;
  ASSERT_TRUE(reader.NextHead(head));
  EXPECT_EQ(ProblemOf([&] { reader.FailRecord(25, "bad format byte"); }),
            "byte " + std::to_string(first + 25) + ": record 0: bad format byte");
  reader.ReadPayload(3);
  ASSERT_TRUE(reader.NextHead(head));
  EXPECT_EQ(ProblemOf([&] { reader.FailRecord(0, "x"); }), "byte " + std::to_string(first + 39) + ": record 1: x");

  // The reserved bytes, a payload size the file cannot hold, the frame order.
  std::vector<std::uint8_t> reserved = bytes;
  reserved[static_cast<std::size_t>(first) + 27] = 1;
  RecordFileReader with_reserved = Reader(reserved);
  EXPECT_EQ(ProblemOf([&] { with_reserved.NextHead(head); }),
            "byte " + std::to_string(first + 26) + ": record 0: reserved bytes are not zero");
  RecordFileReader too_long = Reader(bytes);
  ASSERT_TRUE(too_long.NextHead(head));
  EXPECT_NE(ProblemOf([&] { too_long.ReadPayload(bytes.size()); }).find("record 0: cut short"), std::string::npos);

  EXPECT_EQ(ProblemOf([] { RecordFileReader::Open("/no/such/folder/take.tst", kTestFormat); }), "no such file");
  EXPECT_EQ(ProblemOf([&] { RecordFileReader::Open(folder_, kTestFormat); }), "is a folder, not a test recording");
  EXPECT_EQ(ProblemOf([&] { Reader({'G', 'I', 'F', '8', '9', 'a'}); }),
            "byte 0: not an opticap test recording (no OPTCTST1 at the start)");
}

TEST_F(RecordFileTest, WriterChecksHeadsAgainstTheCameras) {
  RecordFileWriter writer(path_, kTestFormat, TestCameras());
  writer.Write({.camera_index = 1, .frame_index = 3}, {});
  EXPECT_EQ(ProblemOf([&] { writer.CheckHead({.camera_index = 2}); }), "record 1: camera index 2 out of range");
  EXPECT_EQ(ProblemOf([&] { writer.CheckHead({.camera_index = 1, .frame_index = 3}); }),
            "record 1: frame index 3 of camera 'right one' must be >= 0 and above its previous one");
  EXPECT_EQ(ProblemOf([&] { writer.CheckHead({.camera_index = 0, .timestamp_ns = -2}); }),
            "record 1: timestamp below -1");
  writer.CheckHead({.camera_index = 0, .frame_index = 0});
  writer.Close();
  EXPECT_EQ(ProblemOf([&] { writer.Write({}, {}); }), "write after Close()");
  EXPECT_EQ(RecordFileReader(RecordFileReader::Open(path_, kTestFormat), path_, kTestFormat).Cameras().size(), 2u);
}

TEST(RecordFileCameras, ChecksCountNamesSizesAndRates) {
  std::vector<RecordFileCamera> cameras = TestCameras();
  EXPECT_NO_THROW(CheckRecordFileCameras(kTestFormat, cameras));
  const auto problem = [](const std::vector<RecordFileCamera>& bad) {
    try {
      CheckRecordFileCameras(kTestFormat, bad);
    } catch (const core::Error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(problem({}), "a test recording needs at least one camera");
  EXPECT_EQ(problem(std::vector<RecordFileCamera>(5, cameras[0])), "a test recording holds at most 4 cameras, not 5");
  std::vector<RecordFileCamera> bad = cameras;
  bad[1].name = "left";
  EXPECT_EQ(problem(bad), "camera 1: name 'left' used twice");
  bad = cameras;
  bad[0].image_size = {100, 51};  // 5100 pixels, above the format's 5000
  EXPECT_EQ(problem(bad), "camera 0: image size 100 x 51 is outside the recording's limits");
  bad = cameras;
  bad[1].frame_rate_hz = -1.0;
  EXPECT_EQ(problem(bad), "camera 1: frame rate must be finite and >= 0");
}

}  // namespace
}  // namespace opticap::io
