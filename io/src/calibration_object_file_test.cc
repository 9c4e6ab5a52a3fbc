#include "opticap/io/calibration_object_file.h"

#include <string>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

using testing::FileText;
using testing::FreshTestFolder;
using testing::WriteFileText;

core::CalibrationWand Wand() {
  core::CalibrationWand wand{{"wand1", "wand2", "wand3"}, {0.0, 0.12, 0.5}};
  wand.ratio_tolerance = 0.1;
  return wand;
}

core::CalibrationLFrame LFrame() {
  return {{"lframe_origin", "lframe_x", "lframe_y"}, {{0, 0, 0.007}, {0.4, 0, 0.007}, {0, 0.3, 0.007}}};
}

std::string ErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const core::FileError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(CalibrationObjectFileTest, WandAndLFrameRoundTripExactly) {
  const std::filesystem::path folder = FreshTestFolder("CalibrationObjectFileTest", "RoundTrip");
  WriteWandFile(Wand(), folder / "wand.toml");
  const core::CalibrationWand wand = ReadWandFile(folder / "wand.toml");
  EXPECT_EQ(wand.marker_names, Wand().marker_names);
  EXPECT_EQ(wand.positions_m, Wand().positions_m);
  EXPECT_EQ(wand.ratio_tolerance, 0.1);
  EXPECT_EQ(wand.collinearity_tolerance_px, Wand().collinearity_tolerance_px);

  WriteLFrameFile(LFrame(), folder / "lframe.toml");
  const core::CalibrationLFrame lframe = ReadLFrameFile(folder / "lframe.toml");
  EXPECT_EQ(lframe.marker_names, LFrame().marker_names);
  ASSERT_EQ(lframe.p_in_lframe.size(), 3u);
  for (std::size_t m = 0; m < 3; ++m) EXPECT_EQ(lframe.p_in_lframe[m], LFrame().p_in_lframe[m]);
}

TEST(CalibrationObjectFileTest, ReadsAHandTypedWandWithDefaultTolerances) {
  const std::filesystem::path folder = FreshTestFolder("CalibrationObjectFileTest", "HandTyped");
  WriteFileText(folder / "wand.toml",
                "[[markers]]\nname = \"a\"\nposition_m = 0\n[[markers]]\nname = \"b\"\nposition_m = 0.25\n"
                "[[markers]]\nname = \"c\"\nposition_m = 0.75\n[metadata]\nformat = \"opticap-wand\"\nversion = 1\n");
  const core::CalibrationWand wand = ReadWandFile(folder / "wand.toml");
  EXPECT_EQ(wand.positions_m, (std::vector<double>{0.0, 0.25, 0.75}));
  EXPECT_EQ(wand.ratio_tolerance, core::CalibrationWand{}.ratio_tolerance);
}

TEST(CalibrationObjectFileTest, BadFilesNameTheKey) {
  const std::filesystem::path folder = FreshTestFolder("CalibrationObjectFileTest", "BadFiles");
  const std::filesystem::path path = folder / "wand.toml";
  WriteWandFile(Wand(), path);
  const std::string good = FileText(path);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    WriteFileText(path, text);
    return ErrorOf([&] { ReadWandFile(path); });
  };
  EXPECT_NE(with("position_m = 0.12", "position_mm = 0.12").find("markers[1].position_mm: "), std::string::npos);
  EXPECT_NE(with("position_m = 0.12", "position_m = 0.7").find("strictly increasing"), std::string::npos);
  EXPECT_NE(with("position_m = 0.12", "position_m = \"x\"").find("markers[1].position_m"), std::string::npos);
  EXPECT_NE(with("opticap-wand", "opticap-lframe").find("metadata.format"), std::string::npos);
  EXPECT_NE(with("ratio_tolerance", "ratio_tolerence").find("ratio_tolerence"), std::string::npos);
  EXPECT_NE(with("[[markers]]", "[markers]").find("wand.toml"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadWandFile(folder / "absent.toml"); }).find("absent.toml"), std::string::npos);

  WriteFileText(folder / "lframe.toml",
                "[[markers]]\nname = \"o\"\nposition_m = [0, 0]\n[metadata]\nformat = \"opticap-lframe\"\nversion = 1\n");
  EXPECT_NE(ErrorOf([&] { ReadLFrameFile(folder / "lframe.toml"); }).find("markers[0].position_m"), std::string::npos);
  WriteFileText(folder / "lframe.toml",
                "[[markers]]\nname = \"o\"\nposition_m = [0, 0, 0]\n[[markers]]\nname = \"x\"\nposition_m = [1, 0, 0]\n"
                "[[markers]]\nname = \"y\"\nposition_m = [2, 0, 0]\n[metadata]\nformat = \"opticap-lframe\"\nversion = 1\n");
  EXPECT_NE(ErrorOf([&] { ReadLFrameFile(folder / "lframe.toml"); }).find("one line"), std::string::npos);
}

TEST(CalibrationObjectFileTest, RefusesToWriteABadObject) {
  const std::filesystem::path folder = FreshTestFolder("CalibrationObjectFileTest", "RefusesToWrite");
  core::CalibrationWand wand = Wand();
  wand.positions_m[1] = 0.6;
  EXPECT_THROW(WriteWandFile(wand, folder / "wand.toml"), core::FileError);
  EXPECT_FALSE(std::filesystem::exists(folder / "wand.toml"));
}

}  // namespace
}  // namespace opticap::io
