// ReadC3dFromBytes on hand-built files: every processor type and storage,
// parameter section forms, layouts beyond the simple case, the known
// defects of real files, and hostile input.

#include "opticap/io/c3d_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "c3d_test_file_builder.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

using testing::C3dTestFileBuilder;
using testing::MakePointFile;
using testing::MakePointFileWithoutScale;
using testing::MakeSmallFile;
using ::testing::HasSubstr;

C3dFile Read(const std::vector<std::uint8_t>& bytes, const C3dReadOptions& options = {}) {
  return ReadC3dFromBytes(bytes, "test.c3d", options);
}

bool HasWarning(const C3dFile& file, const std::string& text) {
  for (const C3dWarning& warning : file.warnings) {
    if (warning.message.find(text) != std::string::npos) return true;
  }
  return false;
}

std::string AllWarnings(const C3dFile& file) {
  std::string text;
  for (const C3dWarning& warning : file.warnings) text += warning.message + "\n";
  return text;
}

// The FileError message of reading `bytes`, or "" when it reads.
std::string ReadError(const std::vector<std::uint8_t>& bytes) {
  try {
    Read(bytes);
  } catch (const core::FileError& error) {
    return error.what();
  }
  return "";
}

void ExpectOneLineFileError(const std::vector<std::uint8_t>& bytes, const std::string& needle) {
  const std::string message = ReadError(bytes);
  ASSERT_FALSE(message.empty()) << "expected a FileError mentioning '" << needle << "'";
  EXPECT_THAT(message, ::testing::StartsWith("test.c3d: "));
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_THAT(message, HasSubstr(needle));
}

// Byte offset of 1-based header word n.
std::size_t Word(int n) { return static_cast<std::size_t>(2 * (n - 1)); }

void PutInt16(std::vector<std::uint8_t>& bytes, std::size_t at, C3dProcessor p, std::int16_t v) {
  const std::vector<std::uint8_t> encoded = testing::EncodeInt16(p, v);
  bytes[at] = encoded[0];
  bytes[at + 1] = encoded[1];
}

struct Variant {
  C3dProcessor processor;
  C3dStorage storage;
};

std::string VariantName(const ::testing::TestParamInfo<Variant>& info) {
  const char* processor = info.param.processor == C3dProcessor::kIntel ? "Intel"
                          : info.param.processor == C3dProcessor::kDec ? "Dec"
                                                                       : "SgiMips";
  return std::string(processor) + (info.param.storage == C3dStorage::kFloat ? "Float" : "Integer");
}

class C3dReaderVariants : public ::testing::TestWithParam<Variant> {};

TEST_P(C3dReaderVariants, DecodesEverySample) {
  const Variant v = GetParam();
  const int points = 3;
  const int frames = 4;
  const C3dFile file = Read(MakeSmallFile(v.processor, v.storage, points, frames).Build());
  EXPECT_EQ(file.processor, v.processor);
  EXPECT_EQ(file.storage, v.storage);
  EXPECT_EQ(file.header.point_count, points);
  EXPECT_EQ(file.header.last_frame, frames);
  EXPECT_EQ(file.header.data_start_block, 8);
  EXPECT_EQ(file.header.analog_samples_per_frame, 2);
  EXPECT_FLOAT_EQ(file.header.frame_rate_hz, 50.0f);
  EXPECT_EQ(file.PointRateHz(), 50.0);
  EXPECT_EQ(file.AnalogRateHz(), 100.0);
  EXPECT_EQ(file.PointUnits(), "mm");
  EXPECT_EQ(file.FirstFrame(), 1);
  EXPECT_THAT(file.PointLabels(), ::testing::ElementsAre("P0", "P1", "P2"));
  EXPECT_THAT(file.AnalogLabels(), ::testing::ElementsAre("FZ", "EMG"));
  ASSERT_EQ(file.data.frame_count, frames);
  ASSERT_EQ(file.data.point_count, points);
  ASSERT_EQ(file.data.analog_channel_count, 2);
  ASSERT_EQ(file.data.analog_samples_per_frame, 2);
  ASSERT_EQ(file.data.points.size(), static_cast<std::size_t>(frames * points));
  ASSERT_EQ(file.data.analog.size(), static_cast<std::size_t>(frames * 2 * 2));
  EXPECT_TRUE(file.warnings.empty()) << AllWarnings(file);

  const bool is_float = v.storage == C3dStorage::kFloat;
  const double scale = testing::kSmallFileIntegerScale;
  for (int f = 0; f < frames; ++f) {
    for (int p = 0; p < points; ++p) {
      const C3dPointSample& s = file.data.Point(f, p);
      for (int axis = 0; axis < 3; ++axis) {
        const double stored = testing::SmallFileCoordinate(f, p, axis);
        const double expected = is_float ? stored : (stored - 0.5) * scale;
        const float actual = axis == 0 ? s.x : axis == 1 ? s.y : s.z;
        EXPECT_EQ(actual, static_cast<float>(expected)) << "frame " << f << " point " << p;
      }
      const int word4 = testing::SmallFileWord4(f, p);
      EXPECT_EQ(s.word4, static_cast<float>(word4));
      EXPECT_EQ(s.valid, word4 >= 0);
      if (word4 >= 0) {
        EXPECT_FLOAT_EQ(s.residual, static_cast<float>((word4 & 0xFF) * scale));
        EXPECT_EQ(s.camera_mask, (word4 >> 8) & 0x7F);
      } else {
        EXPECT_EQ(s.residual, -1.0f);
        EXPECT_EQ(s.camera_mask, 0);
      }
    }
    // value = (raw - offset) * scale * gen_scale; offsets 10, -4; scales
    // 0.5, 2; gen_scale 0.25.
    const double offsets[] = {10, -4};
    const double scales[] = {0.5, 2.0};
    for (int sample = 0; sample < 2; ++sample) {
      for (int c = 0; c < 2; ++c) {
        const double raw = testing::SmallFileAnalogRaw(f, sample, c);
        const float expected = static_cast<float>((raw - offsets[c]) * scales[c] * 0.25);
        EXPECT_EQ(file.data.analog[static_cast<std::size_t>((f * 2 + sample) * 2 + c)], expected);
      }
    }
  }
}

TEST_P(C3dReaderVariants, ParameterNumbersFollowTheProcessor) {
  const Variant v = GetParam();
  C3dTestFileBuilder b = MakeSmallFile(v.processor, v.storage);
  b.AddGroup({3, "EXTRA", "numbers", false});
  b.AddFloat(3, "FLOATS", {1.5, -2.25, 1e-3, 12345.678});
  b.AddInt16(3, "INTS", {-32768, -1, 0, 32767});
  b.AddParameter({3, "BYTES", 1, {3}, {0, 127, 255}, {}, false, "bytes"});
  const C3dFile file = Read(b.Build());
  const C3dParameter* floats = file.Find("extra", "floats");
  ASSERT_NE(floats, nullptr);
  EXPECT_THAT(floats->numbers,
              ::testing::ElementsAre(1.5, -2.25, static_cast<double>(1e-3f),
                                     static_cast<double>(12345.678f)));
  EXPECT_THAT(file.Find("EXTRA", "INTS")->numbers, ::testing::ElementsAre(-32768, -1, 0, 32767));
  const C3dParameter* bytes = file.Find("EXTRA", "BYTES");
  EXPECT_EQ(bytes->type, C3dParameterType::kByte);
  EXPECT_THAT(bytes->numbers, ::testing::ElementsAre(0, 127, 255));
  EXPECT_EQ(bytes->description, "bytes");
}

INSTANTIATE_TEST_SUITE_P(
    AllProcessorsAndStorages, C3dReaderVariants,
    ::testing::Values(Variant{C3dProcessor::kIntel, C3dStorage::kFloat},
                      Variant{C3dProcessor::kIntel, C3dStorage::kInteger},
                      Variant{C3dProcessor::kDec, C3dStorage::kFloat},
                      Variant{C3dProcessor::kDec, C3dStorage::kInteger},
                      Variant{C3dProcessor::kSgiMips, C3dStorage::kFloat},
                      Variant{C3dProcessor::kSgiMips, C3dStorage::kInteger}),
    VariantName);

TEST(C3dReader, DecFloatParametersAndHeaderFieldsAreVax) {
  // The rate 50.0 and scale -0.25 as VAX bytes, found by hand in the
  // header: VAX 50.0 is 48 43 00 00, -0.25 is 80 BF 00 00.
  const std::vector<std::uint8_t> bytes =
      MakeSmallFile(C3dProcessor::kDec, C3dStorage::kFloat).Build();
  EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin() + 20, bytes.begin() + 24),
            (std::vector<std::uint8_t>{0x48, 0x43, 0x00, 0x00}));
  EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin() + 12, bytes.begin() + 16),
            (std::vector<std::uint8_t>{0x80, 0xBF, 0x00, 0x00}));
  const C3dFile file = Read(bytes);
  EXPECT_EQ(file.header.frame_rate_hz, 50.0f);
  EXPECT_EQ(file.header.scale_factor, -0.25f);
}

TEST(C3dReader, LockedParametersGroupsAndMultiDimensionalArrays) {
  C3dTestFileBuilder b = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat);
  b.AddGroup({5, "FORCE_PLATFORM", "plates", true});
  std::vector<double> corners;
  for (int i = 0; i < 24; ++i) corners.push_back(i * 0.5);
  b.AddParameter({5, "CORNERS", 4, {3, 4, 2}, corners, {}, true, "corner locations"});
  b.AddParameter({5, "TYPE_GROUPS", -1, {3, 2, 2}, {}, std::string("ab cd\0ef gh ", 12), false, {}});
  b.AddParameter({5, "SCALAR", 2, {}, {7}, {}, false, {}});
  b.AddParameter({5, "EMPTY", 2, {0}, {}, {}, false, {}});
  b.AddParameter({5, "NOLABELS", -1, {4, 0}, {}, {}, false, {}});
  const C3dFile file = Read(b.Build());

  const C3dGroup* group = file.FindGroup("force_platform");
  ASSERT_NE(group, nullptr);
  EXPECT_EQ(group->id, 5);
  EXPECT_TRUE(group->locked);
  EXPECT_EQ(group->description, "plates");
  EXPECT_FALSE(file.FindGroup("POINT")->locked);
  const C3dParameter* c = group->Find("CORNERS");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->locked);
  EXPECT_EQ(c->description, "corner locations");
  EXPECT_THAT(c->dimensions, ::testing::ElementsAre(3, 4, 2));
  EXPECT_EQ(c->ElementCount(), 24u);
  EXPECT_EQ(c->numbers, corners);
  EXPECT_FALSE(group->Find("TYPE_GROUPS")->locked);
  EXPECT_THAT(group->Find("TYPE_GROUPS")->Strings(), ::testing::ElementsAre("ab", "cd", "ef", "gh"));
  EXPECT_EQ(group->Find("TYPE_GROUPS")->chars, std::string("ab cd\0ef gh ", 12));
  EXPECT_TRUE(group->Find("SCALAR")->dimensions.empty());
  EXPECT_EQ(group->Find("SCALAR")->Number(), 7.0);
  EXPECT_EQ(group->Find("SCALAR")->ElementCount(), 1u);
  EXPECT_TRUE(group->Find("EMPTY")->numbers.empty());
  EXPECT_EQ(group->Find("EMPTY")->Number(), std::nullopt);
  EXPECT_TRUE(group->Find("NOLABELS")->Strings().empty());
  // Group order and parameter order are file order.
  ASSERT_EQ(file.groups.size(), 3u);
  EXPECT_EQ(file.groups[2].name, "FORCE_PLATFORM");
  EXPECT_EQ(group->parameters.front().name, "CORNERS");
  EXPECT_EQ(group->parameters.back().name, "NOLABELS");
}

TEST(C3dReader, ManyPointsUseLabels2AndDescriptions2) {
  const int points = 300;
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, points, 2, -1.0f, 100.0, points);
  std::vector<std::string> first;
  std::vector<std::string> second;
  std::vector<std::string> descriptions;
  std::vector<std::string> descriptions2;
  for (int p = 0; p < points; ++p) {
    (p < 255 ? first : second).push_back(testing::Numbered("M", p));
    (p < 255 ? descriptions : descriptions2).push_back(testing::Numbered("marker ", p));
  }
  b.AddStrings(1, "LABELS", first, 5);
  b.AddStrings(1, "DESCRIPTIONS", descriptions, 12);
  b.AddStrings(1, "LABELS2", second, 5);
  b.AddStrings(1, "DESCRIPTIONS2", descriptions2, 12);
  b.AddGroup({2, "ANALOG", "", false});
  for (int f = 0; f < 2; ++f) {
    for (int p = 0; p < points; ++p) {
      b.DataFloat(static_cast<float>(p));
      b.DataFloat(static_cast<float>(f));
      b.DataFloat(1.0f);
      b.DataFloat(0.0f);
    }
  }
  const C3dFile file = Read(b.Build());
  const std::vector<std::string> labels = file.PointLabels();
  ASSERT_EQ(labels.size(), static_cast<std::size_t>(points));
  const std::vector<std::string> desc = file.PointDescriptions();
  ASSERT_EQ(desc.size(), static_cast<std::size_t>(points));
  for (int p = 0; p < points; ++p) {
    EXPECT_EQ(labels[static_cast<std::size_t>(p)], testing::Numbered("M", p));
    EXPECT_EQ(desc[static_cast<std::size_t>(p)], testing::Numbered("marker ", p));
  }
  EXPECT_EQ(file.data.Point(1, 299).x, 299.0f);
  EXPECT_EQ(file.data.Point(1, 299).y, 1.0f);
}

TEST(C3dReader, AnalogLabels2) {
  // A one-entry ANALOG:LABELS continued by LABELS2, cut to the 3 channels.
  C3dTestFileBuilder c = MakePointFile(C3dProcessor::kIntel, 0, 1, -1.0f, 10.0);
  c.AddAnalogGroup(3, 1, 3);
  c.AddStrings(2, "LABELS", {"A"}, 2);
  c.AddStrings(2, "LABELS2", {"B", "C", "D"}, 2);
  c.DataFloat(1.0f);
  c.DataFloat(2.0f);
  c.DataFloat(3.0f);
  const C3dFile file = Read(c.Build());
  EXPECT_THAT(file.AnalogLabels(), ::testing::ElementsAre("A", "B", "C"));
  EXPECT_THAT(file.data.analog, ::testing::ElementsAre(1.0f, 2.0f, 3.0f));
  // No ANALOG:OFFSET, SCALE, GEN_SCALE: taken as 0, 1, 1, with a warning.
  EXPECT_TRUE(HasWarning(file, "ANALOG:OFFSET is missing")) << AllWarnings(file);
}

// A float file with one point, `frames` frames, and the given header frame
// range.
C3dTestFileBuilder MakeLongFile(int frames, int header_last_frame) {
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, 1, header_last_frame, -1.0f, 1000.0, 1);
  b.first_frame = 1;
  for (int f = 0; f < frames; ++f) {
    b.DataFloat(static_cast<float>(f));
    b.DataFloat(0.0f);
    b.DataFloat(0.0f);
    b.DataFloat(0.0f);
  }
  return b;
}

TEST(C3dReader, FrameCountBeyond65535FromTrialFields) {
  const int frames = 70000;
  C3dTestFileBuilder b = MakeLongFile(frames, 65535);
  b.AddGroup({3, "TRIAL", "", false});
  // 32-bit frame numbers as two int16 words, low word first: 70000 = 4464 + 65536.
  b.AddInt16(3, "ACTUAL_START_FIELD", {1, 0});
  b.AddInt16(3, "ACTUAL_END_FIELD", {4464, 1});
  const C3dFile file = Read(b.Build());
  ASSERT_EQ(file.data.frame_count, frames);
  EXPECT_EQ(file.FirstFrame(), 1);
  EXPECT_EQ(file.data.Point(frames - 1, 0).x, static_cast<float>(frames - 1));
  EXPECT_EQ(file.data.Point(65535, 0).x, 65535.0f);
}

TEST(C3dReader, FrameCountFromWrappedHeaderAndFloatPointFrames) {
  // Header last frame wrapped to 16 bits (70000 - 65536), POINT:FRAMES as a
  // float, no TRIAL group.
  const int frames = 70000;
  C3dTestFileBuilder b = MakeLongFile(frames, frames - 65536);
  b.AddFloat(1, "FRAMES", {70000.0});
  const C3dFile file = Read(b.Build());
  EXPECT_EQ(file.data.frame_count, frames);
}

TEST(C3dReader, TrialStartFieldGivesTheFirstFrame) {
  C3dTestFileBuilder b = MakeLongFile(3, 3);
  b.AddGroup({3, "TRIAL", "", false});
  b.AddInt16(3, "ACTUAL_START_FIELD", {-31072, 1});  // 34464 + 65536 = 100000
  b.AddInt16(3, "ACTUAL_END_FIELD", {-31070, 1});
  const C3dFile file = Read(b.Build());
  EXPECT_EQ(file.FirstFrame(), 100000);
  EXPECT_EQ(file.data.frame_count, 3);
}

TEST(C3dReader, ResidualAndCameraMaskOfFloatFiles) {
  const std::vector<float> word4 = {0.0f, 5.0f + 256.0f * 3.0f, 65535.0f, 12.5f, 1.7e38f, -1.0f,
                                    -0.5f, 0.0f, 32767.0f};
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, static_cast<int>(word4.size()), 1, -0.5f, 60.0);
  for (std::size_t p = 0; p < word4.size(); ++p) {
    const float xyz = p == 7 ? 0.0f : 1.0f;  // point 7 sits at the origin
    b.DataFloat(xyz);
    b.DataFloat(xyz);
    b.DataFloat(p == 8 ? std::nanf("") : xyz);  // point 8: not finite
    b.DataFloat(word4[p]);
  }
  const std::vector<std::uint8_t> bytes = b.Build();
  const C3dFile strict = Read(bytes);
  auto at = [&](const C3dFile& f, int p) { return f.data.Point(0, p); };
  EXPECT_TRUE(at(strict, 0).valid);
  EXPECT_EQ(at(strict, 0).residual, 0.0f);
  EXPECT_TRUE(at(strict, 1).valid);
  EXPECT_EQ(at(strict, 1).residual, 2.5f);
  EXPECT_EQ(at(strict, 1).camera_mask, 3);
  // 65535.0: valid by the C3D rule; residual 255 * 0.5, mask 0x7F.
  EXPECT_TRUE(at(strict, 2).valid);
  EXPECT_EQ(at(strict, 2).residual, 127.5f);
  EXPECT_EQ(at(strict, 2).camera_mask, 0x7F);
  // Not an integer, or out of range: valid, residual unknown.
  EXPECT_TRUE(at(strict, 3).valid);
  EXPECT_EQ(at(strict, 3).residual, -1.0f);
  EXPECT_TRUE(at(strict, 4).valid);
  EXPECT_EQ(at(strict, 4).residual, -1.0f);
  EXPECT_FALSE(at(strict, 5).valid);
  EXPECT_FALSE(at(strict, 6).valid);
  EXPECT_TRUE(at(strict, 7).valid);
  EXPECT_FALSE(at(strict, 8).valid);
  EXPECT_EQ(at(strict, 5).x, 1.0f);  // stored values kept for invalid samples
  EXPECT_TRUE(HasWarning(strict, "65535.0")) << AllWarnings(strict);
  EXPECT_TRUE(HasWarning(strict, "residual is unknown")) << AllWarnings(strict);

  C3dReadOptions lenient;
  lenient.lenient_missing = true;
  const C3dFile file = Read(bytes, lenient);
  EXPECT_TRUE(at(file, 0).valid);
  EXPECT_TRUE(at(file, 1).valid);
  EXPECT_FALSE(at(file, 2).valid);  // 65535.0: -1 stored as unsigned
  EXPECT_EQ(at(file, 2).residual, -1.0f);
  EXPECT_TRUE(at(file, 3).valid);   // low 16 bits of trunc(12.5) = 12
  // trunc(1.7e38) has low 16 bits 0 (a multiple of 2^16): still valid.
  EXPECT_TRUE(at(file, 4).valid);
  EXPECT_FALSE(at(file, 7).valid);  // exactly (0, 0, 0)
  EXPECT_FALSE(at(file, 8).valid);
}

TEST(C3dReader, LenientRuleOnIntegerFilesOnlyDropsTheOrigin) {
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, 2, 1, 1.0f, 60.0);
  for (int v : {0, 0, 0, 0, 1, 2, 3, 0x7FFF}) b.DataInt16(static_cast<std::int16_t>(v));
  C3dReadOptions lenient;
  lenient.lenient_missing = true;
  const C3dFile file = Read(b.Build(), lenient);
  EXPECT_FALSE(file.data.Point(0, 0).valid);
  EXPECT_TRUE(file.data.Point(0, 1).valid);
  EXPECT_EQ(file.data.Point(0, 1).residual, 255.0f);
  EXPECT_EQ(file.data.Point(0, 1).camera_mask, 0x7F);
}

TEST(C3dReader, UnsignedAnalogFormat) {
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, 0, 1, 0.1f, 60.0);
  b.AddAnalogGroup(2, 1, 2);
  b.AddStrings(2, "FORMAT", {"UNSIGNED"}, 8);
  b.AddInt16(2, "OFFSET", {-32768, 2048});  // 32768 as int16 is -32768
  b.AddFloat(2, "SCALE", {1.0, 1.0});
  b.AddFloat(2, "GEN_SCALE", {1.0});
  b.DataInt16(-1);     // 65535 unsigned
  b.DataInt16(2047);
  const C3dFile file = Read(b.Build());
  // The offset stays signed as the C3D int16 type says.
  EXPECT_THAT(file.data.analog, ::testing::ElementsAre(65535.0f + 32768.0f, -1.0f));
}

TEST(C3dReader, EventsFromTheEventGroupAndTheHeader) {
  C3dTestFileBuilder b = MakeSmallFile(C3dProcessor::kSgiMips, C3dStorage::kInteger);
  b.header_events = {C3dEvent{"RIC", 2.72, true, {}, {}, {}}, C3dEvent{"RHS", 5.4, false, {}, {}, {}}};
  C3dFile header_only = Read(b.Build());
  ASSERT_EQ(header_only.header.header_events.size(), 2u);
  EXPECT_EQ(header_only.header.header_events[0].label, "RIC");
  EXPECT_FLOAT_EQ(static_cast<float>(header_only.header.header_events[0].time_s), 2.72f);
  EXPECT_TRUE(header_only.header.header_events[0].displayed);
  EXPECT_FALSE(header_only.header.header_events[1].displayed);
  EXPECT_TRUE(header_only.header.events_use_4char_labels);
  ASSERT_EQ(header_only.events.size(), 2u);  // no EVENT group: the header's

  b.AddGroup({4, "EVENT", "", false});
  b.AddInt16(4, "USED", {2});
  b.AddStrings(4, "LABELS", {"Foot Strike", "Foot Off"}, 16);
  b.AddStrings(4, "CONTEXTS", {"Left", "Right"}, 8);
  b.AddFloat(4, "TIMES", {0.0, 1.25, 1.0, 0.5}, {2, 2});  // (minutes, seconds)
  const C3dFile file = Read(b.Build());
  ASSERT_EQ(file.events.size(), 2u);
  EXPECT_EQ(file.events[0].label, "Foot Strike");
  EXPECT_EQ(file.events[0].context, "Left");
  EXPECT_EQ(file.events[0].time_s, 1.25);
  EXPECT_EQ(file.events[1].label, "Foot Off");
  EXPECT_EQ(file.events[1].context, "Right");
  EXPECT_EQ(file.events[1].time_s, 60.5);
}

TEST(C3dReader, ParameterRecordsPastTheDeclaredBlocks) {
  C3dTestFileBuilder b = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat);
  b.declared_block_count = 1;  // the records fill more than one block
  b.AddGroup({3, "PADDING", std::string(200, 'x'), false});
  for (int i = 0; i < 10; ++i) {
    b.AddStrings(3, testing::Numbered("TEXT", i), {std::string(60, 'a' + i)}, 60);
  }
  const C3dFile file = Read(b.Build());
  EXPECT_EQ(file.parameter_block_count, 1);
  ASSERT_NE(file.Find("PADDING", "TEXT9"), nullptr);
  EXPECT_EQ(file.Find("PADDING", "TEXT9")->String(), std::string(60, 'j'));
  EXPECT_TRUE(HasWarning(file, "continue past the 1 block")) << AllWarnings(file);
  EXPECT_EQ(file.data.frame_count, 4);
}

TEST(C3dReader, DeclaredBlocksReachingIntoTheDataAreBoundedByTheDataStart) {
  // The parameter section claims 12 blocks, the data starts at block 4, and
  // the last record's offset points at the data start. Read as a record, the
  // first data word (0x7F05) would be a parameter of group 127 named by the
  // next 5 bytes.
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, 1, 3, 1.0f, 60.0);
  b.data_start_block = 4;
  b.declared_block_count = 12;
  // The RATE record is last: its offset field sits 6 bytes before its end
  // (2 offset + 1 type + 1 dims + 4 data + 1 description length = 9 after
  // the offset field). Point it at byte 1536 (block 4).
  std::vector<std::uint8_t> probe = b.Build();
  std::size_t rate_offset_field = 0;
  for (std::size_t i = 512; i + 4 < 1536; ++i) {
    if (probe[i] == 4 && probe[i + 1] == 1 && probe[i + 2] == 'R' && probe[i + 3] == 'A') {
      rate_offset_field = i + 6;
    }
  }
  ASSERT_GT(rate_offset_field, 0u);
  b.last_record_offset = static_cast<int>(1536 - rate_offset_field);
  for (int f = 0; f < 3; ++f) {
    b.DataInt16(0x7F05);
    for (int w = 0; w < 3; ++w) b.DataInt16(static_cast<std::int16_t>(f));
  }
  const C3dFile file = Read(b.Build());
  EXPECT_TRUE(HasWarning(file, "claims 12 blocks")) << AllWarnings(file);
  EXPECT_TRUE(HasWarning(file, "without a closing record")) << AllWarnings(file);
  EXPECT_EQ(file.FindGroup("#127"), nullptr);
  ASSERT_EQ(file.groups.size(), 1u);
  EXPECT_EQ(file.groups[0].parameters.size(), 2u);
  EXPECT_EQ(file.data.frame_count, 3);
  EXPECT_EQ(file.data.Point(2, 0).x, static_cast<float>(0x7F05));
  EXPECT_EQ(file.data.Point(2, 0).y, 2.0f);
}

TEST(C3dReader, ParametersOfAGroupWithoutRecord) {
  C3dTestFileBuilder b = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat);
  b.AddInt16(7, "ORPHAN", {42});
  const C3dFile file = Read(b.Build());
  const C3dGroup* group = file.FindGroup("#7");
  ASSERT_NE(group, nullptr);
  EXPECT_EQ(group->id, 7);
  EXPECT_EQ(group->Find("ORPHAN")->Number(), 42.0);
  EXPECT_EQ(&file.groups.back(), group);
  EXPECT_TRUE(HasWarning(file, "group id 7")) << AllWarnings(file);
}

TEST(C3dReader, HeaderPointCountAgainstPointUsed) {
  // POINT:USED claims one point more than the header and the data hold.
  C3dTestFileBuilder c = MakePointFile(C3dProcessor::kDec, 2, 5, 0.5f, 60.0, 3);
  for (int f = 0; f < 5; ++f) {
    for (int p = 0; p < 2; ++p) {
      for (int w = 0; w < 4; ++w) c.DataInt16(static_cast<std::int16_t>(f * 10 + p));
    }
  }
  const C3dFile file = Read(c.Build());
  EXPECT_EQ(file.data.point_count, 2);
  EXPECT_EQ(file.data.frame_count, 5);
  EXPECT_EQ(file.data.Point(4, 1).x, 20.5f);
  EXPECT_TRUE(HasWarning(file, "header point count 2 != POINT:USED 3")) << AllWarnings(file);
}

TEST(C3dReader, HeaderAnalogLayoutThatDoesNotFitTheFile) {
  // Header word 3 says 2 analog words per frame, but the frames hold
  // ANALOG:USED (2) x header word 10 (3) = 6.
  C3dTestFileBuilder b = MakePointFile(C3dProcessor::kIntel, 1, 40, -1.0f, 10.0);
  b.AddAnalogGroup(2, 3, 2);
  b.AddFloat(2, "RATE", {30.0});
  for (int f = 0; f < 40; ++f) {
    for (int w = 0; w < 4; ++w) b.DataFloat(static_cast<float>(f));
    for (int a = 0; a < 6; ++a) b.DataFloat(static_cast<float>(a));
  }
  const C3dFile file = Read(b.Build());
  EXPECT_EQ(file.data.analog_channel_count, 2);
  EXPECT_EQ(file.data.analog_samples_per_frame, 3);
  EXPECT_EQ(file.data.frame_count, 40);
  EXPECT_EQ(file.data.Point(39, 0).x, 39.0f);
  EXPECT_EQ(file.data.analog[39 * 6 + 5], 5.0f);
  EXPECT_TRUE(HasWarning(file, "does not fit the file size")) << AllWarnings(file);
}

TEST(C3dReader, FewerCompleteFramesThanClaimed) {
  C3dTestFileBuilder b = MakeLongFile(29, 1149);
  std::vector<std::uint8_t> bytes = b.Build();
  bytes.resize(bytes.size() - (512 - 29 * 16));  // no block padding after the last frame
  const C3dFile file = Read(bytes);
  EXPECT_EQ(file.data.frame_count, 29);
  EXPECT_TRUE(HasWarning(file, "only 29 complete frames")) << AllWarnings(file);
}

TEST(C3dReader, HeaderDataStartWinsOverPointDataStartAndFirstFrameZero) {
  C3dTestFileBuilder b = MakeLongFile(4, 3);
  b.first_frame = 0;  // as some writers store it: frames 0..3
  b.AddInt16(1, "DATA_START", {0});
  const C3dFile file = Read(b.Build());
  EXPECT_EQ(file.data.frame_count, 4);
  EXPECT_EQ(file.FirstFrame(), 0);
  EXPECT_EQ(file.data.Point(3, 0).x, 3.0f);
  EXPECT_TRUE(HasWarning(file, "first frame is 0")) << AllWarnings(file);
  EXPECT_TRUE(HasWarning(file, "!= POINT:DATA_START 0; used the header's")) << AllWarnings(file);
}

TEST(C3dReader, NoParametersAtAll) {
  C3dTestFileBuilder b(C3dProcessor::kIntel);
  b.point_count = 2;
  b.last_frame = 3;
  b.scale_factor = -1.0f;
  b.frame_rate_hz = 30.0f;
  for (int i = 0; i < 3 * 2 * 4; ++i) b.DataFloat(static_cast<float>(i));
  const C3dFile file = Read(b.Build());
  EXPECT_TRUE(file.groups.empty());
  EXPECT_EQ(file.data.frame_count, 3);
  EXPECT_EQ(file.PointRateHz(), 30.0);
  EXPECT_THAT(file.PointLabels(), ::testing::ElementsAre("", ""));
  EXPECT_EQ(file.PointUnits(), "mm");
  EXPECT_EQ(file.data.Point(2, 1).x, 20.0f);
  EXPECT_TRUE(HasWarning(file, "no parameters")) << AllWarnings(file);
}

TEST(C3dReader, LabelsWithNulsDuplicatesAndBlanks) {
  C3dTestFileBuilder c = MakePointFile(C3dProcessor::kIntel, 4, 1, -1.0f, 60.0);
  c.AddParameter({1, "LABELS", -1, {4, 4}, {}, std::string("\0\0\0\0M1\0\0RKNERKNE", 16), false, {}});
  for (int i = 0; i < 16; ++i) c.DataFloat(1.0f);
  const C3dFile file = Read(c.Build());
  EXPECT_THAT(file.PointLabels(), ::testing::ElementsAre("", "M1", "RKNE", "RKNE"));
  EXPECT_TRUE(HasWarning(file, "duplicate point labels: RKNE")) << AllWarnings(file);
  EXPECT_TRUE(HasWarning(file, "blank label")) << AllWarnings(file);
  EXPECT_TRUE(HasWarning(file, "NUL")) << AllWarnings(file);
}

// --- Hostile input: every case a one-line FileError, never a crash. ---

TEST(C3dReaderHostile, TooShortOrNotC3d) {
  ExpectOneLineFileError({}, "shorter than the 512-byte C3D header");
  ExpectOneLineFileError(std::vector<std::uint8_t>(100, 0x50), "shorter than");
  std::vector<std::uint8_t> bytes = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat).Build();
  bytes[1] = 0x51;
  ExpectOneLineFileError(bytes, "not a C3D file");
}

TEST(C3dReaderHostile, MissingFileOrDirectory) {
  for (const std::filesystem::path& path :
       {std::filesystem::path(::testing::TempDir()) / "no_such_file.c3d",
        std::filesystem::path(::testing::TempDir())}) {
    try {
      ReadC3d(path);
      ADD_FAILURE() << "read " << path;
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
      EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
    }
  }
}

TEST(C3dReaderHostile, ParameterBlockOutsideTheFile) {
  std::vector<std::uint8_t> bytes = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat).Build();
  bytes[0] = 0;
  ExpectOneLineFileError(bytes, "parameter section block 0");
  bytes[0] = 250;
  ExpectOneLineFileError(bytes, "parameter section block 250");
}

TEST(C3dReaderHostile, WrongProcessorByte) {
  C3dTestFileBuilder b = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat);
  b.processor_byte = 83;
  ExpectOneLineFileError(b.Build(), "processor type 83");
  b.processor_byte = 0;
  ExpectOneLineFileError(b.Build(), "processor type 0");
}

TEST(C3dReaderHostile, NonFiniteOrZeroScaleAndRate) {
  for (float bad : {std::nanf(""), INFINITY, 0.0f}) {
    // Header scale and the POINT:SCALE parameter both bad.
    C3dTestFileBuilder c = MakePointFile(C3dProcessor::kIntel, 1, 1, bad, 60.0);
    for (int i = 0; i < 4; ++i) c.DataFloat(1.0f);
    ExpectOneLineFileError(c.Build(), "no usable point scale");
  }
  for (float bad : {std::nanf(""), -INFINITY, 0.0f, -25.0f}) {
    C3dTestFileBuilder c = MakePointFile(C3dProcessor::kIntel, 1, 1, -1.0f, bad);
    c.frame_rate_hz = bad;
    for (int i = 0; i < 4; ++i) c.DataFloat(1.0f);
    ExpectOneLineFileError(c.Build(), "point rate");
  }
  // A bad POINT:RATE with a good header rate is recovered, with a warning.
  C3dTestFileBuilder c = MakePointFileWithoutScale(C3dProcessor::kIntel, 1, 1, 0.0);
  c.frame_rate_hz = 120.0f;
  for (int i = 0; i < 4; ++i) c.DataFloat(1.0f);
  const C3dFile file = Read(c.Build());
  EXPECT_EQ(file.PointRateHz(), 120.0);
  EXPECT_TRUE(HasWarning(file, "POINT:RATE is 0")) << AllWarnings(file);
}

TEST(C3dReaderHostile, NonFiniteAnalogScale) {
  // One channel, one sample, one frame; ANALOG:SCALE in a file with a POINT
  // group, ANALOG:GEN_SCALE in one without.
  const struct {
    bool point_group;
    const char* parameter;
    double value;
    const char* message;
  } cases[] = {
      {true, "SCALE", std::nan(""), "ANALOG:SCALE value 1 is not a finite number"},
      {false, "GEN_SCALE", -INFINITY, "ANALOG:GEN_SCALE is not a finite number"},
  };
  for (const auto& bad : cases) {
    SCOPED_TRACE(bad.parameter);
    C3dTestFileBuilder c(C3dProcessor::kIntel);
    c.last_frame = 1;
    c.scale_factor = -1.0f;
    if (bad.point_group) {
      c.AddGroup({1, "POINT", "", false});
      c.AddFloat(1, "RATE", {60.0});
    }
    c.AddAnalogGroup(1, 1, std::nullopt);
    c.AddFloat(2, bad.parameter, {bad.value});
    c.DataFloat(1.0f);
    ExpectOneLineFileError(c.Build(), bad.message);
  }
}

TEST(C3dReaderHostile, AbsurdCountsFailFastWithoutHugeAllocations) {
  // 65535 points per frame and 2^31 frames claimed by TRIAL, in a 4 KiB file.
  C3dTestFileBuilder b = MakePointFileWithoutScale(C3dProcessor::kIntel, 65535, 65535, 60.0);
  b.AddAnalogGroup(65535, 1, -1);  // USED 65535 as unsigned
  b.AddGroup({3, "TRIAL", "", false});
  b.AddInt16(3, "ACTUAL_START_FIELD", {1, 0});
  b.AddInt16(3, "ACTUAL_END_FIELD", {0, -32768});  // 2^31
  for (int i = 0; i < 64; ++i) b.DataFloat(1.0f);
  const auto start = std::chrono::steady_clock::now();
  ExpectOneLineFileError(b.Build(), "holds no complete frame");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));

  // Zero-size frames and a 32-bit frame count: more than can be held.
  C3dTestFileBuilder z = MakePointFileWithoutScale(C3dProcessor::kIntel, 0, 65535, 60.0);
  z.AddGroup({3, "TRIAL", "", false});
  z.AddInt16(3, "ACTUAL_START_FIELD", {1, 0});
  z.AddInt16(3, "ACTUAL_END_FIELD", {-1, -1});
  ExpectOneLineFileError(z.Build(), "more than opticap can hold");
}

TEST(C3dReaderHostile, DataStartOutsideTheFile) {
  std::vector<std::uint8_t> bytes = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat).Build();
  PutInt16(bytes, Word(9), C3dProcessor::kIntel, 30000);
  // POINT:DATA_START (8) still points at the data: recovered with a warning.
  const C3dFile file = Read(bytes);
  EXPECT_EQ(file.data.frame_count, 4);
  EXPECT_TRUE(HasWarning(file, "used POINT:DATA_START 8")) << AllWarnings(file);
  C3dTestFileBuilder b = MakePointFileWithoutScale(C3dProcessor::kIntel, 1, 1, 60.0);
  b.data_start_block = 200;
  bytes = b.Build();
  bytes.resize(4 * 512);
  ExpectOneLineFileError(bytes, "data start block 200 lies outside the file");
}

TEST(C3dReaderHostile, ParameterNameAndDataPastTheEnd) {
  C3dTestFileBuilder b = MakePointFileWithoutScale(C3dProcessor::kIntel, 0, 0, 60.0);
  std::vector<std::uint8_t> bytes = b.Build();
  // A record at byte 516 with a 127-byte name, in a file that ends 52 bytes
  // after the section start.
  bytes.resize(512 + 4 + 52);
  bytes[516] = 127;   // name length
  bytes[517] = 0xFF;  // group record, id 1
  ExpectOneLineFileError(bytes, "parameter record at byte 516 (name)");

  // A parameter whose dimensions claim more data than the file holds.
  C3dTestFileBuilder c(C3dProcessor::kIntel);
  c.scale_factor = -1.0f;
  c.AddGroup({1, "POINT", "", false});
  c.AddParameter({1, "HUGE", 4, {255, 255, 255, 255, 255, 255, 255}, {}, {}, false, {}});
  ExpectOneLineFileError(c.Build(), "need more bytes than the file holds");

  // Unknown parameter type.
  C3dTestFileBuilder t(C3dProcessor::kIntel);
  t.scale_factor = -1.0f;
  t.AddGroup({1, "POINT", "", false});
  t.AddParameter({1, "ODD", 3, {}, {}, {}, false, {}});
  ExpectOneLineFileError(t.Build(), "unknown type 3");
}

TEST(C3dReaderHostile, ParameterOffsetsPastTheEnd) {
  C3dTestFileBuilder b = MakeSmallFile(C3dProcessor::kIntel, C3dStorage::kFloat);
  std::vector<std::uint8_t> bytes = b.Build();
  // The first record (group POINT, name length 5) has its offset at 516 + 2
  // + 5: point it past the end of the file; the section ends with the
  // record, with a warning, and the header still gives the data layout.
  PutInt16(bytes, 516 + 7, C3dProcessor::kIntel, 32000);
  const C3dFile file = Read(bytes);
  ASSERT_EQ(file.groups.size(), 1u);
  EXPECT_TRUE(file.groups[0].parameters.empty());
  EXPECT_TRUE(HasWarning(file, "points past the end of the file (to byte 32523)")) << AllWarnings(file);
  EXPECT_EQ(file.data.frame_count, 4);  // the header still gives the layout
  // A negative offset ends the section with a warning.
  PutInt16(bytes, 516 + 7, C3dProcessor::kIntel, -20);
  const C3dFile back = Read(bytes);
  EXPECT_TRUE(HasWarning(back, "negative offset")) << AllWarnings(back);
}

TEST(C3dReaderHostile, ManyRecordsStayCheap) {
  // Thousands of groups sharing one name and one id, and empty string
  // arrays with huge column counts: one warning each, no blow-up.
  C3dTestFileBuilder b(C3dProcessor::kIntel);
  b.scale_factor = -1.0f;
  b.frame_rate_hz = 60.0f;
  for (int i = 0; i < 4000; ++i) b.AddGroup({3, "SAME", "", false});
  b.AddParameter({1, "LABELS", -1, {0, 255, 255, 255, 255, 255, 255}, {}, {}, false, {}});
  b.AddParameter({1, "LABELS2", -1, {0, 255, 255}, {}, {}, false, {}});
  b.point_count = 0;
  const auto start = std::chrono::steady_clock::now();
  const C3dFile file = Read(b.Build());
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  EXPECT_EQ(file.groups.size(), 4001u);  // 4000 records and the made-up #1
  EXPECT_LE(file.warnings.size(), 5u) << AllWarnings(file);
  EXPECT_TRUE(file.Find("POINT", "LABELS") == nullptr);
  EXPECT_TRUE(file.Find("#1", "LABELS")->Strings().empty());
}

TEST(C3dReaderHostile, EveryTruncationIsAnErrorOrARecoveredRead) {
  const std::vector<std::uint8_t> bytes =
      MakeSmallFile(C3dProcessor::kDec, C3dStorage::kInteger, 3, 40).Build();
  int errors = 0;
  int reads = 0;
  for (std::size_t size = 0; size <= bytes.size(); ++size) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
    try {
      const C3dFile file = Read(cut);
      ++reads;
      // What is read lies in the file.
      const std::size_t frame_bytes = (3 * 4 + 4) * 2;
      EXPECT_LE(7 * 512 + static_cast<std::size_t>(file.data.frame_count) * frame_bytes, size);
    } catch (const core::FileError& error) {
      ++errors;
      EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
    }
  }
  EXPECT_GT(errors, 0);
  EXPECT_GT(reads, 0);
}

TEST(C3dReaderHostile, BitFlipsNeverCrash) {
  for (const Variant v : {Variant{C3dProcessor::kIntel, C3dStorage::kFloat},
                          Variant{C3dProcessor::kDec, C3dStorage::kInteger},
                          Variant{C3dProcessor::kSgiMips, C3dStorage::kFloat}}) {
    const std::vector<std::uint8_t> clean = MakeSmallFile(v.processor, v.storage, 3, 10).Build();
    std::mt19937 random(1234);
    std::uniform_int_distribution<std::size_t> position(0, clean.size() - 1);
    std::uniform_int_distribution<int> bit(0, 7);
    for (int trial = 0; trial < 3000; ++trial) {
      std::vector<std::uint8_t> bytes = clean;
      const int flips = 1 + trial % 4;
      for (int i = 0; i < flips; ++i) {
        // Mostly in the header and parameter section, where flips matter most.
        std::size_t at = position(random);
        if (trial % 2 == 0) at %= 2048;
        bytes[at] ^= static_cast<std::uint8_t>(1 << bit(random));
      }
      try {
        const C3dFile file = Read(bytes);
        EXPECT_EQ(file.data.points.size(),
                  static_cast<std::size_t>(file.data.frame_count) * file.data.point_count);
      } catch (const core::FileError& error) {
        EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
      }
    }
  }
}

}  // namespace
}  // namespace opticap::io
