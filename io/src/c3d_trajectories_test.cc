#include "opticap/io/c3d_trajectories.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_writer.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;
using core::SampleState;

fs::path FreshFolder(const std::string& name) { return testing::FreshTestFolder("c3d_trajectories", name); }

// A file with the given labels (width 8), one frame per entry of `frames`.
C3dFile FileWithLabels(const std::vector<std::string>& labels, const std::string& units,
                       const std::vector<std::vector<C3dPointSample>>& frames) {
  C3dFile file;
  file.header.frame_rate_hz = 60.0f;
  file.header.first_frame = 5;
  file.header.scale_factor = -0.5f;
  file.groups.push_back(testing::MakeGroup(1, "POINT", "",
                                           {testing::TextColumns("LABELS", labels, 8),
                                            C3dParameter::Text("UNITS", units, ""),
                                            C3dParameter::Numeric("SCALE", C3dParameterType::kFloat, {-0.5}, {}, "")}));
  file.data.point_count = static_cast<int>(labels.size());
  file.data.frame_count = static_cast<int>(frames.size());
  for (const auto& frame : frames) {
    file.data.points.insert(file.data.points.end(), frame.begin(), frame.end());
  }
  return file;
}

C3dPointSample Valid(float x, float y, float z, float residual, std::uint8_t mask) {
  const float word4 = residual >= 0 ? static_cast<float>((mask << 8) | static_cast<int>(residual / 0.5f)) : 7.5f;
  return {.x = x, .y = y, .z = z, .word4 = word4, .residual = residual, .valid = true, .camera_mask = mask};
}

C3dPointSample Invalid() { return C3dPointSample{}; }

TEST(C3dUnits, KnownSpellings) {
  EXPECT_EQ(MetresPerC3dUnit("mm"), 1e-3);
  EXPECT_EQ(MetresPerC3dUnit("MM"), 1e-3);
  EXPECT_EQ(MetresPerC3dUnit(" mm "), 1e-3);
  EXPECT_EQ(MetresPerC3dUnit("millimeters"), 1e-3);
  EXPECT_EQ(MetresPerC3dUnit("millimetre"), 1e-3);
  EXPECT_EQ(MetresPerC3dUnit("cm"), 1e-2);
  EXPECT_EQ(MetresPerC3dUnit("Centimeters"), 1e-2);
  EXPECT_EQ(MetresPerC3dUnit("m"), 1.0);
  EXPECT_EQ(MetresPerC3dUnit("M"), 1.0);
  EXPECT_EQ(MetresPerC3dUnit("meters"), 1.0);
  EXPECT_EQ(MetresPerC3dUnit("metres"), 1.0);
  EXPECT_EQ(MetresPerC3dUnit("mete"), 1.0);  // "meters" cut to 4 characters (sample15_FP1)
  EXPECT_EQ(MetresPerC3dUnit("in"), 0.0254);
  EXPECT_EQ(MetresPerC3dUnit("inch"), 0.0254);
  EXPECT_EQ(MetresPerC3dUnit("inches"), 0.0254);
  EXPECT_EQ(MetresPerC3dUnit("ft"), 0.3048);
  EXPECT_EQ(CanonicalC3dUnit("mete"), "m");
  EXPECT_EQ(CanonicalC3dUnit("Millimeters"), "mm");
  EXPECT_EQ(CanonicalC3dUnit("INCHES"), "in");
}

TEST(C3dUnits, UnknownSpellingsAreErrors) {
  EXPECT_THROW(MetresPerC3dUnit(""), core::Error);
  EXPECT_THROW(MetresPerC3dUnit("furlong"), core::Error);
  EXPECT_THROW(MetresPerC3dUnit("me"), core::Error);   // too short to say meter or millimetre
  EXPECT_THROW(MetresPerC3dUnit("mmm"), core::Error);
  EXPECT_THROW(MetresPerC3dUnit("metresss"), core::Error);
}

TEST(UniqueC3dPointNames, BlankAndDuplicateLabels) {
  const std::vector<std::string> labels = {"A", "", "A", "point_2", "A_2", " "};
  const C3dFile file = FileWithLabels(labels, "mm", {});
  std::vector<C3dWarning> warnings;
  const std::vector<std::string> names = UniqueC3dPointNames(file, &warnings);
  // Point 2 would be "point_2", which point 4 is called; point 3 would be
  // "A_2", which point 5 is called.
  EXPECT_EQ(names, (std::vector<std::string>{"A", "point_2_2", "A_3", "point_2", "A_2", "point_6"}));
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_NE(warnings[0].message.find("point 2"), std::string::npos) << warnings[0].message;
  EXPECT_NE(warnings[1].message.find("\"A_3\""), std::string::npos) << warnings[1].message;
  EXPECT_NE(warnings[2].message.find("point 6"), std::string::npos) << warnings[2].message;
}

TEST(TrajectoriesFromC3d, UnitsStatesAndResiduals) {
  // cm; point 1 measured, point 2 residual 0, point 3 residual unknown,
  // point 4 invalid.
  const C3dFile file = FileWithLabels(
      {"P1", "P2", "P3", "P4"}, "cm",
      {{Valid(10, -20, 30, 1.5f, 0x45), Valid(1, 2, 3, 0.0f, 0), Valid(4, 5, 6, -1.0f, 0), Invalid()}});
  std::vector<C3dWarning> warnings;
  const core::MarkerTrajectories t = TrajectoriesFromC3d(file, {}, &warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(t.Names(), (std::vector<std::string>{"P1", "P2", "P3", "P4"}));
  EXPECT_EQ(t.FrameCount(), 1);
  EXPECT_EQ(t.RateHz(), 60.0);
  EXPECT_EQ(t.FirstFrame(), 5);
  const core::MarkerSample& p1 = t.At(0, 0);
  EXPECT_EQ(p1.state, SampleState::kMeasured);
  EXPECT_DOUBLE_EQ(p1.p_in_world.x(), 0.10);
  EXPECT_DOUBLE_EQ(p1.p_in_world.y(), -0.20);
  EXPECT_DOUBLE_EQ(p1.p_in_world.z(), 0.30);
  EXPECT_DOUBLE_EQ(p1.residual_m, 0.015);
  EXPECT_EQ(p1.camera_mask, 0x45u);
  // A zero residual in a file that does not follow opticap's convention:
  // measured (many writers store 0 for every sample).
  EXPECT_EQ(t.At(0, 1).state, SampleState::kMeasured);
  EXPECT_EQ(t.At(0, 1).residual_m, 0.0);
  EXPECT_EQ(t.At(0, 2).state, SampleState::kMeasured);
  EXPECT_EQ(t.At(0, 2).residual_m, 0.0);
  EXPECT_EQ(t.At(0, 3).state, SampleState::kMissing);
  EXPECT_EQ(t.MissingCount(), 1);

  C3dTrajectoriesOptions filled;
  filled.zero_residual = C3dZeroResidual::kFilled;
  EXPECT_EQ(TrajectoriesFromC3d(file, filled).At(0, 1).state, SampleState::kFilled);
  EXPECT_EQ(TrajectoriesFromC3d(file, filled).At(0, 0).state, SampleState::kMeasured);

  C3dFile opticap_file = file;
  opticap_file.groups.push_back(
      testing::MakeGroup(3, "MANUFACTURER", "", {C3dParameter::Text("SOFTWARE", "opticap 0.1 ", "")}));
  EXPECT_TRUE(FollowsOpticapResidualConvention(opticap_file));
  EXPECT_FALSE(FollowsOpticapResidualConvention(file));
  EXPECT_EQ(TrajectoriesFromC3d(opticap_file).At(0, 1).state, SampleState::kFilled);
  C3dTrajectoriesOptions measured;
  measured.zero_residual = C3dZeroResidual::kMeasured;
  EXPECT_EQ(TrajectoriesFromC3d(opticap_file, measured).At(0, 1).state, SampleState::kMeasured);
}

TEST(TrajectoriesFromC3d, UnknownUnitsAreAnError) {
  const C3dFile file = FileWithLabels({"P1"}, "parsec", {{Valid(1, 2, 3, 0, 0)}});
  EXPECT_THROW(TrajectoriesFromC3d(file), core::Error);
}

core::MarkerTrajectories MakeTake() {
  core::MarkerTrajectories take({"LASI", "RASI", "", "LASI"}, 6, 100.0, 10);
  for (int f = 0; f < 6; ++f) {
    for (int m = 0; m < 4; ++m) {
      core::MarkerSample& s = take.At(f, m);
      s.p_in_world = Eigen::Vector3d(0.1 * m + 0.001 * f, -1.25 + 0.01 * f, 0.9 + 0.0001 * m);
      s.state = SampleState::kMeasured;
      s.residual_m = 0.0002 * (m + 1);
      s.camera_mask = static_cast<std::uint32_t>(0x55 + f);
    }
  }
  take.At(1, 0).state = SampleState::kMissing;
  take.At(2, 1).state = SampleState::kFilled;
  take.At(2, 1).residual_m = 0.0;
  take.At(2, 1).camera_mask = 0;
  take.At(3, 2).residual_m = 0.0;           // measured with residual 0: stored as one step
  take.At(4, 3).camera_mask = 0x1FF;        // cameras beyond 7 do not fit C3D's mask
  return take;
}

TEST(C3dFromTrajectories, BuildsACompleteStandardFile) {
  const core::MarkerTrajectories take = MakeTake();
  const C3dFile file = C3dFromTrajectories(take, "mm");
  EXPECT_EQ(file.storage, C3dStorage::kFloat);
  EXPECT_EQ(file.data.frame_count, 6);
  EXPECT_EQ(file.data.point_count, 4);
  EXPECT_EQ(file.PointUnits(), "mm");
  EXPECT_EQ(file.PointRateHz(), 100.0);
  EXPECT_EQ(file.FirstFrame(), 10);
  EXPECT_EQ(file.PointLabels(), take.Names());
  ASSERT_NE(file.Find("POINT", "USED"), nullptr);
  EXPECT_EQ(file.Find("POINT", "USED")->Number(), 4);
  EXPECT_EQ(file.Find("POINT", "FRAMES")->Number(), 6);
  EXPECT_EQ(file.Find("ANALOG", "USED")->Number(), 0);
  EXPECT_EQ(file.Find("FORCE_PLATFORM", "USED")->Number(), 0);
  EXPECT_EQ(file.Find("MANUFACTURER", "SOFTWARE")->String(), "opticap");
  EXPECT_EQ(file.Find("TRIAL", "ACTUAL_START_FIELD")->numbers, (std::vector<double>{10, 0}));
  EXPECT_EQ(file.Find("TRIAL", "ACTUAL_END_FIELD")->numbers, (std::vector<double>{15, 0}));
  EXPECT_NE(file.Find("POINT", "DESCRIPTIONS"), nullptr);

  // Scale: the largest |coordinate| in mm over 32000.
  const float scale = static_cast<float>(1250.0 / 32000.0);  // y = -1.25 m at frame 0
  EXPECT_EQ(file.Find("POINT", "SCALE")->Number(), double(-scale));
  EXPECT_EQ(file.header.scale_factor, -scale);

  const C3dPointSample& measured = file.data.Point(0, 1);
  EXPECT_TRUE(measured.valid);
  EXPECT_EQ(measured.x, static_cast<float>(100.0));
  EXPECT_EQ(measured.y, static_cast<float>(-1250.0));
  const int byte = static_cast<int>(std::round(0.4 / scale));  // 0.0004 m in mm, in steps
  EXPECT_EQ(measured.word4, static_cast<float>((0x55 << 8) | byte));
  EXPECT_EQ(measured.camera_mask, 0x55);
  EXPECT_FLOAT_EQ(measured.residual, byte * scale);

  EXPECT_FALSE(file.data.Point(1, 0).valid);
  EXPECT_EQ(file.data.Point(1, 0).word4, -1.0f);
  EXPECT_EQ(file.data.Point(2, 1).word4, 0.0f);  // filled: residual 0, no cameras
  EXPECT_TRUE(file.data.Point(2, 1).valid);
  EXPECT_EQ(static_cast<int>(file.data.Point(3, 2).word4) & 0xFF, 1);  // never 0 when measured
  EXPECT_EQ(file.data.Point(4, 3).camera_mask, 0x7F);
}

TEST(C3dFromTrajectories, RoundTripsThroughAFile) {
  const core::MarkerTrajectories take = MakeTake();
  const C3dFile built = C3dFromTrajectories(take, "mm");
  const fs::path path = FreshFolder("round_trip") / "take.c3d";
  WriteC3d(built, path);
  const C3dFile file = ReadC3d(path);
  for (const C3dWarning& warning : file.warnings) {
    // The take has a blank and a repeated name; nothing else is odd.
    EXPECT_NE(warning.message.find("label"), std::string::npos) << warning.message;
  }

  // What C3dFromTrajectories holds is what the written file gives back.
  ASSERT_EQ(file.data.points.size(), built.data.points.size());
  for (std::size_t i = 0; i < built.data.points.size(); ++i) {
    const C3dPointSample& a = built.data.points[i];
    const C3dPointSample& b = file.data.points[i];
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.x), std::bit_cast<std::uint32_t>(b.x)) << i;
    EXPECT_TRUE(testing::EqualSamples(a, b)) << i;
  }

  std::vector<C3dWarning> warnings;
  const core::MarkerTrajectories back = TrajectoriesFromC3d(file, {}, &warnings);
  EXPECT_EQ(back.Names(), (std::vector<std::string>{"LASI", "RASI", "point_3", "LASI_2"}));
  EXPECT_EQ(warnings.size(), 2u);
  EXPECT_EQ(back.FrameCount(), take.FrameCount());
  EXPECT_EQ(back.RateHz(), take.RateHz());
  EXPECT_EQ(back.FirstFrame(), 10);
  const double step_m = 1e-3 * (1250.0 / 32000.0);
  for (int f = 0; f < take.FrameCount(); ++f) {
    for (int m = 0; m < take.MarkerCount(); ++m) {
      const core::MarkerSample& a = take.At(f, m);
      const core::MarkerSample& b = back.At(f, m);
      SCOPED_TRACE(::testing::Message() << "frame " << f << " marker " << m);
      ASSERT_EQ(a.state, b.state);
      if (a.state == SampleState::kMissing) continue;
      // float32 in mm: at most half a float step of the largest value, 1.25 m.
      EXPECT_NEAR((a.p_in_world - b.p_in_world).cwiseAbs().maxCoeff(), 0.0, 1.01 * 1.25 / (1 << 24));
      EXPECT_EQ(b.camera_mask, a.camera_mask & 0x7Fu);
      if (a.state == SampleState::kFilled) {
        EXPECT_EQ(b.residual_m, 0.0);
      } else if (a.residual_m == 0.0) {
        EXPECT_NEAR(b.residual_m, step_m, 1e-12);  // one step, still measured
      } else {
        EXPECT_NEAR(b.residual_m, a.residual_m, step_m / 2 + 1e-12);
      }
    }
  }
}

TEST(C3dFromTrajectories, MoreThan255MarkersAndOtherUnits) {
  std::vector<std::string> names;
  for (int m = 0; m < 300; ++m) names.push_back("MK" + std::to_string(m));
  core::MarkerTrajectories take(names, 2, 50.0);
  for (int m = 0; m < 300; ++m) {
    take.At(0, m).p_in_world = Eigen::Vector3d(0.01 * m, 0, 1);
    take.At(0, m).state = SampleState::kMeasured;
  }
  const C3dFile built = C3dFromTrajectories(take, "m");
  ASSERT_NE(built.Find("POINT", "LABELS2"), nullptr);
  EXPECT_EQ(built.Find("POINT", "LABELS")->dimensions[1], 255);
  EXPECT_EQ(built.Find("POINT", "LABELS2")->dimensions[1], 45);
  EXPECT_EQ(built.PointUnits(), "m");
  const fs::path path = FreshFolder("many") / "many.c3d";
  WriteC3d(built, path);
  const C3dFile file = ReadC3d(path);
  EXPECT_EQ(file.PointLabels(), names);
  const core::MarkerTrajectories back = TrajectoriesFromC3d(file);
  EXPECT_EQ(back.Names(), names);
  EXPECT_NEAR(back.At(0, 299).p_in_world.x(), 2.99, 1e-6);
  EXPECT_EQ(back.At(1, 299).state, SampleState::kMissing);
  EXPECT_THROW(C3dFromTrajectories(take, "furlong"), core::Error);
}

// Real files: positions in metres are the reference summary's values times
// the unit.
fs::path RealDataFolder() { return testing::RealC3dFolder(); }

TEST(TrajectoriesFromC3dRealData, MatchTheReferenceSummaries) {
  const std::vector<std::pair<std::string, double>> files = {
      {"85_02.c3d", 1e-3},                       // CMU, mm, residual 0 everywhere
      {"sample00_NexGen_test1.c3d", 1.0},        // m
      {"sample15_FP1.c3d", 1.0},                 // "mete"
      {"sample00_MotionAnalysis_Walk1.c3d", 1e-3},  // duplicate labels
      {"sample01_Eb015pi.c3d", 1e-3},            // integer, residuals and camera masks
  };
  if (!fs::is_directory(RealDataFolder())) {
    GTEST_SKIP() << "no real C3D files in " << RealDataFolder() << " (OPTICAP_SHARED_DATA_DIR)";
  }
  for (const auto& [name, metres_per_unit] : files) {
    SCOPED_TRACE(name);
    const fs::path path = RealDataFolder() / name;
    std::ifstream json_stream(path.string() + ".json");
    ASSERT_TRUE(json_stream) << "missing reference summary";
    const nlohmann::json reference = nlohmann::json::parse(json_stream);
    std::vector<C3dWarning> warnings;
    const C3dFile file = ReadC3d(path);
    const core::MarkerTrajectories t = TrajectoriesFromC3d(file, {}, &warnings);
    EXPECT_EQ(t.FrameCount(), reference["frames"]["count"].get<int>());
    EXPECT_EQ(t.MarkerCount(), reference["points"]["count"].get<int>());
    EXPECT_EQ(t.MissingCount(), reference["missing_samples"].get<std::int64_t>());
    std::vector<std::string> sorted = t.Names();
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "names not unique";
    const bool has_duplicates = std::any_of(reference["quirks"].begin(), reference["quirks"].end(),
                                            [](const nlohmann::json& q) {
                                              return q.get<std::string>().find("duplicate labels") != std::string::npos;
                                            });
    EXPECT_EQ(!warnings.empty(), has_duplicates);
    for (const auto& sample_frame : reference["sample_frames"]) {
      const int index = sample_frame["index"].get<int>();
      for (int p = 0; p < t.MarkerCount(); ++p) {
        const std::size_t pi = static_cast<std::size_t>(p);
        const core::MarkerSample& s = t.At(index, p);
        const bool valid = sample_frame["valid"][pi].get<bool>();
        ASSERT_EQ(s.Present(), valid) << index << "/" << p;
        if (!valid) continue;
        EXPECT_EQ(s.state, SampleState::kMeasured);
        for (int k = 0; k < 3; ++k) {
          const double expected =
              static_cast<double>(sample_frame["xyz"][pi][static_cast<std::size_t>(k)].get<float>()) * metres_per_unit;
          EXPECT_DOUBLE_EQ(s.p_in_world[k], expected) << index << "/" << p << " axis " << k;
        }
        if (sample_frame["residual"][pi].is_number()) {
          EXPECT_NEAR(s.residual_m, sample_frame["residual"][pi].get<double>() * metres_per_unit, 1e-9);
          EXPECT_EQ(s.camera_mask, sample_frame["camera_mask"][pi].get<std::uint32_t>());
        }
      }
    }
  }
}

}  // namespace
}  // namespace opticap::io
