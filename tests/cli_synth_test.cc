// `opticap synth`: a C3D replay reproduces the take's markers exactly in
// truth.c3d; the files it writes agree with one another; bad scenes and
// inputs give a one-line error and a non-zero exit status.

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "opticap/io/c3d_reader.h"
#include "opticap/io/rig_file.h"
#include "run_command.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

int LineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

void ExpectReplayIsExact(const fs::path& take, int frames) {
  SCOPED_TRACE(take.string());
  const fs::path out = MakeTempFolder("opticap-synth-replay");
  const CommandResult result = RunOpticap(
      {"synth", "--replay", take.string(), "--frames", std::to_string(frames), "--no-images", "--out", out.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  const io::C3dFile original = io::ReadC3d(take);
  const io::C3dFile truth = io::ReadC3d(out / "truth.c3d");
  ASSERT_EQ(truth.data.frame_count, frames);
  ASSERT_EQ(truth.data.point_count, original.data.point_count);
  EXPECT_EQ(truth.PointLabels(), original.PointLabels());
  EXPECT_EQ(truth.PointRateHz(), original.PointRateHz());
  std::int64_t compared = 0;
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < original.data.point_count; ++p) {
      const io::C3dPointSample& a = original.data.Point(f, p);
      const io::C3dPointSample& b = truth.data.Point(f, p);
      ASSERT_EQ(a.valid, b.valid) << "frame " << f << " point " << p;
      if (!a.valid) continue;
      // Bit for bit: the very floats of the file.
      EXPECT_EQ(a.x, b.x);
      EXPECT_EQ(a.y, b.y);
      EXPECT_EQ(a.z, b.z);
      ++compared;
    }
  }
  EXPECT_GT(compared, 0);
  // The cameras run at the take's rate.
  EXPECT_EQ(io::ReadRigFile(out / "rig.toml").frame_rate_hz, original.PointRateHz());
  fs::remove_all(out);
}

TEST(CliSynth, ReplayOfRealTakesReproducesTheirMarkersExactly) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  ExpectReplayIsExact(SharedDataDir() / "c3d" / "85_02.c3d", 60);
  ExpectReplayIsExact(SharedDataDir() / "c3d" / "HDM_bd_05-01_01_120.c3d", 60);
}

TEST(CliSynth, WritesTheTruthFilesItPromises) {
  const fs::path out = MakeTempFolder("opticap-synth-walk");
  const CommandResult result = RunOpticap({"synth", "--frames", "2", "--out", out.string(), "--threads", "2"});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_NE(result.out.find("cameras:        8"), std::string::npos) << result.out;
  for (const char* file : {"rig.toml", "scene.toml", "truth.c3d", "truth.bvh", "truth_joints.csv", "truth_2d.csv",
                           "truth_blobs.csv", "images/cam00/000000.png", "images/cam07/000001.png"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const CommandResult info = RunOpticap({"info", (out / "rig.toml").string()});
  EXPECT_EQ(info.exit_status, 0) << info.err;
  EXPECT_NE(info.out.find("cam07"), std::string::npos) << info.out;
  fs::remove_all(out);
}

TEST(CliSynth, BadScenesAndInputsFailWithOneLine) {
  const fs::path out = MakeTempFolder("opticap-synth-bad");
  struct Case {
    std::vector<std::string> args;
    std::string expected;  // in the error line
    int status;
  };
  {
    std::ofstream(out / "bad_scene.toml") << "[scene]\nbase = \"walk\"\n[rig]\ncamera_count = \"eight\"\n";
    std::ofstream(out / "unknown_key.toml") << "[scene]\nbase = \"walk\"\n[imaging]\nnoize = true\n";
    std::ofstream(out / "zero_focal.toml") << "[rig]\nhorizontal_fov_deg = 0\n";
    std::ofstream(out / "not_a.c3d") << "this is not a C3D file";
    std::ofstream(out / "mismatch.bvh")
        << "HIERARCHY\nROOT Pelvis\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
           "Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 10 0\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n";
    std::ofstream(out / "bvh_scene.toml") << "[motion]\nsource = \"bvh\"\nfile = \"mismatch.bvh\"\n";
  }
  const std::vector<Case> cases = {
      {{"synth", "--scene", "walkk", "--out", (out / "o").string()}, "unknown scene 'walkk'", 1},
      {{"synth", "--scene", (out / "bad_scene.toml").string(), "--out", (out / "o").string()}, "camera_count", 1},
      {{"synth", "--scene", (out / "unknown_key.toml").string(), "--out", (out / "o").string()}, "noize", 1},
      {{"synth", "--scene", (out / "zero_focal.toml").string(), "--out", (out / "o").string()}, "fov", 1},
      {{"synth", "--scene", (out / "bvh_scene.toml").string(), "--out", (out / "o").string()}, "mismatch.bvh", 1},
      {{"synth", "--replay", (out / "not_a.c3d").string(), "--out", (out / "o").string()}, "not_a.c3d", 1},
      {{"synth", "--replay", (out / "missing.c3d").string(), "--out", (out / "o").string()}, "missing.c3d", 1},
      {{"synth", "--scene", (out / "missing.toml").string(), "--out", (out / "o").string()}, "missing.toml", 1},
      {{"synth", "--frames", "0", "--out", (out / "o").string()}, "--frames", 2},
      {{"synth", "--seed", "x", "--out", (out / "o").string()}, "--seed", 2},
      {{"synth"}, "--out", 2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args.size() > 2 ? c.args[2] : c.args[0]);
    const CommandResult result = RunOpticap(c.args);
    EXPECT_EQ(result.exit_status, c.status) << result.err;
    EXPECT_EQ(LineCount(result.err), 1) << result.err;
    EXPECT_NE(result.err.find(c.expected), std::string::npos) << result.err;
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace opticap::tests
