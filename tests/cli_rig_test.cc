// `opticap info` on rig files (.toml) and frame recordings (.ocfr): the
// summary of a generated rig and of a recording agree with what was
// written; bad files give exit status 1 and one line naming the file.

#include <algorithm>
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/io/frame_recording.h"
#include "opticap/io/rig_file.h"
#include "opticap/synthetic/rig_generator.h"
#include "run_command.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

class CliRigTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = MakeTempFolder("opticap-cli-rig"); }
  void TearDown() override { fs::remove_all(folder_); }

  // `opticap info path` fails with exit status 1 and exactly one line on
  // stderr, "opticap info: <path>: …", holding `expected`.
  void ExpectOneLineError(const fs::path& path, const std::string& expected) {
    const CommandResult result = RunOpticap({"info", path.string()});
    EXPECT_EQ(result.exit_status, 1) << result.err;
    EXPECT_TRUE(result.out.empty()) << result.out;
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_EQ(result.err.rfind("opticap info: " + path.string() + ": ", 0), 0u) << result.err;
    EXPECT_NE(result.err.find(expected), std::string::npos) << "expected '" << expected << "' in " << result.err;
  }

  fs::path folder_;
};

TEST_F(CliRigTest, InfoJsonDescribesEveryCamera) {
  synthetic::RigOptions options;
  options.max_time_offset_s = 3e-4;
  const core::Rig rig = synthetic::GenerateRig(options, 17);
  const fs::path path = folder_ / "rig.toml";
  io::WriteRigFile(rig, path);

  const CommandResult result = RunOpticap({"info", "--json", path.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  const nlohmann::json info = nlohmann::json::parse(result.out);
  EXPECT_EQ(info["format"], "rig");
  EXPECT_EQ(info["camera_count"], 8);
  EXPECT_EQ(info["frame_rate_hz"].get<double>(), 120.0);
  ASSERT_EQ(info["cameras"].size(), 8u);
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const core::Camera& camera = rig.cameras[i];
    const nlohmann::json& entry = info["cameras"][i];
    SCOPED_TRACE(camera.name);
    EXPECT_EQ(entry["name"], camera.name);
    EXPECT_EQ(entry["width_px"], 1280);
    EXPECT_EQ(entry["height_px"], 1024);
    EXPECT_EQ(entry["fx_px"].get<double>(), camera.intrinsics.fx_px);
    EXPECT_EQ(entry["cy_px"].get<double>(), camera.intrinsics.cy_px);
    EXPECT_EQ(entry["model"], "opencv5");
    ASSERT_EQ(entry["distortion"].size(), 5u);
    EXPECT_EQ(entry["distortion"][0].get<double>(), camera.distortion.k1);
    EXPECT_EQ(entry["time_offset_s"].get<double>(), camera.time_offset_s);
    const Eigen::Vector3d centre = camera.CentreInWorld();
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(entry["centre_in_world_m"][axis].get<double>(), centre[axis], 1e-12);
    }
    // The camera looks at the volume centre.
    const Eigen::Vector3d view(entry["view_direction_in_world"][0].get<double>(),
                               entry["view_direction_in_world"][1].get<double>(),
                               entry["view_direction_in_world"][2].get<double>());
    EXPECT_GT(view.dot((options.volume.Centre() - centre).normalized()), 1.0 - 1e-9);
  }
}

TEST_F(CliRigTest, InfoTextNamesEveryCamera) {
  synthetic::RigOptions options;
  options.camera_count = 4;
  const fs::path path = folder_ / "rig.toml";
  io::WriteRigFile(synthetic::GenerateRig(options, 3), path);
  const CommandResult result = RunOpticap({"info", path.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  for (const char* expected : {"cameras:          4", "frame rate:       120 Hz", "cam00 (camera 0)",
                               "cam03 (camera 3)", "fx fy cx cy:", "distortion:     opencv5 k1", "centre:",
                               "looks along:", "time offset:    0 s"}) {
    EXPECT_NE(result.out.find(expected), std::string::npos) << expected << " in\n" << result.out;
  }
}

TEST_F(CliRigTest, BadRigFilesGiveOneLineNamingTheFile) {
  const fs::path good = folder_ / "good.toml";
  synthetic::RigOptions options;
  options.camera_count = 2;
  io::WriteRigFile(synthetic::GenerateRig(options, 1), good);
  std::string text;
  {
    std::ifstream in(good);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto write = [&](const std::string& name, const std::string& content) {
    const fs::path path = folder_ / name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
  };
  std::string missing_key = text;
  missing_key.erase(missing_key.find("matrix = "), missing_key.find('\n', missing_key.find("matrix = ")) -
                                                       missing_key.find("matrix = ") + 1);
  std::string zero_focal = text;
  zero_focal.replace(zero_focal.find("matrix = [[") + 11, 1, "-");
  ExpectOneLineError(write("truncated.toml", text.substr(0, text.size() / 3)), "");
  ExpectOneLineError(write("syntax.toml", "[cam_0\n"), "TOML syntax error at line 1");
  ExpectOneLineError(write("garbage.toml", std::string("\x00\xff\xfe\x01\x02garbage", 12)), "TOML syntax error");
  ExpectOneLineError(write("empty.toml", ""), "no camera tables");
  ExpectOneLineError(write("zero_focal.toml", zero_focal), "[cam_0] matrix: focal lengths fx, fy must be positive");
  ExpectOneLineError(write("nan.toml", text.substr(0, text.find("translation = [")) + "translation = [nan, 0.0, 1.0]\n" +
                                           text.substr(text.find('\n', text.find("translation = [")) + 1)),
                     "[cam_0] translation[0]: is not finite");
  ExpectOneLineError(folder_ / "missing.toml", "no such file");
  fs::create_directory(folder_ / "folder.toml");
  ExpectOneLineError(folder_ / "folder.toml", "is a folder");
  ExpectOneLineError(write("missing_key.toml", missing_key), "[cam_0] matrix: missing");
}

TEST_F(CliRigTest, InfoOnAFrameRecording) {
  io::FrameRecordingHeader header;
  header.cameras.push_back({"cam00", {64, 48}, core::PixelFormat::kMono8, 120.0});
  header.cameras.push_back({"cam01", {32, 24}, core::PixelFormat::kMono16, 120.0});
  const fs::path path = folder_ / "take.ocfr";
  {
    io::FrameRecordingWriter writer(path, header);
    for (std::int64_t frame = 0; frame < 10; ++frame) {
      for (int camera = 0; camera < 2; ++camera) {
        io::FrameRecord record;
        record.camera_index = camera;
        record.frame_index = frame;
        record.dropped = camera == 1 && (frame == 3 || frame == 4);
        if (!record.dropped) {
          record.image = core::Image(header.cameras[static_cast<std::size_t>(camera)].image_size,
                                     header.cameras[static_cast<std::size_t>(camera)].pixel_format);
        }
        writer.Write(record);
      }
    }
    writer.Close();
  }
  const CommandResult result = RunOpticap({"info", "--json", path.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  const nlohmann::json info = nlohmann::json::parse(result.out);
  EXPECT_EQ(info["format"], "frame_recording");
  EXPECT_EQ(info["camera_count"], 2);
  EXPECT_EQ(info["records"], 20);
  EXPECT_EQ(info["dropped"], 2);
  EXPECT_EQ(info["cameras"][0]["frames"], 10);
  EXPECT_EQ(info["cameras"][1]["dropped"], 2);
  EXPECT_EQ(info["cameras"][1]["pixel_format"], "Mono16");
  EXPECT_EQ(info["cameras"][1]["last_frame"], 9);

  const CommandResult text = RunOpticap({"info", path.string()});
  ASSERT_EQ(text.exit_status, 0) << text.err;
  EXPECT_NE(text.out.find("frames:           20 (2 dropped)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("cam01            32 x 24 Mono16, 120 Hz, 10 frames (0 to 9), 2 dropped"),
            std::string::npos)
      << text.out;

  // Truncated and corrupted copies.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const fs::path bad = folder_ / "bad.ocfr";
  std::ofstream(bad, std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  ExpectOneLineError(bad, "cut short");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x04);
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << flipped;
  ExpectOneLineError(bad, "record ");
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << "not a recording";
  ExpectOneLineError(bad, "not an opticap frame recording");
}

}  // namespace
}  // namespace opticap::tests
