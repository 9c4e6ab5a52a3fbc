// `opticap detect`: a synthetic capture as an image folder and as a frame
// recording gives the same observations; isolated visible markers are found
// within 0.3 px of their ideal blob centroid; bad inputs give a one-line
// error naming the file.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <tuple>

#include <gtest/gtest.h>

#include "csv_table.h"
#include "opticap/core/observation.h"
#include "opticap/io/observation_recording.h"
#include "run_command.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

int LineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

double Number(const std::string& text) {
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  EXPECT_EQ(result.ec, std::errc()) << text;
  return value;
}

// Every record of a recording, by (camera name, frame).
std::map<std::pair<std::string, std::int64_t>, core::CameraFrame> ReadObservations(const fs::path& path) {
  io::ObservationRecordingReader reader(path);
  std::map<std::pair<std::string, std::int64_t>, core::CameraFrame> frames;
  core::CameraFrame frame;
  while (reader.Next(frame)) {
    frames[{reader.Header().cameras[static_cast<std::size_t>(frame.camera.value())].name, frame.frame}] = frame;
  }
  return frames;
}

class CliDetect : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new fs::path(MakeTempFolder("opticap-detect"));
    const CommandResult images = RunOpticap({"synth", "--frames", "3", "--out", (*folder_ / "capture").string()});
    ASSERT_EQ(images.exit_status, 0) << images.err;
    const CommandResult recording =
        RunOpticap({"synth", "--frames", "3", "--recording", "--out", (*folder_ / "recording").string()});
    ASSERT_EQ(recording.exit_status, 0) << recording.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*folder_);
    delete folder_;
  }
  static fs::path* folder_;
};

fs::path* CliDetect::folder_ = nullptr;

TEST_F(CliDetect, FolderAndRecordingGiveTheSameObservationsNearTheTruth) {
  const fs::path& folder = *folder_;
  const CommandResult from_images =
      RunOpticap({"detect", (folder / "capture").string(), "--out", (folder / "obs.ocob").string(), "--csv",
                  (folder / "obs.csv").string(), "--threads", "2"});
  ASSERT_EQ(from_images.exit_status, 0) << from_images.err;
  EXPECT_NE(from_images.out.find("cameras:        8"), std::string::npos) << from_images.out;
  EXPECT_NE(from_images.out.find("camera frames:  24"), std::string::npos) << from_images.out;
  const CommandResult from_recording = RunOpticap({"detect", (folder / "recording" / "frames.ocfr").string(),
                                                   "--out", (folder / "obs2.ocob").string(), "--threads", "1"});
  ASSERT_EQ(from_recording.exit_status, 0) << from_recording.err;

  const auto observed = ReadObservations(folder / "obs.ocob");
  const auto observed2 = ReadObservations(folder / "obs2.ocob");
  ASSERT_EQ(observed.size(), 24u);
  ASSERT_EQ(observed2.size(), observed.size());
  std::size_t centroids = 0;
  for (const auto& [key, frame] : observed) {
    SCOPED_TRACE(key.first + " frame " + std::to_string(key.second));
    const auto other = observed2.find(key);
    ASSERT_NE(other, observed2.end());
    EXPECT_EQ(frame.dropped, other->second.dropped);
    EXPECT_EQ(frame.timestamp_ns, -1);  // images carry no timestamp
    if (!other->second.dropped) {
      EXPECT_GE(other->second.timestamp_ns, 0);  // the recording's
    }
    ASSERT_EQ(frame.centroids.size(), other->second.centroids.size());
    for (std::size_t i = 0; i < frame.centroids.size(); ++i) {
      EXPECT_EQ(frame.centroids[i].position_px, other->second.centroids[i].position_px);
      EXPECT_EQ(frame.centroids[i].intensity, other->second.centroids[i].intensity);
      EXPECT_EQ(frame.centroids[i].diameter_px, other->second.centroids[i].diameter_px);
    }
    centroids += frame.centroids.size();
  }
  EXPECT_GT(centroids, 100u);

  // Dropped frames are the ones the capture lists.
  const CsvTable dropped = ReadCsv(folder / "capture" / "dropped_frames.csv");
  std::size_t dropped_records = 0;
  for (const auto& [key, frame] : observed) dropped_records += frame.dropped ? 1 : 0;
  EXPECT_EQ(dropped_records, dropped.rows.size());
  for (const std::vector<std::string>& row : dropped.rows) {
    const auto found = observed.find({row[0], static_cast<std::int64_t>(Number(row[1]))});
    ASSERT_NE(found, observed.end());
    EXPECT_TRUE(found->second.dropped);
  }

  // Isolated visible markers: no other drawn blob or ghost within 4 px of
  // their rims, and 4 px inside the image.
  const CsvTable blobs = ReadCsv(folder / "capture" / "truth_blobs.csv");
  const CsvTable ghosts = ReadCsv(folder / "capture" / "truth_ghosts.csv");
  const int camera_column = blobs.Column("camera"), frame_column = blobs.Column("frame");
  const int u_column = blobs.Column("centroid_u"), v_column = blobs.Column("centroid_v");
  const int diameter_column = blobs.Column("diameter_px"), state_column = blobs.Column("state");
  ASSERT_GE(std::min({camera_column, frame_column, u_column, v_column, diameter_column, state_column}), 0);
  struct Disc {
    Eigen::Vector2d centre;
    double radius;
  };
  std::map<std::pair<std::string, std::int64_t>, std::vector<Disc>> drawn;
  for (const std::vector<std::string>& row : blobs.rows) {
    const std::string& state = row[static_cast<std::size_t>(state_column)];
    if (row[static_cast<std::size_t>(u_column)].empty() || (state != "visible" && state != "occluded_by_marker")) {
      continue;
    }
    drawn[{row[static_cast<std::size_t>(camera_column)],
           static_cast<std::int64_t>(Number(row[static_cast<std::size_t>(frame_column)]))}]
        .push_back({{Number(row[static_cast<std::size_t>(u_column)]), Number(row[static_cast<std::size_t>(v_column)])},
                    Number(row[static_cast<std::size_t>(diameter_column)]) / 2.0});
  }
  for (const std::vector<std::string>& row : ghosts.rows) {
    drawn[{row[0], static_cast<std::int64_t>(Number(row[1]))}].push_back(
        {{Number(row[2]), Number(row[3])}, Number(row[4])});
  }
  std::map<std::string, core::ImageSize> sizes;
  const io::ObservationRecordingReader header_reader(folder / "obs.ocob");
  for (const io::ObservationRecordingCamera& camera : header_reader.Header().cameras) {
    sizes[camera.name] = camera.image_size;
  }
  std::size_t checked = 0;
  double worst_px = 0.0;
  for (const std::vector<std::string>& row : blobs.rows) {
    if (row[static_cast<std::size_t>(state_column)] != "visible") continue;
    const std::pair<std::string, std::int64_t> key{
        row[static_cast<std::size_t>(camera_column)],
        static_cast<std::int64_t>(Number(row[static_cast<std::size_t>(frame_column)]))};
    const Eigen::Vector2d truth(Number(row[static_cast<std::size_t>(u_column)]),
                                Number(row[static_cast<std::size_t>(v_column)]));
    const double radius = Number(row[static_cast<std::size_t>(diameter_column)]) / 2.0;
    bool isolated = true;
    for (const Disc& disc : drawn[key]) {
      const double distance = (disc.centre - truth).norm();
      if (distance > 1e-9 && distance < radius + disc.radius + 4.0) isolated = false;
    }
    const auto found = observed.find(key);
    ASSERT_NE(found, observed.end());
    const core::ImageSize size = sizes[key.first];
    if (truth.x() < radius + 4.0 || truth.y() < radius + 4.0 || truth.x() > size.width_px - 1 - radius - 4.0 ||
        truth.y() > size.height_px - 1 - radius - 4.0) {
      isolated = false;
    }
    if (!isolated) continue;
    double nearest = 1e9;
    for (const core::Centroid& centroid : found->second.centroids) {
      nearest = std::min(nearest, (centroid.position_px - truth).norm());
    }
    EXPECT_LT(nearest, 0.3) << key.first << " frame " << key.second << " at " << truth.transpose();
    worst_px = std::max(worst_px, nearest);
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  RecordProperty("isolated_markers", static_cast<int>(checked));
  std::printf("isolated markers checked: %zu, worst distance %.4f px\n", checked, worst_px);

  // The CSV: one row per centroid, one per dropped frame.
  const CsvTable csv = ReadCsv(folder / "obs.csv");
  EXPECT_EQ(csv.header, (std::vector<std::string>{"camera", "frame", "timestamp_ns", "u", "v", "diameter_px",
                                                  "intensity", "roundness", "merged"}));
  EXPECT_EQ(csv.rows.size(), centroids + dropped_records);

  // info reads it.
  const CommandResult info = RunOpticap({"info", (folder / "obs.ocob").string(), "--json"});
  EXPECT_EQ(info.exit_status, 0) << info.err;
  EXPECT_NE(info.out.find("\"format\": \"observation_recording\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"centroids\": " + std::to_string(centroids)), std::string::npos) << info.out;
}

TEST_F(CliDetect, BadInputsFailWithOneLineNamingTheFile) {
  const fs::path& folder = *folder_;
  const fs::path bad = folder / "bad";
  fs::create_directories(bad / "empty" / "images" / "cam00");
  fs::create_directories(bad / "broken" / "images" / "cam00");
  std::ofstream(bad / "broken" / "images" / "cam00" / "000000.png") << "not a PNG";
  std::ofstream(bad / "corrupt.ocfr") << "OPTCFRM1 and then garbage";
  const fs::path out = (bad / "out.ocob");
  struct Case {
    std::vector<std::string> args;
    std::string expected;  // in the error line
    int status;
  };
  const std::vector<Case> cases = {
      {{"detect", (bad / "missing").string(), "--out", out.string()}, (bad / "missing").string(), 1},
      {{"detect", (bad / "empty").string(), "--out", out.string()}, "images", 1},
      {{"detect", (bad / "broken").string(), "--out", out.string()}, "000000.png", 1},
      {{"detect", (bad / "corrupt.ocfr").string(), "--out", out.string()}, "corrupt.ocfr", 1},
      {{"detect", (folder / "capture").string(), "--out", (bad / "no" / "out.ocob").string()}, "out.ocob", 1},
      {{"detect", (folder / "capture").string()}, "--out", 2},
      {{"detect", "--out", out.string()}, "INPUT", 2},
      {{"detect", (folder / "capture").string(), "--out", out.string(), "--threshold", "2"}, "--threshold", 2},
      {{"detect", (folder / "capture").string(), "--out", out.string(), "--threads", "0"}, "--threads", 2},
      {{"detect", (folder / "capture").string(), "--out", out.string(), "--bogus"}, "--bogus", 2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args.size() > 1 ? c.args[1] : c.args[0]);
    const CommandResult result = RunOpticap(c.args);
    EXPECT_EQ(result.exit_status, c.status) << result.err;
    EXPECT_EQ(LineCount(result.err), 1) << result.err;
    EXPECT_NE(result.err.find(c.expected), std::string::npos) << result.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // info on a corrupt observation recording.
  std::ofstream(bad / "corrupt.ocob") << "OPTCOBS1 and then garbage";
  const CommandResult info = RunOpticap({"info", (bad / "corrupt.ocob").string()});
  EXPECT_EQ(info.exit_status, 1);
  EXPECT_EQ(LineCount(info.err), 1) << info.err;
  EXPECT_NE(info.err.find("corrupt.ocob: byte"), std::string::npos) << info.err;
}

}  // namespace
}  // namespace opticap::tests
