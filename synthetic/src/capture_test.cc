#include "opticap/synthetic/capture.h"

#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/c3d_writer.h"
#include "opticap/io/calibration_object_file.h"
#include "opticap/io/rig_file.h"
#include "opticap/synthetic/lframe.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/scene_file.h"
#include "opticap/synthetic/subject_pose.h"
#include "opticap/synthetic/wand.h"

namespace opticap::synthetic {
namespace {

namespace fs = std::filesystem;

fs::path FreshFolder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("opticap_capture_test_" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

std::string FileText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Every regular file under `folder`, relative, sorted.
std::vector<fs::path> FilesUnder(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), folder));
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::vector<std::string>> CsvRows(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

// A small walk: 4 cameras at 640×512, so that the tests stay quick.
Scene SmallWalk() {
  Scene scene = BuiltInScene("walk");
  scene.rig.camera_count = 4;
  scene.rig.image_size = {640, 512};
  return scene;
}

TEST(SynthesizeCapture, SameSeedGivesTheSameBytesForAnyThreadCount) {
  const fs::path a = FreshFolder("same_a");
  const fs::path b = FreshFolder("same_b");
  Scene scene = SmallWalk();
  scene.dropped_frame_probability = 0.1;
  CaptureOptions options;
  options.frame_count = 4;
  options.out_dir = a;
  options.threads = 1;
  SynthesizeCapture(scene, options);
  options.out_dir = b;
  options.threads = 3;
  SynthesizeCapture(scene, options);
  const std::vector<fs::path> files = FilesUnder(a);
  ASSERT_EQ(files, FilesUnder(b));
  EXPECT_GT(files.size(), 10u);
  for (const fs::path& file : files) EXPECT_EQ(FileText(a / file), FileText(b / file)) << file;

  // Another seed: another rig and other noise.
  const fs::path c = FreshFolder("same_c");
  scene.seed = 2;
  options.out_dir = c;
  SynthesizeCapture(scene, options);
  EXPECT_NE(FileText(a / "rig.toml"), FileText(c / "rig.toml"));
}

TEST(SynthesizeCapture, Truth2dHoldsTheProjectionOfTruthC3d) {
  const fs::path folder = FreshFolder("truth2d");
  CaptureOptions options;
  options.out_dir = folder;
  options.frame_count = 3;
  options.frames = FrameOutput::kNone;
  const CaptureReport report = SynthesizeCapture(SmallWalk(), options);
  EXPECT_EQ(report.marker_count, 41);
  const core::Rig rig = io::ReadRigFile(folder / "rig.toml");
  const core::MarkerTrajectories truth = io::TrajectoriesFromC3d(io::ReadC3d(folder / "truth.c3d"));
  ASSERT_EQ(truth.FrameCount(), 3);
  const auto rows = CsvRows(folder / "truth_2d.csv");
  ASSERT_EQ(rows.size(), 4u * 3u * 41u);
  int visible = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 6u);
    const core::Camera* camera = rig.Find(row[0]);
    ASSERT_NE(camera, nullptr) << row[0];
    const int frame = std::stoi(row[1]);
    const int marker = truth.FindMarker(row[2]);
    ASSERT_GE(marker, 0) << row[2];
    const auto uv = camera->ProjectToPixel(truth.At(frame, marker).p_in_world);
    ASSERT_TRUE(uv.has_value());
    // truth.c3d holds float mm: 1e-4 mm of rounding moves a pixel by far
    // less than 1e-3 px at these distances.
    EXPECT_NEAR(std::stod(row[3]), uv->x(), 1e-3);
    EXPECT_NEAR(std::stod(row[4]), uv->y(), 1e-3);
    visible += row[5] == "1";
  }
  // Most markers are seen by most cameras; some are hidden by the body.
  EXPECT_GT(visible, static_cast<int>(rows.size()) / 2);
  EXPECT_LT(visible, static_cast<int>(rows.size()));
}

TEST(SynthesizeCapture, DroppedFramesHaveNoImageAndNoVisibleMarkers) {
  const fs::path folder = FreshFolder("dropped");
  Scene scene = SmallWalk();
  scene.dropped_frame_probability = 0.3;
  CaptureOptions options;
  options.out_dir = folder;
  options.frame_count = 5;
  const CaptureReport report = SynthesizeCapture(scene, options);
  const auto dropped = CsvRows(folder / "dropped_frames.csv");
  EXPECT_EQ(static_cast<std::int64_t>(dropped.size()), report.dropped_frames);
  EXPECT_GT(report.dropped_frames, 0);
  EXPECT_EQ(report.frames_written + report.dropped_frames, 4 * 5);
  for (const auto& row : dropped) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.png", std::stoi(row[1]));
    EXPECT_FALSE(fs::exists(folder / "images" / row[0] / name));
  }
  for (const auto& row : CsvRows(folder / "truth_2d.csv")) {
    for (const auto& drop : dropped) {
      if (row[0] == drop[0] && row[1] == drop[1]) {
        EXPECT_EQ(row[5], "0");
      }
    }
  }
}

TEST(SynthesizeCapture, CalibrationSceneUsesTheRigOfTheSubjectScenes) {
  const fs::path walk = FreshFolder("calib_walk");
  const fs::path calibration = FreshFolder("calib");
  CaptureOptions options;
  options.frames = FrameOutput::kNone;
  options.frame_count = 2;
  options.out_dir = walk;
  SynthesizeCapture(BuiltInScene("walk"), options);
  options.out_dir = calibration;
  Scene scene = BuiltInScene("calibration");
  scene.calibration.board_poses.views_per_camera = 2;
  scene.calibration.board_poses.shared_views = 2;
  scene.calibration.lframe_frame_count = 2;
  SynthesizeCapture(scene, options);
  EXPECT_EQ(FileText(walk / "rig.toml"), FileText(calibration / "rig.toml"));
  for (const char* file : {"board.toml", "board/truth_corners.csv", "board/board_poses.csv", "wand/truth.c3d",
                           "wand/truth_2d.csv", "lframe/truth.c3d", "lframe/truth_2d.csv"}) {
    EXPECT_TRUE(fs::exists(calibration / file)) << file;
  }
  EXPECT_EQ(io::ReadC3d(calibration / "wand/truth.c3d").data.frame_count, 2);
  // The wand and the L-frame as a calibration reads them: the ones rendered.
  const core::CalibrationWand wand = io::ReadWandFile(calibration / "wand.toml");
  EXPECT_EQ(wand.positions_m, MakeWand3().positions_m);
  EXPECT_EQ(wand.marker_names, MakeWand3().marker_names);
  const core::CalibrationLFrame lframe = io::ReadLFrameFile(calibration / "lframe.toml");
  EXPECT_EQ(lframe.marker_names, MakeLFrame(4).marker_names);
  ASSERT_EQ(lframe.p_in_lframe.size(), 4u);
  for (std::size_t m = 0; m < 4; ++m) EXPECT_EQ(lframe.p_in_lframe[m], MakeLFrame(4).p_in_world[m]) << m;
}

TEST(SynthesizeCapture, FloorBoardLiesOnTheFloorInTheWorldFrame) {
  const fs::path folder = FreshFolder("floor_board");
  std::ofstream(folder / "scene.toml") << "[scene]\nbase = \"calibration\"\n[calibration]\nfloor_board = true\n"
                                          "lframe_frame_count = 2\n[calibration.board]\nrows = 5\ncols = 7\n"
                                          "tag_size_m = 0.14\n[calibration.board_poses]\nviews_per_camera = 1\n"
                                          "shared_views = 1\n";
  Scene scene = ReadSceneFile(folder / "scene.toml");
  ASSERT_TRUE(scene.calibration.floor_board);
  CaptureOptions options;
  options.frames = FrameOutput::kNone;
  options.frame_count = 2;
  options.out_dir = folder / "session";
  SynthesizeCapture(scene, options);
  EXPECT_TRUE(ReadSceneFile(folder / "session" / "scene.toml").calibration.floor_board);
  const core::Rig rig = io::ReadRigFile(folder / "session" / "rig.toml");
  const std::vector<core::BoardCorner> corners = scene.calibration.board.Corners();
  // Every camera's row of every corner, in frame 0, where the camera puts
  // the corner's place on the board taken as a place in the world.
  const auto rows = CsvRows(folder / "session" / "floorboard" / "truth_corners.csv");
  ASSERT_EQ(rows.size(), rig.cameras.size() * corners.size());
  std::map<std::string, int> visible_per_camera;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const core::Camera& camera = rig.cameras[r / corners.size()];
    const core::BoardCorner& corner = corners[r % corners.size()];
    ASSERT_EQ(rows[r][0], camera.name);
    EXPECT_EQ(rows[r][1], "0");
    EXPECT_EQ(std::stoi(rows[r][2]), corner.tag_id);
    const std::optional<Eigen::Vector2d> pixel = camera.ProjectToPixel(corner.p_in_board);
    ASSERT_TRUE(pixel.has_value());
    if (rows[r][6] == "1") {
      EXPECT_NEAR(std::stod(rows[r][4]), pixel->x(), 1e-6);
      EXPECT_NEAR(std::stod(rows[r][5]), pixel->y(), 1e-6);
      ++visible_per_camera[camera.name];
    }
  }
  // The default rig looks at the volume's centre, where the board lies:
  // every camera sees most of it.
  for (const core::Camera& camera : rig.cameras) {
    EXPECT_GT(visible_per_camera[camera.name], static_cast<int>(corners.size()) / 2) << camera.name;
  }
  const auto poses = CsvRows(folder / "session" / "floorboard" / "board_poses.csv");
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0][1], "1");
  for (std::size_t i = 2; i < 8; ++i) EXPECT_EQ(std::stod(poses[0][i]), 0.0);
}

TEST(SynthesizeCapture, SceneFileCarriesAChArUcoBoard) {
  const fs::path folder = FreshFolder("charuco_scene");
  Scene scene = BuiltInScene("calibration");
  core::CalibrationBoard& board = scene.calibration.board;
  board.kind = core::BoardKind::kCharuco;
  board.rows = 5;
  board.cols = 7;
  board.tag_size_m = 0.1;
  board.marker_size_m = 0.075;
  board.aruco_dictionary = core::ArucoDictionary::k5x5_100;
  board.legacy_layout = true;
  board.Check();
  WriteSceneFile(scene, folder / "scene.toml");
  const Scene reread = ReadSceneFile(folder / "scene.toml");
  EXPECT_EQ(reread.calibration.board, board);
  std::ofstream(folder / "bad.toml") << "[scene]\nbase = \"calibration\"\n[calibration.board]\ndictionary = \"DICT_9X9\"\n";
  EXPECT_THROW(ReadSceneFile(folder / "bad.toml"), core::Error);
}

TEST(SynthesizeCapture, SceneFileReproducesTheCapture) {
  const fs::path first = FreshFolder("scene_first");
  const fs::path second = FreshFolder("scene_second");
  Scene scene = SmallWalk();
  scene.seed = 5;
  CaptureOptions options;
  options.frames = FrameOutput::kNone;
  options.frame_count = 2;
  options.out_dir = first;
  SynthesizeCapture(scene, options);
  const Scene reread = ReadSceneFile(first / "scene.toml");
  options.frame_count.reset();
  options.out_dir = second;
  SynthesizeCapture(reread, options);
  for (const char* file : {"rig.toml", "scene.toml", "truth.c3d", "truth_2d.csv", "truth_blobs.csv"}) {
    EXPECT_EQ(FileText(first / file), FileText(second / file)) << file;
  }
}

TEST(SynthesizeCapture, TimeOffsetsSampleTheMotionAtEachCamerasExposure) {
  const fs::path folder = FreshFolder("offsets");
  Scene scene = SmallWalk();
  scene.rig.max_time_offset_s = 0.004;
  CaptureOptions options;
  options.out_dir = folder;
  options.frame_count = 3;
  options.frames = FrameOutput::kNone;
  SynthesizeCapture(scene, options);
  const core::Rig rig = io::ReadRigFile(folder / "rig.toml");
  int offset_cameras = 0;
  for (const core::Camera& camera : rig.cameras) offset_cameras += camera.time_offset_s != 0.0;
  EXPECT_EQ(offset_cameras, 4);

  const Subject subject = MakeCmu41Subject(scene.subject);
  ProceduralMotionOptions motion = scene.motion.procedural;
  motion.frame_count = 3;
  motion.rate_hz = rig.frame_rate_hz;
  const core::MarkerTrajectories nominal = io::TrajectoriesFromC3d(io::ReadC3d(folder / "truth.c3d"));
  double largest_shift_px = 0.0;
  for (const auto& row : CsvRows(folder / "truth_2d.csv")) {
    const core::Camera& camera = *rig.Find(row[0]);
    const int frame = std::stoi(row[1]);
    const int marker = subject.marker_set.Find(row[2]);
    ASSERT_GE(marker, 0);
    const double time_s = frame / rig.frame_rate_hz + camera.time_offset_s;
    const PosedSubject posed = PoseSubject(subject, ProceduralPoseAt(subject, motion, time_s));
    const Eigen::Vector2d uv = *camera.ProjectToPixel(posed.markers_in_world[static_cast<std::size_t>(marker)]);
    EXPECT_NEAR(std::stod(row[3]), uv.x(), 1e-9);
    EXPECT_NEAR(std::stod(row[4]), uv.y(), 1e-9);
    // truth.c3d holds the markers at the nominal frame times.
    const Eigen::Vector2d at_frame = *camera.ProjectToPixel(nominal.At(frame, nominal.FindMarker(row[2])).p_in_world);
    largest_shift_px = std::max(largest_shift_px, (at_frame - uv).norm());
  }
  // Up to 4 ms of walking (hands and feet near 2 m/s) seen at 640 px: a
  // shift far above the 1e-9 px agreement.
  EXPECT_GT(largest_shift_px, 0.1);
}

TEST(SynthesizeCapture, ExplicitRigFileIsUsedAndChecked) {
  const fs::path folder = FreshFolder("rig_file");
  RigOptions rig_options;
  rig_options.camera_count = 3;
  rig_options.image_size = {640, 512};
  core::Rig rig = GenerateRig(rig_options, 9);
  io::WriteRigFile(rig, folder / "given.toml");
  Scene scene = SmallWalk();
  scene.rig_file = folder / "given.toml";
  CaptureOptions options;
  options.out_dir = folder / "out";
  options.frame_count = 2;
  options.frames = FrameOutput::kNone;
  const CaptureReport report = SynthesizeCapture(scene, options);
  EXPECT_EQ(report.camera_count, 3);
  EXPECT_EQ(FileText(folder / "out" / "rig.toml"), FileText(folder / "given.toml"));

  // A camera turned away from the volume.
  rig.cameras[1].cam_from_world =
      core::Rigid3{Eigen::Quaterniond(Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY())),
                   Eigen::Vector3d::Zero()} *
      rig.cameras[1].cam_from_world;
  io::WriteRigFile(rig, folder / "away.toml");
  scene.rig_file = folder / "away.toml";
  try {
    SynthesizeCapture(scene, options);
    FAIL() << "expected an error";
  } catch (const core::FileError& error) {
    EXPECT_NE(std::string(error.what()).find("away.toml"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(rig.cameras[1].name), std::string::npos) << error.what();
  }
}

TEST(SynthesizeCapture, C3dWithoutLabelledPointsIsAnError) {
  const fs::path folder = FreshFolder("nolabels");
  core::MarkerTrajectories trajectories({"A", "B"}, 3, 100.0);
  io::C3dFile file = io::C3dFromTrajectories(trajectories, "mm");
  // Blank labels: a replay would not know which marker is which.
  for (io::C3dGroup& group : file.groups) {
    if (group.name != "POINT") continue;
    for (io::C3dParameter& parameter : group.parameters) {
      if (parameter.name == "LABELS") std::fill(parameter.chars.begin(), parameter.chars.end(), ' ');
    }
  }
  io::WriteC3d(file, folder / "blank.c3d");
  CaptureOptions options;
  options.out_dir = folder / "out";
  try {
    SynthesizeCapture(ReplayScene(folder / "blank.c3d"), options);
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("blank.c3d"), std::string::npos) << error.what();
  }
}

TEST(SynthesizeCapture, UnknownSceneNamesTheKnownOnes) {
  try {
    BuiltInScene("walkk");
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("walk, rom"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace opticap::synthetic
