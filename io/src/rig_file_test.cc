#include "opticap/io/rig_file.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

// Uniform doubles in [low, high) with all 53 bits random, from the
// standard's fixed mt19937_64 sequence (no std:: distribution).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  double operator()(double low, double high) {
    return low + (high - low) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53);
  }

 private:
  std::mt19937_64 engine_;
};

// A rig like the synthetic generator makes, built by hand: every value has
// all its digits, so a lossy number format would show.
core::Rig HandMadeRig() {
  Draw draw(2024);
  core::Rig rig;
  rig.frame_rate_hz = 119.88;
  for (int i = 0; i < 12; ++i) {
    core::Camera camera;
    camera.id = core::CameraId(i);
    camera.name = "cam" + std::string(i < 10 ? "0" : "") + std::to_string(i);
    camera.image_size = {1280, 1024};
    camera.intrinsics = {draw(700, 760), draw(700, 760), draw(628, 652), draw(500, 524), 0.0};
    camera.distortion.k1 = draw(-0.12, -0.02);
    camera.distortion.k2 = draw(0.0, 0.04);
    camera.distortion.p1 = draw(-1e-3, 1e-3);
    camera.distortion.p2 = draw(-1e-3, 1e-3);
    camera.distortion.k3 = draw(-0.005, 0.005);
    const Eigen::Vector3d axis = Eigen::Vector3d(draw(-1, 1), draw(-1, 1), draw(-1, 1)).normalized();
    camera.cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(draw(0.0, 3.1), axis));
    camera.cam_from_world.translation = {draw(-6, 6), draw(-6, 6), draw(-6, 6)};
    camera.time_offset_s = draw(-5e-4, 5e-4);
    rig.cameras.push_back(camera);
  }
  // What a calibration measured, on some cameras only.
  for (int i : {0, 4, 7}) {
    core::CameraCalibrationQuality quality;
    quality.image_rms_px = draw(0.05, 0.3);
    quality.world_rms_mm = draw(0.1, 0.5);
    quality.observations = 10000 + i;
    quality.coverage = draw(0.5, 1.0);
    quality.position_sigma_mm = {draw(0.01, 0.2), draw(0.01, 0.2), draw(0.01, 0.2)};
    quality.orientation_sigma_deg = {draw(1e-4, 1e-2), draw(1e-4, 1e-2), draw(1e-4, 1e-2)};
    rig.cameras[static_cast<std::size_t>(i)].calibration = quality;
  }
  // The corners of what a file must carry: the rational model, skew, odd
  // names, the identity, tiny and half-turn rotations, extreme magnitudes.
  core::Camera& rational = rig.cameras[1];
  rational.distortion.k4 = 0.3;
  rational.distortion.k5 = -1.0 / 3.0;
  rational.distortion.k6 = 1e-300;
  rig.cameras[2].intrinsics.skew = 0.1;
  rig.cameras[2].image_size = {2048, 1536};
  rig.cameras[3].name = "left \"wall\" \\ 1\tüñ";
  rig.cameras[4].cam_from_world.rotation = Eigen::Quaterniond::Identity();
  rig.cameras[5].cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitY()));
  rig.cameras[6].cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  rig.cameras[7].cam_from_world.translation = {-0.0, 1e-17, 1e17};
  rig.cameras[8].time_offset_s = 0.0;
  rig.cameras[9].distortion = core::Distortion();
  return rig;
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Every field of two rigs the same bits; the failure names the first field that differs.
::testing::AssertionResult IdenticalRigs(const core::Rig& a, const core::Rig& b) {
  if (!SameBits(a.frame_rate_hz, b.frame_rate_hz)) return ::testing::AssertionFailure() << "frame rate";
  if (a.cameras.size() != b.cameras.size()) return ::testing::AssertionFailure() << "camera count";
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const core::Camera& x = a.cameras[i];
    const core::Camera& y = b.cameras[i];
    auto failure = [&](const char* field) { return ::testing::AssertionFailure() << "camera " << i << " " << field; };
    if (x.id != y.id) return failure("id");
    if (x.name != y.name) return failure("name");
    if (x.image_size != y.image_size) return failure("size");
    const double kx[] = {x.intrinsics.fx_px, x.intrinsics.fy_px, x.intrinsics.cx_px, x.intrinsics.cy_px,
                         x.intrinsics.skew};
    const double ky[] = {y.intrinsics.fx_px, y.intrinsics.fy_px, y.intrinsics.cx_px, y.intrinsics.cy_px,
                         y.intrinsics.skew};
    for (int j = 0; j < 5; ++j) {
      if (!SameBits(kx[j], ky[j])) return failure("intrinsics");
    }
    for (int j = 0; j < 8; ++j) {
      if (!SameBits(x.distortion.Coefficients()[j], y.distortion.Coefficients()[j])) return failure("distortion");
    }
    for (int j = 0; j < 4; ++j) {
      if (!SameBits(x.cam_from_world.rotation.coeffs()[j], y.cam_from_world.rotation.coeffs()[j])) {
        return failure("rotation");
      }
    }
    for (int j = 0; j < 3; ++j) {
      if (!SameBits(x.cam_from_world.translation[j], y.cam_from_world.translation[j])) return failure("translation");
    }
    if (!SameBits(x.time_offset_s, y.time_offset_s)) return failure("time offset");
    if (x.calibration.has_value() != y.calibration.has_value()) return failure("calibration quality present");
    if (x.calibration) {
      const core::CameraCalibrationQuality& a = *x.calibration;
      const core::CameraCalibrationQuality& b = *y.calibration;
      if (!SameBits(a.image_rms_px, b.image_rms_px) || !SameBits(a.world_rms_mm, b.world_rms_mm) ||
          a.observations != b.observations || !SameBits(a.coverage, b.coverage)) {
        return failure("calibration quality");
      }
      for (int j = 0; j < 3; ++j) {
        if (!SameBits(a.position_sigma_mm[j], b.position_sigma_mm[j]) ||
            !SameBits(a.orientation_sigma_deg[j], b.orientation_sigma_deg[j])) {
          return failure("calibration sigma");
        }
      }
    }
  }
  return ::testing::AssertionSuccess();
}

class RigFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::FreshTestFolder("rig_file", ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Writes `text` to a file and expects ReadRigFile to throw a FileError
  // naming that file whose message holds `expected`.
  void ExpectRejected(const std::string& text, const std::string& expected) {
    const fs::path path = folder_ / "bad.toml";
    testing::WriteFileText(path, text);
    try {
      ReadRigFile(path);
      ADD_FAILURE() << "read without error; expected '" << expected << "' for:\n" << text;
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
      EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos) << error.what();
      EXPECT_NE(error.problem().find(expected), std::string::npos) << "expected '" << expected << "' in: "
                                                                     << error.problem();
      EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << error.what();
    }
  }

  fs::path folder_;
};

// One valid camera table, the starting point of the bad inputs below.
const char* const kGoodCamera = R"([cam_0]
name = "A"
size = [1280, 1024]
matrix = [[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]]
distortions = [-0.1, 0.01, 0.0, 0.0, 0.0]
rotation = [0.1, 0.2, 0.3]
translation = [0.5, -0.5, 4.0]
)";

// kGoodCamera with the line starting with `key =` replaced by `line` (or
// removed when `line` is empty).
std::string GoodCameraWith(const std::string& key, const std::string& line) {
  std::string text = kGoodCamera;
  const std::size_t start = text.find("\n" + key + " =");
  EXPECT_NE(start, std::string::npos) << key;
  const std::size_t end = text.find('\n', start + 1);
  text.replace(start + 1, end - start, line.empty() ? "" : line + "\n");
  return text;
}

TEST_F(RigFileTest, RoundTripIsBitExact) {
  const core::Rig rig = HandMadeRig();
  const fs::path path = folder_ / "rig.toml";
  WriteRigFile(rig, path);
  const core::Rig read = ReadRigFile(path);
  EXPECT_TRUE(IdenticalRigs(rig, read));
  // Writing what was read gives the same bytes.
  EXPECT_EQ(FormatRigToml(read), testing::FileText(path));
  EXPECT_EQ(read.cameras[1].distortion.CoefficientCount(), 8);
  EXPECT_EQ(read.cameras[3].name, rig.cameras[3].name);
  // Nothing but the file is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(folder_), fs::directory_iterator()), 1);
}

TEST_F(RigFileTest, WrittenLayoutIsTheAniposeOne) {
  const core::Rig rig = HandMadeRig();
  const std::string text = FormatRigToml(rig);
  for (const char* expected :
       {"\n[cam_0]\n", "\n[cam_11]\n", "\nname = \"cam00\"\n", "\nsize = [1280, 1024]\n", "\nmatrix = [[",
        "\ndistortions = [", "\nrotation = [", "\ntranslation = [", "\nfisheye = false\n", "\nmodel = \"opencv5\"\n",
        "\nmodel = \"opencv8\"\n", "\n[metadata]\nformat = \"opticap-rig\"\nversion = 1\nframe_rate_hz = 119.88\n",
        "units = \"m\"\n"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << expected;
  }
  // The Rodrigues vector is the rotation's: camera 6 turns by π about x.
  EXPECT_NE(text.find("[cam_6]"), std::string::npos);
  const core::Rig read = ParseRigToml(text, "memory.toml");
  EXPECT_TRUE(IdenticalRigs(rig, read));
}

TEST_F(RigFileTest, ReadsAFileAsAniposeWritesIt) {
  // As anipose's CameraGroup.dump writes it (python toml: trailing commas,
  // no opticap fields), cameras named by letters, translations in metres.
  const std::string text = R"([cam_0]
name = "A"
size = [ 1280, 1024,]
matrix = [ [ 1012.5, 0.0, 641.25,], [ 0.0, 1013.75, 509.5,], [ 0.0, 0.0, 1.0,],]
distortions = [ -0.085, 0.031, 0.00021, -0.00043, 0.0,]
rotation = [ 1.2, -0.3, 0.05,]
translation = [ 0.35, 1.1, 4.25,]

[cam_1]
name = "B"
size = [ 1280, 1024,]
matrix = [ [ 998.0, 0.0, 636.0,], [ 0.0, 999.0, 515.0,], [ 0.0, 0.0, 1.0,],]
distortions = [ -0.09, 0.02, 0.0, 0.0, 0.001,]
rotation = [ -1.1, 0.4, 0.0,]
translation = [ -0.2, 0.9, 4.5,]

[metadata]
adjusted = false
error = 0.42
)";
  const fs::path path = folder_ / "calibration.toml";
  testing::WriteFileText(path, text);
  const core::Rig rig = ReadRigFile(path);
  ASSERT_EQ(rig.cameras.size(), 2u);
  EXPECT_EQ(rig.frame_rate_hz, 0.0);
  const core::Camera& a = rig.cameras[0];
  EXPECT_EQ(a.id, core::CameraId(0));
  EXPECT_EQ(a.name, "A");
  EXPECT_EQ(a.image_size, (core::ImageSize{1280, 1024}));
  EXPECT_EQ(a.intrinsics.fx_px, 1012.5);
  EXPECT_EQ(a.intrinsics.fy_px, 1013.75);
  EXPECT_EQ(a.intrinsics.cx_px, 641.25);
  EXPECT_EQ(a.intrinsics.cy_px, 509.5);
  EXPECT_EQ(a.distortion.k1, -0.085);
  EXPECT_EQ(a.distortion.p2, -0.00043);
  EXPECT_EQ(a.distortion.CoefficientCount(), 5);
  EXPECT_EQ(a.cam_from_world.translation, Eigen::Vector3d(0.35, 1.1, 4.25));
  EXPECT_EQ(a.time_offset_s, 0.0);
  const Eigen::AngleAxisd expected(Eigen::Vector3d(1.2, -0.3, 0.05).norm(), Eigen::Vector3d(1.2, -0.3, 0.05).normalized());
  EXPECT_LT((a.cam_from_world.RotationMatrix() - expected.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(rig.cameras[1].name, "B");
  EXPECT_EQ(rig.cameras[1].distortion.k3, 0.001);
}

TEST_F(RigFileTest, ReadsPose2SimStyleFilesInNumericTableOrder) {
  // Pose2Sim writes sizes as floats, four distortion coefficients and
  // fisheye = false; tables come out of order and past cam_9.
  std::string text;
  for (const int index : {10, 2, 0, 1}) {
    text += "[cam_" + std::to_string(index) + "]\nname = \"cam_" + std::to_string(index) + "\"\n" +
            "size = [ 1920.0, 1080.0]\nmatrix = [ [ 1500.0, 0.0, 960.0], [ 0.0, 1500.0, 540.0], [ 0.0, 0.0, 1.0]]\n"
            "distortions = [ -0.04, 0.02, 0.0001, 8e-5]\nrotation = [ 0.0, 0.0, 0.0]\n"
            "translation = [ 0.0, 0.0, " + std::to_string(index + 1) + ".0]\nfisheye = false\n\n";
  }
  text += "[metadata]\nadjusted = false\nerror = 0.0\n";
  const core::Rig rig = ParseRigToml(text, "Calib.toml");
  ASSERT_EQ(rig.cameras.size(), 4u);
  EXPECT_EQ(rig.cameras[0].name, "cam_0");
  EXPECT_EQ(rig.cameras[1].name, "cam_1");
  EXPECT_EQ(rig.cameras[2].name, "cam_2");
  EXPECT_EQ(rig.cameras[3].name, "cam_10");
  EXPECT_EQ(rig.cameras[3].id, core::CameraId(3));
  EXPECT_EQ(rig.cameras[0].image_size, (core::ImageSize{1920, 1080}));
  EXPECT_EQ(rig.cameras[0].distortion.p2, 8e-5);
  EXPECT_EQ(rig.cameras[0].distortion.k3, 0.0);
  EXPECT_EQ(rig.cameras[0].cam_from_world.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
}

TEST_F(RigFileTest, UnknownKeysAndTablesAreIgnored) {
  const std::string text = std::string(kGoodCamera) +
                           "residual_px = 0.21\ncovariance = [[1.0, 0.0], [0.0, 1.0]]\n\n"
                           "[cam_0.quality]\nmatrix_like = 1\n\n[notes]\ntext = \"calibrated on Monday\"\n";
  const core::Rig rig = ParseRigToml(text, "extra.toml");
  ASSERT_EQ(rig.cameras.size(), 1u);
  EXPECT_EQ(rig.cameras[0].name, "A");
}

TEST_F(RigFileTest, BadCalibrationQualityNamesItsKey) {
  const std::string quality = "\n[cam_0.calibration]\nimage_rms_px = 0.1\nworld_rms_mm = 0.2\nobservations = 100\n"
                              "coverage = 0.8\nposition_sigma_mm = [0.1, 0.1, 0.1]\n"
                              "orientation_sigma_deg = [0.001, 0.001, 0.001]\n";
  const fs::path path = folder_ / "good.toml";
  testing::WriteFileText(path, kGoodCamera + quality);
  const core::Rig rig = ReadRigFile(path);
  ASSERT_TRUE(rig.cameras[0].calibration.has_value());
  EXPECT_EQ(rig.cameras[0].calibration->observations, 100);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string text = quality;
    text.replace(text.find(from), from.size(), to);
    return kGoodCamera + text;
  };
  ExpectRejected(with("coverage = 0.8", "coverage = 1.5"), "[cam_0.calibration] coverage: must be at most 1");
  ExpectRejected(with("image_rms_px = 0.1", "image_rms_px = -0.1"), "[cam_0.calibration] image_rms_px: must not be");
  ExpectRejected(with("observations = 100", ""), "[cam_0.calibration] observations: missing");
  ExpectRejected(with("position_sigma_mm = [0.1, 0.1, 0.1]", "position_sigma_mm = [0.1, 0.1]"),
                 "[cam_0.calibration] position_sigma_mm: expected 3 values");
  ExpectRejected(with("coverage = 0.8", "coverage = 0.8\ncoverag = 1"), "[cam_0.calibration] coverag");
  ExpectRejected(std::string(kGoodCamera) + "calibration = 3\n", "[cam_0] calibration: expected a table");
}

TEST_F(RigFileTest, EveryBadInputIsAFileErrorNamingTheTableAndKey) {
  ExpectRejected(GoodCameraWith("name", ""), "[cam_0] name: missing");
  ExpectRejected(GoodCameraWith("matrix", ""), "[cam_0] matrix: missing");
  ExpectRejected(GoodCameraWith("size", ""), "[cam_0] size: missing");
  ExpectRejected(GoodCameraWith("distortions", ""), "[cam_0] distortions: missing");
  ExpectRejected(GoodCameraWith("rotation", ""), "[cam_0] rotation: missing");
  ExpectRejected(GoodCameraWith("translation", ""), "[cam_0] translation: missing");
  ExpectRejected(GoodCameraWith("name", "name = 7"), "[cam_0] name: expected a string, found an integer");
  ExpectRejected(GoodCameraWith("name", "name = \"\""), "[cam_0] name: is empty");
  ExpectRejected(GoodCameraWith("size", "size = \"1280x1024\""), "[cam_0] size: expected an array, found a string");
  ExpectRejected(GoodCameraWith("size", "size = [1280]"), "[cam_0] size: expected 2 values, found 1");
  ExpectRejected(GoodCameraWith("size", "size = [1280, -1024]"), "[cam_0] size: width and height must be in");
  ExpectRejected(GoodCameraWith("size", "size = [0, 1024]"), "[cam_0] size: width and height must be in");
  ExpectRejected(GoodCameraWith("size", "size = [1280.5, 1024]"), "[cam_0] size[0]: expected a whole number");
  ExpectRejected(GoodCameraWith("size", "size = [1280, true]"), "[cam_0] size[1]: expected a number, found a boolean");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0]]"),
                 "[cam_0] matrix: expected 3 values, found 2");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[1000.0, 0.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]]"),
                 "[cam_0] matrix[0]: expected 3 values, found 2");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[0.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]]"),
                 "[cam_0] matrix: focal lengths fx, fy must be positive");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[1000.0, 0.0, 640.0], [0.0, -5.0, 512.0], [0.0, 0.0, 1.0]]"),
                 "[cam_0] matrix: focal lengths fx, fy must be positive");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[1000.0, 0.0, nan], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]]"),
                 "[cam_0] matrix[0][2]: is not finite");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[inf, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]]"),
                 "[cam_0] matrix[0][0]: is not finite");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[1000.0, 0.0, 640.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 2.0]]"),
                 "[cam_0] matrix: expected [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]");
  ExpectRejected(GoodCameraWith("matrix", "matrix = [[1000.0, 0.0, 640.0], [0.0, 1000.0, \"512\"], [0.0, 0.0, 1.0]]"),
                 "[cam_0] matrix[1][2]: expected a number, found a string");
  ExpectRejected(GoodCameraWith("distortions", "distortions = [-0.1, 0.01, 0.0]"),
                 "[cam_0] distortions: expected 4, 5 or 8 values, found 3");
  ExpectRejected(GoodCameraWith("distortions", "distortions = [-0.1, 0.01, 0.0, 0.0, -inf]"),
                 "[cam_0] distortions[4]: is not finite");
  ExpectRejected(std::string(kGoodCamera) + "model = \"opencv8\"\n", "[cam_0] distortions: model opencv8 has 8");
  ExpectRejected(std::string(kGoodCamera) + "model = \"kannala\"\n", "[cam_0] model: unknown camera model 'kannala'");
  ExpectRejected(GoodCameraWith("rotation", "rotation = [0.1, 0.2]"), "[cam_0] rotation: expected 3 values, found 2");
  ExpectRejected(GoodCameraWith("rotation", "rotation = [0.1, nan, 0.3]"), "[cam_0] rotation[1]: is not finite");
  ExpectRejected(GoodCameraWith("rotation", "rotation = [1e300, 1e300, 1e300]"),
                 "[cam_0] rotation: is not a usable Rodrigues vector");
  ExpectRejected(GoodCameraWith("translation", "translation = [0.5, -0.5, inf]"),
                 "[cam_0] translation[2]: is not finite");
  ExpectRejected(GoodCameraWith("translation", "translation = [[0.5], -0.5, 1.0]"),
                 "[cam_0] translation[0]: expected a number, found an array");
  ExpectRejected(std::string(kGoodCamera) + "fisheye = true\n", "[cam_0] fisheye: fisheye lenses are not supported");
  ExpectRejected(std::string(kGoodCamera) + "fisheye = 0\n", "[cam_0] fisheye: expected true or false");
  ExpectRejected(std::string(kGoodCamera) + "time_offset_s = nan\n", "[cam_0] time_offset_s: is not finite");
  ExpectRejected(std::string(kGoodCamera) + "quaternion_wxyz = [1.0, 0.0, 0.0, 0.0]\n",
                 "[cam_0] quaternion_wxyz: disagrees with rotation");
  ExpectRejected(std::string(kGoodCamera) + "quaternion_wxyz = [2.0, 0.0, 0.0, 0.0]\n",
                 "[cam_0] quaternion_wxyz: is not a unit quaternion");
  // Two cameras of one name.
  std::string twice = kGoodCamera;
  std::string second = kGoodCamera;
  second.replace(second.find("[cam_0]"), 7, "[cam_1]");
  ExpectRejected(twice + "\n" + second, "[cam_1] name: 'A' is the name of an earlier camera too");
  // Metadata.
  ExpectRejected(std::string(kGoodCamera) + "\n[metadata]\nformat = \"opticap-rig\"\nversion = 2\n",
                 "[metadata] version: 2 is newer than this reader");
  ExpectRejected(std::string(kGoodCamera) + "\n[metadata]\nformat = \"opticap-rig\"\n", "[metadata] version: missing");
  ExpectRejected(std::string(kGoodCamera) + "\n[metadata]\nformat = \"other\"\nversion = 1\n",
                 "[metadata] format: 'other' is not opticap-rig");
  ExpectRejected(std::string(kGoodCamera) + "\n[metadata]\nunits = \"mm\"\n", "[metadata] units: 'mm' is not supported");
  ExpectRejected(std::string(kGoodCamera) + "\n[metadata]\nframe_rate_hz = -120.0\n",
                 "[metadata] frame_rate_hz: must not be negative");
  ExpectRejected("metadata = 3\n" + std::string(kGoodCamera), "metadata: expected a table, found an integer");
  // No cameras, TOML syntax errors, a truncated file, binary garbage.
  ExpectRejected("", "no camera tables");
  ExpectRejected("[metadata]\nformat = \"opticap-rig\"\nversion = 1\n", "no camera tables");
  ExpectRejected(std::string(kGoodCamera) + "name = \"B\"\n", "TOML syntax error at line 8");
  ExpectRejected("[cam_0\nname = 1\n", "TOML syntax error at line 1");
  const std::string whole = FormatRigToml(HandMadeRig());
  ExpectRejected(whole.substr(0, whole.size() / 2), "");
  ExpectRejected(whole.substr(0, whole.find("rotation = [", whole.find("[cam_4]")) + 20), "TOML syntax error");
  ExpectRejected(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xfe", 18), "TOML syntax error");
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) % 256));
  ExpectRejected(garbage, "TOML syntax error");
}

TEST_F(RigFileTest, MissingFilesAndFoldersAreFileErrors) {
  for (const fs::path& path : {folder_ / "missing.toml", folder_}) {
    try {
      ReadRigFile(path);
      ADD_FAILURE() << path;
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
    }
  }
  EXPECT_THROW(WriteRigFile(HandMadeRig(), folder_ / "no" / "such" / "folder.toml"), core::FileError);
  core::Rig invalid = HandMadeRig();
  invalid.cameras[3].intrinsics.fx_px = 0.0;
  EXPECT_THROW(WriteRigFile(invalid, folder_ / "invalid.toml"), core::FileError);
  EXPECT_FALSE(fs::exists(folder_ / "invalid.toml"));
  EXPECT_THROW(FormatRigToml(invalid), core::Error);
  EXPECT_THROW(FormatRigToml(core::Rig()), core::Error);
}

TEST_F(RigFileTest, WriteReplacesAnExistingFile) {
  const fs::path path = folder_ / "rig.toml";
  testing::WriteFileText(path, "old content");
  core::Rig rig = HandMadeRig();
  rig.cameras.resize(2);
  WriteRigFile(rig, path);
  EXPECT_TRUE(IdenticalRigs(rig, ReadRigFile(path)));
}

TEST_F(RigFileTest, OpenCvYamlReadsBackWithFileStorage) {
  const core::Rig rig = HandMadeRig();
  const fs::path path = folder_ / "rig.yml";
  WriteRigOpenCvYaml(rig, path);
  cv::FileStorage storage(path.string(), cv::FileStorage::READ);
  ASSERT_TRUE(storage.isOpened());
  EXPECT_EQ(static_cast<std::string>(storage["format"]), "opticap-rig");
  EXPECT_EQ(static_cast<int>(storage["version"]), 1);
  EXPECT_EQ(static_cast<double>(storage["frame_rate_hz"]), rig.frame_rate_hz);
  EXPECT_EQ(static_cast<int>(storage["camera_count"]), 12);
  const cv::FileNode cameras = storage["cameras"];
  ASSERT_EQ(cameras.size(), rig.cameras.size());
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const core::Camera& camera = rig.cameras[i];
    const cv::FileNode node = cameras[static_cast<int>(i)];
    SCOPED_TRACE(camera.name);
    EXPECT_EQ(static_cast<std::string>(node["name"]), camera.name);
    EXPECT_EQ(static_cast<int>(node["image_width"]), camera.image_size.width_px);
    EXPECT_EQ(static_cast<int>(node["image_height"]), camera.image_size.height_px);
    cv::Mat k, d, rvec, tvec, r;
    node["camera_matrix"] >> k;
    node["distortion_coefficients"] >> d;
    node["rvec"] >> rvec;
    node["tvec"] >> tvec;
    node["rotation_matrix"] >> r;
    ASSERT_EQ(k.rows, 3);
    ASSERT_EQ(k.cols, 3);
    const Eigen::Matrix3d expected_k = camera.intrinsics.Matrix();
    const Eigen::Matrix3d expected_r = camera.cam_from_world.RotationMatrix();
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) {
        EXPECT_EQ(k.at<double>(row, col), expected_k(row, col));
        EXPECT_EQ(r.at<double>(row, col), expected_r(row, col));
      }
      EXPECT_EQ(tvec.at<double>(row), camera.cam_from_world.translation[row]);
    }
    ASSERT_EQ(static_cast<int>(d.total()), camera.distortion.CoefficientCount());
    for (int j = 0; j < static_cast<int>(d.total()); ++j) {
      EXPECT_EQ(d.at<double>(j), camera.distortion.Coefficients()[static_cast<std::size_t>(j)]);
    }
    EXPECT_EQ(static_cast<double>(node["time_offset_s"]), camera.time_offset_s);
    ASSERT_EQ(rvec.total(), 3u);
  }
}

}  // namespace
}  // namespace opticap::io
