#include "opticap/io/observation_frames.h"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

core::CameraFrame Record(int camera, std::int64_t frame, int centroids) {
  core::CameraFrame record;
  record.camera = core::CameraId(camera);
  record.frame = frame;
  record.timestamp_ns = frame * 1000 + camera;
  for (int i = 0; i < centroids; ++i) {
    core::Centroid centroid;
    centroid.position_px = {10.0 * camera + i, static_cast<double>(frame)};
    centroid.diameter_px = 4.0;
    centroid.intensity = 100.0;
    record.centroids.push_back(centroid);
  }
  return record;
}

class ObservationFramesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::FreshTestFolder("observation_frames",
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(folder_); }

  fs::path Write(const std::vector<core::CameraFrame>& records) {
    ObservationRecordingHeader header;
    for (int camera = 0; camera < 3; ++camera) {
      header.cameras.push_back({"cam0" + std::to_string(camera), {640, 480}, 100.0});
    }
    const fs::path path = folder_ / "take.ocob";
    ObservationRecordingWriter writer(path, header);
    for (const core::CameraFrame& record : records) writer.Write(record);
    writer.Close();
    return path;
  }

  fs::path folder_;
};

TEST_F(ObservationFramesTest, GroupsRecordsOutOfOrderIntoFrames) {
  // Camera 2 runs two frames ahead of the others; camera 1 stops after frame 1.
  const fs::path path = Write({Record(2, 0, 1), Record(2, 1, 2), Record(0, 0, 3), Record(1, 0, 1), Record(2, 2, 1),
                               Record(0, 1, 1), Record(1, 1, 2), Record(2, 3, 1), Record(0, 2, 2), Record(0, 3, 0)});
  ObservationRecordingReader reader(path);
  ObservationFrameReader frames_reader(reader);
  std::vector<core::CameraFrame> frames;
  std::vector<std::vector<int>> counts;  // per frame, per camera: centroids, -1 when dropped
  while (frames_reader.Next(frames)) {
    ASSERT_EQ(frames.size(), 3u);
    std::vector<int> row;
    for (int camera = 0; camera < 3; ++camera) {
      EXPECT_EQ(frames[camera].camera.value(), camera);
      EXPECT_EQ(frames[camera].frame, frames_reader.Frame());
      row.push_back(frames[camera].dropped ? -1 : static_cast<int>(frames[camera].centroids.size()));
    }
    counts.push_back(row);
  }
  const std::vector<std::vector<int>> expected = {{3, 1, 1}, {1, 2, 2}, {2, -1, 1}, {0, -1, 1}};
  EXPECT_EQ(counts, expected);
  EXPECT_EQ(frames_reader.Stats().frames, 4);
  EXPECT_EQ(frames_reader.Stats().missing_records, 2);
  EXPECT_EQ(frames_reader.Stats().dropped_records, 0);
}

TEST_F(ObservationFramesTest, ACameraWithoutRecordsIsDroppedEverywhere) {
  const fs::path path = Write({Record(0, 0, 1), Record(1, 0, 1), Record(0, 1, 1), Record(1, 1, 1)});
  ObservationRecordingReader reader(path);
  ObservationFrameReader frames_reader(reader);
  std::vector<core::CameraFrame> frames;
  int frame_count = 0;
  while (frames_reader.Next(frames)) {
    ++frame_count;
    EXPECT_TRUE(frames[2].dropped);
    EXPECT_TRUE(frames[2].centroids.empty());
    EXPECT_FALSE(frames[0].dropped);
  }
  EXPECT_EQ(frame_count, 2);
  EXPECT_EQ(frames_reader.Stats().missing_records, 2);
}

TEST_F(ObservationFramesTest, ARecordLaterThanTheWindowIsAnErrorNamingTheFile) {
  // Camera 1's frame 0 comes after camera 0 has reached frame 5, with a
  // window of 2 frames.
  std::vector<core::CameraFrame> records;
  for (int frame = 0; frame < 6; ++frame) records.push_back(Record(0, frame, 1));
  records.push_back(Record(1, 0, 1));
  const fs::path path = Write(records);
  ObservationRecordingReader reader(path);
  ObservationFramesOptions options;
  options.reorder_window_frames = 2;
  ObservationFrameReader frames_reader(reader, options);
  std::vector<core::CameraFrame> frames;
  try {
    while (frames_reader.Next(frames)) {
    }
    FAIL() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_NE(std::string(error.what()).find("take.ocob"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("camera cam01, frame 0"), std::string::npos) << error.what();
  }
}

TEST_F(ObservationFramesTest, AnEmptyRecordingHasNoFrames) {
  const fs::path path = Write({});
  ObservationRecordingReader reader(path);
  ObservationFrameReader frames_reader(reader);
  std::vector<core::CameraFrame> frames;
  EXPECT_FALSE(frames_reader.Next(frames));
  EXPECT_EQ(frames_reader.Frame(), -1);
}

TEST(ObservationFramesOptionsTest, RejectsANegativeWindow) {
  ObservationFramesOptions options;
  options.reorder_window_frames = -1;
  EXPECT_THROW(options.Check(), core::Error);
}

}  // namespace
}  // namespace opticap::io
