// `opticap reconstruct` on bad input (rig and recording that disagree, empty
// frames, missing records, centroids outside the image, a marker set that
// names a marker twice): an error naming the files and what differs, or a
// warning with the count in the report while the rest of the take is
// reconstructed. The scene is built here: six markers drifting through the
// middle of a synthetic 8-camera rig for 40 frames, projected exactly.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/core/observation.h"
#include "opticap/core/rig.h"
#include "opticap/core/trajectories.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/observation_recording.h"
#include "opticap/io/rig_file.h"
#include "opticap/synthetic/rig_generator.h"
#include "run_command.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 40;
constexpr int kMarkers = 6;
constexpr double kRateHz = 120.0;

// Marker k at frame f: on a 0.5 m grid around the volume centre, drifting
// at 0.3 m/s along x and bobbing 2 cm in z.
Eigen::Vector3d MarkerInWorld(int marker, int frame) {
  const double t_s = frame / kRateHz;
  return {-0.25 + 0.5 * (marker % 3) - 0.2 + 0.3 * t_s, -0.25 + 0.5 * (marker / 3),
          1.0 + 0.15 * marker + 0.02 * std::sin(2.0 * t_s * (marker + 1))};
}

core::Rig SceneRig() {
  synthetic::RigOptions options;
  options.frame_rate_hz = kRateHz;
  return synthetic::GenerateRig(options, 5);
}

io::ObservationRecordingHeader HeaderOf(const core::Rig& rig) {
  io::ObservationRecordingHeader header;
  for (const core::Camera& camera : rig.cameras) header.cameras.push_back({camera.name, camera.image_size, kRateHz});
  return header;
}

// Every (camera, frame) record of the scene, frame by frame, cameras in rig
// order: the exact projections of the markers each camera sees.
std::vector<core::CameraFrame> SceneRecords(const core::Rig& rig) {
  std::vector<core::CameraFrame> records;
  for (int frame = 0; frame < kFrames; ++frame) {
    for (const core::Camera& camera : rig.cameras) {
      core::CameraFrame record{camera.id, frame, -1, false, {}};
      for (int marker = 0; marker < kMarkers; ++marker) {
        const std::optional<Eigen::Vector2d> pixel = camera.ProjectToPixel(MarkerInWorld(marker, frame));
        if (!pixel || !camera.InImage(*pixel)) continue;
        core::Centroid centroid;
        centroid.position_px = *pixel;
        centroid.diameter_px = 4.0;
        centroid.intensity = 1000.0;
        record.centroids.push_back(centroid);
      }
      records.push_back(std::move(record));
    }
  }
  return records;
}

void WriteRecording(const fs::path& path, const io::ObservationRecordingHeader& header,
                    const std::vector<core::CameraFrame>& records) {
  io::ObservationRecordingWriter writer(path, header);
  for (const core::CameraFrame& record : records) writer.Write(record);
  writer.Close();
}

int LineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

bool Holds(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class CliReconstructTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = MakeTempFolder("opticap-cli-reconstruct");
    io::WriteRigFile(rig_, RigPath());
  }
  void TearDown() override { fs::remove_all(folder_); }

  fs::path RigPath() const { return folder_ / "rig.toml"; }
  fs::path ObsPath() const { return folder_ / "obs.ocob"; }
  fs::path TakePath() const { return folder_ / "take.c3d"; }
  fs::path ReportPath() const { return folder_ / "report.json"; }

  CommandResult Reconstruct(const fs::path& rig, const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> args = {"reconstruct", "--rig",  rig.string(),      "--obs",    ObsPath().string(),
                                     "--out",       TakePath().string(), "--report", ReportPath().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunOpticap(args);
  }

  // `result` failed with exit status 1 and one line "opticap reconstruct: …"
  // holding every one of `parts`; nothing was written.
  void ExpectOneLineError(const CommandResult& result, const std::vector<std::string>& parts) const {
    EXPECT_EQ(result.exit_status, 1) << result.err;
    EXPECT_EQ(LineCount(result.err), 1) << result.err;
    EXPECT_EQ(result.err.rfind("opticap reconstruct: ", 0), 0u) << result.err;
    for (const std::string& part : parts) EXPECT_TRUE(Holds(result.err, part)) << "'" << part << "' in " << result.err;
    EXPECT_FALSE(fs::exists(TakePath()));
  }

  nlohmann::json Report() const {
    std::ifstream in(ReportPath());
    return nlohmann::json::parse(in);
  }

  // The take written, with the largest distance of a measured sample from
  // the nearest true marker of its frame and their count.
  struct TakeCheck {
    int frames = 0;
    int columns = 0;
    std::int64_t measured = 0;
    double max_error_m = 0.0;
  };
  TakeCheck CheckTake() const {
    const core::MarkerTrajectories take = io::TrajectoriesFromC3d(io::ReadC3d(TakePath()));
    TakeCheck check;
    check.frames = take.FrameCount();
    check.columns = take.MarkerCount();
    for (int frame = 0; frame < take.FrameCount(); ++frame) {
      for (int column = 0; column < take.MarkerCount(); ++column) {
        const core::MarkerSample& sample = take.At(frame, column);
        if (sample.state != core::SampleState::kMeasured) continue;
        ++check.measured;
        double nearest_m = std::numeric_limits<double>::infinity();
        for (int marker = 0; marker < kMarkers; ++marker) {
          nearest_m = std::min(nearest_m, (sample.p_in_world - MarkerInWorld(marker, frame)).norm());
        }
        check.max_error_m = std::max(check.max_error_m, nearest_m);
      }
    }
    return check;
  }

  core::Rig rig_ = SceneRig();
  io::ObservationRecordingHeader header_ = HeaderOf(rig_);
  std::vector<core::CameraFrame> records_ = SceneRecords(rig_);
  fs::path folder_;
};

// The reference the other cases are measured against: every marker in
// every frame, no warning.
TEST_F(CliReconstructTest, CleanSceneIsReconstructedWhole) {
  WriteRecording(ObsPath(), header_, records_);
  const CommandResult result = Reconstruct(RigPath());
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_FALSE(Holds(result.err, "warning")) << result.err;
  const nlohmann::json report = Report();
  EXPECT_EQ(report["frames"], kFrames);
  EXPECT_EQ(report["markers"], kMarkers);
  EXPECT_EQ(report["measured_samples"], kFrames * kMarkers);
  EXPECT_EQ(report["missing_camera_records"], 0);
  EXPECT_TRUE(report["warnings"].empty()) << report["warnings"];
  const TakeCheck take = CheckTake();
  EXPECT_EQ(take.frames, kFrames);
  EXPECT_EQ(take.measured, kFrames * kMarkers);
  EXPECT_LT(take.max_error_m, 1e-6);
}

TEST_F(CliReconstructTest, RigWithFewerCamerasIsAnErrorNamingBothFilesAndCounts) {
  WriteRecording(ObsPath(), header_, records_);
  core::Rig fewer = rig_;
  fewer.cameras.pop_back();
  const fs::path rig_path = folder_ / "rig7.toml";
  io::WriteRigFile(fewer, rig_path);
  ExpectOneLineError(Reconstruct(rig_path), {ObsPath().string(), rig_path.string(), "has 8 cameras",
                                             "has 7", "cam07 of the recording is not in the rig"});
}

TEST_F(CliReconstructTest, RigWithMoreCamerasOfOtherNamesIsAnError) {
  WriteRecording(ObsPath(), header_, records_);
  synthetic::RigOptions options;
  options.camera_count = 9;
  core::Rig more = synthetic::GenerateRig(options, 5);
  for (core::Camera& camera : more.cameras) camera.name = "side" + camera.name;
  const fs::path rig_path = folder_ / "rig9.toml";
  io::WriteRigFile(more, rig_path);
  ExpectOneLineError(Reconstruct(rig_path), {ObsPath().string(), rig_path.string(), "has 8 cameras", "has 9",
                                             "cam00 of the recording is not in the rig"});
}

// A rig camera the recording does not name (unplugged for the take) is a
// warning: it counts as dropped in every frame, the others reconstruct.
TEST_F(CliReconstructTest, RigCameraWithoutObservationsIsDroppedWithAWarning) {
  std::vector<core::CameraFrame> records;
  io::ObservationRecordingHeader header = header_;
  header.cameras.pop_back();
  for (const core::CameraFrame& record : records_) {
    if (record.camera.value() != 7) records.push_back(record);
  }
  WriteRecording(ObsPath(), header, records);
  const CommandResult result = Reconstruct(RigPath());
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.err, "warning: rig camera cam07 has no observations in " + ObsPath().string()))
      << result.err;
  const nlohmann::json report = Report();
  EXPECT_EQ(report["frame_reconstruction"]["dropped_camera_frames"], kFrames);
  EXPECT_EQ(report["measured_samples"], kFrames * kMarkers);
  EXPECT_LT(CheckTake().max_error_m, 1e-6);
}

TEST_F(CliReconstructTest, ImageSizeMismatchIsAnErrorNamingTheCameraAndBothSizes) {
  WriteRecording(ObsPath(), header_, records_);
  core::Rig smaller = rig_;
  smaller.cameras[3].image_size = {1024, 768};
  const fs::path rig_path = folder_ / "rig_small.toml";
  io::WriteRigFile(smaller, rig_path);
  ExpectOneLineError(Reconstruct(rig_path), {ObsPath().string(), rig_path.string(), "camera cam03",
                                             "1280 x 1024", "1024 x 768"});
}

TEST_F(CliReconstructTest, OtherCameraNamesOfTheSameCountAreMatchedByOrderWithAWarning) {
  io::ObservationRecordingHeader header = header_;
  for (io::ObservationRecordingCamera& camera : header.cameras) camera.name = "serial-" + camera.name;
  WriteRecording(ObsPath(), header, records_);
  const CommandResult result = Reconstruct(RigPath());
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.err, "warning: the camera names of " + ObsPath().string() + " are not those of " +
                                    RigPath().string() + "; cameras matched by order"))
      << result.err;
  EXPECT_EQ(Report()["measured_samples"], kFrames * kMarkers);
  const TakeCheck take = CheckTake();
  EXPECT_EQ(take.measured, kFrames * kMarkers);
  EXPECT_LT(take.max_error_m, 1e-6);
}

// Frame 10 is empty in every camera, frame 30 has no record at all, and
// camera 2 has no record for frames 20..22: the take keeps all 40 frames,
// the two blank frames are gaps that gap filling closes, the missing records
// are counted and warned about, and every other sample is measured.
TEST_F(CliReconstructTest, EmptyFramesAndMissingRecordsCostOnlyThemselves) {
  std::vector<core::CameraFrame> records;
  int missing = 0;
  for (core::CameraFrame record : records_) {
    const int camera = record.camera.value();
    if (record.frame == 30 || (camera == 2 && record.frame >= 20 && record.frame <= 22)) {
      ++missing;
      continue;
    }
    if (record.frame == 10) record.centroids.clear();
    records.push_back(std::move(record));
  }
  ASSERT_EQ(missing, 8 + 3);
  WriteRecording(ObsPath(), header_, records);
  const CommandResult result = Reconstruct(RigPath());
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.err, "warning: 11 camera frames were dropped\n")) << result.err;
  EXPECT_TRUE(Holds(result.err, "warning: 11 of the dropped camera frames have no record in " + ObsPath().string()))
      << result.err;
  const nlohmann::json report = Report();
  EXPECT_EQ(report["frames"], kFrames);
  EXPECT_EQ(report["missing_camera_records"], missing);
  EXPECT_EQ(report["frame_reconstruction"]["dropped_camera_frames"], missing);
  EXPECT_EQ(report["markers"], kMarkers);
  EXPECT_EQ(report["measured_samples"], (kFrames - 2) * kMarkers);
  EXPECT_EQ(report["filled_samples"], 2 * kMarkers);
  EXPECT_EQ(report["missing_samples"], 0);
  const TakeCheck take = CheckTake();
  EXPECT_EQ(take.frames, kFrames);
  EXPECT_EQ(take.measured, (kFrames - 2) * kMarkers);
  EXPECT_LT(take.max_error_m, 1e-6);
}

// Centroids outside the image (left of -0.5, at the width, below the
// height) are skipped, counted and warned about; the markers are not
// disturbed.
TEST_F(CliReconstructTest, CentroidsOutsideTheImageAreSkippedCountedAndWarned) {
  int outside = 0;
  for (core::CameraFrame& record : records_) {
    if (record.frame % 4 != 1) continue;
    for (const Eigen::Vector2d& pixel_px : {Eigen::Vector2d(-0.6, 100.0), Eigen::Vector2d(1279.5, 300.0),
                                            Eigen::Vector2d(640.0, 5000.0)}) {
      core::Centroid centroid;
      centroid.position_px = pixel_px;
      centroid.diameter_px = 4.0;
      record.centroids.insert(record.centroids.begin(), centroid);
      ++outside;
    }
  }
  ASSERT_EQ(outside, 10 * 8 * 3);
  WriteRecording(ObsPath(), header_, records_);
  const CommandResult result = Reconstruct(RigPath());
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.err, "warning: " + std::to_string(outside) +
                                    " centroids outside their camera's image were skipped"))
      << result.err;
  const nlohmann::json report = Report();
  EXPECT_EQ(report["frame_reconstruction"]["outside_image_centroids"], outside);
  EXPECT_EQ(report["frame_reconstruction"]["non_finite_centroids"], 0);
  EXPECT_EQ(report["markers"], kMarkers);
  EXPECT_EQ(report["measured_samples"], kFrames * kMarkers);
  EXPECT_LT(CheckTake().max_error_m, 1e-6);
}

TEST_F(CliReconstructTest, MarkerSetNamingAMarkerTwiceIsAnErrorNamingTheFileLineAndMarker) {
  WriteRecording(ObsPath(), header_, records_);
  const fs::path markerset = folder_ / "twice.toml";
  std::ofstream(markerset) << "[template]\nname = \"twice\"\nheight_m = 1.7\nmarker_radius_m = 0.007\n"
                              "\n[[joints]]\nname = \"Root\"\nparent = \"\"\noffset_m = [0, 0, 1]\ntype = \"free\"\n"
                              "\n[[markers]]\nname = \"C7\"\njoint = \"Root\"\noffset_m = [0.05, 0, 0]\n"
                              "\n[[markers]]\nname = \"T10\"\njoint = \"Root\"\noffset_m = [0, 0.05, 0]\n"
                              "\n[[markers]]\nname = \"C7\"\njoint = \"Root\"\noffset_m = [0, 0, 0.05]\n";
  ExpectOneLineError(Reconstruct(RigPath(), {"--markerset", markerset.string()}),
                     {markerset.string() + ": markers[2] (C7) name: 'C7' (line 23) is the name of markers[0] (line 13)"
                                           " too"});
}

}  // namespace
}  // namespace opticap::tests
