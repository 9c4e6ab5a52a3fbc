// C3dStreamReader gives exactly the samples ReadC3d gives, frame by frame,
// across chunk boundaries and after seeks; on hand-built and real files.

#include "opticap/io/c3d_stream.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "c3d_test_file_builder.h"
#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

// `bytes` as the file `name` in a fresh folder of its own.
fs::path WriteTemporary(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const fs::path path = testing::FreshTestFolder("c3d_stream", fs::path(name).stem().string()) / name;
  testing::WriteFileBytes(path, bytes);
  return path;
}

void ExpectSameSample(const C3dPointSample& a, const C3dPointSample& b, int frame, int point) {
  // Bitwise-equal floats (NaN included): compare representations.
  EXPECT_TRUE(testing::IdenticalSamples(a, b)) << "frame " << frame << " point " << point;
}

// Streams every frame of `path` and compares with ReadC3d.
void ExpectStreamMatchesWholeRead(const fs::path& path, const C3dReadOptions& options = {}) {
  const C3dFile whole = ReadC3d(path, options);
  C3dStreamReader stream(path, options);
  const C3dFile& metadata = stream.Metadata();
  EXPECT_TRUE(metadata.data.points.empty());
  EXPECT_TRUE(metadata.data.analog.empty());
  ASSERT_EQ(stream.FrameCount(), whole.data.frame_count);
  EXPECT_EQ(metadata.data.point_count, whole.data.point_count);
  EXPECT_EQ(metadata.data.analog_channel_count, whole.data.analog_channel_count);
  EXPECT_EQ(metadata.PointLabels(), whole.PointLabels());
  EXPECT_EQ(metadata.groups.size(), whole.groups.size());
  const std::size_t points = static_cast<std::size_t>(whole.data.point_count);
  const std::size_t analog =
      static_cast<std::size_t>(whole.data.analog_channel_count * whole.data.analog_samples_per_frame);
  C3dFrame frame;
  int count = 0;
  while (stream.ReadFrame(frame)) {
    ASSERT_EQ(frame.index, count);
    EXPECT_EQ(frame.frame_number, whole.FirstFrame() + count);
    ASSERT_EQ(frame.points.size(), points);
    ASSERT_EQ(frame.analog.size(), analog);
    for (std::size_t p = 0; p < points; ++p) {
      ExpectSameSample(frame.points[p], whole.data.points[count * points + p], count,
                       static_cast<int>(p));
    }
    for (std::size_t a = 0; a < analog; ++a) {
      ASSERT_EQ(std::memcmp(&frame.analog[a], &whole.data.analog[count * analog + a], sizeof(float)), 0)
          << "frame " << count << " analog value " << a;
    }
    ++count;
  }
  EXPECT_EQ(count, whole.data.frame_count);
  EXPECT_FALSE(stream.ReadFrame(frame));

  // Random access: back to the middle and the start.
  if (count > 2) {
    for (int target : {count / 2, 0, count - 1}) {
      stream.Seek(target);
      EXPECT_EQ(stream.NextFrame(), target);
      ASSERT_TRUE(stream.ReadFrame(frame));
      EXPECT_EQ(frame.index, target);
      for (std::size_t p = 0; p < points; ++p) {
        ExpectSameSample(frame.points[p], whole.data.points[target * points + p], target,
                         static_cast<int>(p));
      }
    }
  }
}

TEST(C3dStream, MatchesWholeReadOnEveryVariant) {
  int n = 0;
  for (C3dProcessor processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kSgiMips}) {
    for (C3dStorage storage : {C3dStorage::kFloat, C3dStorage::kInteger}) {
      SCOPED_TRACE(std::string(ToString(processor)) + " " + std::string(ToString(storage)));
      const fs::path path = WriteTemporary("c3d_stream_variant_" + std::to_string(n++) + ".c3d",
                                           testing::MakeSmallFile(processor, storage, 5, 30).Build());
      ExpectStreamMatchesWholeRead(path);
    }
  }
}

TEST(C3dStream, AcrossChunksAndWithLongFrameCounts) {
  // 70000 frames of 3 float points (48 bytes each, 3.4 MB): many chunks.
  const int frames = 70000;
  testing::C3dTestFileBuilder b = testing::MakePointFile(C3dProcessor::kSgiMips, 3, 65535, -0.5f, 200.0);
  b.AddGroup({2, "TRIAL", "", false});
  b.AddInt16(2, "ACTUAL_START_FIELD", {10, 0});
  b.AddInt16(2, "ACTUAL_END_FIELD", {4473, 1});  // 4473 + 65536 = 70009 = 10 + 70000 - 1
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < 3; ++p) {
      b.DataFloat(static_cast<float>(f));
      b.DataFloat(static_cast<float>(p));
      b.DataFloat(static_cast<float>(f % 7));
      b.DataFloat(f % 11 == 0 ? -1.0f : static_cast<float>(p * 256 + f % 100));
    }
  }
  const fs::path path = WriteTemporary("c3d_stream_long.c3d", b.Build());
  C3dStreamReader stream(path);
  ASSERT_EQ(stream.FrameCount(), frames);
  EXPECT_EQ(stream.Metadata().FirstFrame(), 10);
  ExpectStreamMatchesWholeRead(path);
}

TEST(C3dStream, LenientOptionAppliesToo) {
  const fs::path path = WriteTemporary(
      "c3d_stream_lenient.c3d",
      testing::MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat, 4, 10).Build());
  C3dReadOptions lenient;
  lenient.lenient_missing = true;
  ExpectStreamMatchesWholeRead(path, lenient);
}

TEST(C3dStream, SeekOutsideTheFramesAndBadFiles) {
  const fs::path path = WriteTemporary(
      "c3d_stream_seek.c3d",
      testing::MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kInteger, 2, 4).Build());
  C3dStreamReader stream(path);
  EXPECT_THROW(stream.Seek(-1), core::FileError);
  EXPECT_THROW(stream.Seek(5), core::FileError);
  stream.Seek(4);
  C3dFrame frame;
  EXPECT_FALSE(stream.ReadFrame(frame));

  EXPECT_THROW(C3dStreamReader(fs::path(::testing::TempDir()) / "no_such_file.c3d"), core::FileError);
  EXPECT_THROW(C3dStreamReader(fs::path(::testing::TempDir())), core::FileError);
  std::vector<std::uint8_t> bytes =
      testing::MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kInteger, 2, 4).Build();
  bytes.resize(600);
  const fs::path cut = WriteTemporary("c3d_stream_cut.c3d", bytes);
  try {
    C3dStreamReader bad(cut);
    FAIL() << "a file cut inside its parameter section must not open";
  } catch (const core::FileError& error) {
    EXPECT_NE(std::string(error.what()).find("c3d_stream_cut.c3d: "), std::string::npos);
  }
}

// Real files: each processor, both storages, analog data, the known layout
// defects.
TEST(C3dStream, MatchesWholeReadOnRealFiles) {
  const fs::path directory = testing::RealC3dFolder();
  if (!fs::is_directory(directory)) {
    GTEST_SKIP() << "C3D reference data not found at " << directory;
  }
  for (const char* name :
       {"sample01_Eb015vr.c3d", "sample01_Eb015si.c3d", "sample02_pc_int.c3d",
        "sample24_MotionMonitorC3D.c3d", "ezc3d_Optotrak.c3d", "03_rolling.c3d",
        "sample35_MegaElectronics_EMG.c3d", "opensim_task.c3d"}) {
    SCOPED_TRACE(name);
    const fs::path path = directory / name;
    ASSERT_TRUE(fs::exists(path)) << path;
    ExpectStreamMatchesWholeRead(path);
  }
}

}  // namespace
}  // namespace opticap::io
