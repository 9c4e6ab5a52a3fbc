#include "opticap/io/bvh_reader.h"

#include <chrono>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

using ::testing::HasSubstr;

// Two-joint hierarchy with an End Site, 6 + 3 channels, two frames.
constexpr const char* kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 5 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.04\n"
    "1 2 3 4 5 6 7 8 9\n"
    "-1 -2 -3 -4 -5 -6 -7 -8 -9.5\n";

BvhFile Read(const std::string& text) { return ReadBvhFromString(text, "test.bvh"); }

// The FileError message of reading `text`; fails the test when it reads.
std::string ErrorOf(const std::string& text) {
  try {
    Read(text);
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), std::filesystem::path("test.bvh"));
    EXPECT_THAT(std::string(error.what()), ::testing::StartsWith("test.bvh: line "));
    return error.what();
  }
  ADD_FAILURE() << "read without error:\n" << text;
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(BvhReader, ReadsHierarchyAndFrames) {
  const BvhFile file = Read(kSmall);
  ASSERT_EQ(file.joints.size(), 3u);
  EXPECT_EQ(file.joints[0].name, "Hips");
  EXPECT_EQ(file.joints[0].parent, -1);
  EXPECT_EQ(file.joints[0].offset, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(file.joints[0].line, 2);
  EXPECT_EQ(file.joints[0].first_channel, 0);
  const std::vector<BvhChannel> root_channels = {BvhChannel::kXposition, BvhChannel::kYposition,
                                                 BvhChannel::kZposition, BvhChannel::kZrotation,
                                                 BvhChannel::kXrotation, BvhChannel::kYrotation};
  EXPECT_EQ(file.joints[0].channels, root_channels);
  EXPECT_EQ(file.joints[1].name, "Spine");
  EXPECT_EQ(file.joints[1].parent, 0);
  EXPECT_EQ(file.joints[1].first_channel, 6);
  EXPECT_EQ(file.joints[1].line, 6);
  EXPECT_FALSE(file.joints[1].end_site);
  EXPECT_EQ(file.joints[2].name, "Spine/EndSite");
  EXPECT_TRUE(file.joints[2].end_site);
  EXPECT_EQ(file.joints[2].parent, 1);
  EXPECT_EQ(file.joints[2].offset, Eigen::Vector3d(0, 5, 0));
  EXPECT_TRUE(file.joints[2].channels.empty());
  EXPECT_EQ(file.channel_count, 9);
  EXPECT_EQ(file.frame_count, 2);
  EXPECT_DOUBLE_EQ(file.frame_time_s, 0.04);
  ASSERT_EQ(file.values.size(), 18u);
  EXPECT_EQ(file.Frame(1)[0], -1.0);
  EXPECT_EQ(file.Value(1, 1, 2), -9.5);
  EXPECT_EQ(file.Value(0, 0, 3), 4.0);
  EXPECT_EQ(file.FindJoint("Spine"), 1);
  EXPECT_EQ(file.FindJoint("Neck"), -1);
  EXPECT_EQ(file.Roots(), std::vector<int>{0});
  EXPECT_EQ(BvhRotationOrder(file.joints[0]), core::EulerOrder::kZXY);
  EXPECT_EQ(BvhRotationOrder(file.joints[1]), core::EulerOrder::kXYZ);
  EXPECT_EQ(BvhRotationOrder(file.joints[2]), std::nullopt);
}

TEST(BvhReader, ReadsEveryRotationOrder) {
  const std::pair<const char*, core::EulerOrder> cases[] = {
      {"Xrotation Yrotation Zrotation", core::EulerOrder::kXYZ},
      {"Xrotation Zrotation Yrotation", core::EulerOrder::kXZY},
      {"Yrotation Xrotation Zrotation", core::EulerOrder::kYXZ},
      {"Yrotation Zrotation Xrotation", core::EulerOrder::kYZX},
      {"Zrotation Xrotation Yrotation", core::EulerOrder::kZXY},
      {"Zrotation Yrotation Xrotation", core::EulerOrder::kZYX},
  };
  for (const auto& [channels, order] : cases) {
    const BvhFile file = Read(Replace(kSmall, "Xrotation Yrotation Zrotation", channels));
    EXPECT_EQ(BvhRotationOrder(file.joints[1]), order) << channels;
    EXPECT_EQ(BvhRotationChannelLetters(file.joints[1]), std::string(core::ToString(order)));
  }
}

TEST(BvhReader, ToleratesLayoutVariants) {
  std::string text = kSmall;
  // CRLF line ends and tabs.
  std::string crlf;
  for (const char c : text) {
    if (c == '\n') {
      crlf += "\r\n";
    } else if (c == ' ') {
      crlf += "\t";
    } else {
      crlf.push_back(c);
    }
  }
  // Note: the tab replacement also turns "End Site" into "End\tSite" and
  // "Frame Time" into "Frame\tTime".
  const BvhFile from_crlf = Read(crlf);
  EXPECT_EQ(from_crlf.joints.size(), 3u);
  EXPECT_EQ(from_crlf.values, Read(kSmall).values);

  // Old Mac line ends count as lines too.
  std::string cr = text;
  for (char& c : cr) {
    if (c == '\n') c = '\r';
  }
  try {
    Read(Replace(cr, "OFFSET 0 10 0", "OFFSET 0 x 0"));
    ADD_FAILURE();
  } catch (const core::FileError& error) {
    EXPECT_THAT(error.what(), HasSubstr("line 8:"));
  }

  // Byte order mark, lower-case keywords, "{" on the joint line, other
  // spellings of the MOTION header, numbers in other forms, frames split
  // over lines and joined on one line.
  std::string variant = "\xEF\xBB\xBF" + text;
  variant = Replace(variant, "HIERARCHY", "hierarchy");
  variant = Replace(variant, "JOINT Spine\n  {", "joint Spine {");
  variant = Replace(variant, "Xrotation Yrotation Zrotation", "xrotation YROTATION Zrotation");
  variant = Replace(variant, "Frames: 2", "Frames:\t2");
  variant = Replace(variant, "Frame Time: 0.04", "Frame time : .04");
  variant = Replace(variant, "1 2 3 4 5 6 7 8 9\n-1", "1 2 3 4\n5 6 7 8 9 -1");
  variant = Replace(variant, "-9.5", "-95e-1");
  const BvhFile file = Read(variant);
  EXPECT_EQ(file.joints[1].name, "Spine");
  EXPECT_EQ(BvhRotationOrder(file.joints[1]), core::EulerOrder::kXYZ);
  EXPECT_DOUBLE_EQ(file.frame_time_s, 0.04);
  EXPECT_EQ(file.values, Read(kSmall).values);

  EXPECT_DOUBLE_EQ(Read(Replace(text, "Frame Time: 0.04", "FrameTime:0.04")).frame_time_s, 0.04);
  EXPECT_EQ(Read(Replace(text, "Frames: 2", "Frames :2")).frame_count, 2);
  // Blank lines and trailing blanks anywhere.
  const BvhFile spaced = Read(Replace(Replace(text, "MOTION\n", "\n\nMOTION  \n\n"), "-9.5\n", "-9.5   \n\n\n"));
  EXPECT_EQ(spaced.values.size(), 18u);
}

TEST(BvhReader, NamesKeepInnerBlanksReduced) {
  const BvhFile file = Read(Replace(kSmall, "JOINT Spine", "JOINT  Left \t Arm  "));
  EXPECT_EQ(file.joints[1].name, "Left Arm");
  EXPECT_EQ(file.joints[2].name, "Left Arm/EndSite");
}

TEST(BvhReader, ReadsAnyChannelSubsetOnAnyJoint) {
  // Root without position channels, a joint with six, a joint with one
  // position and two rotations, a joint with none, and a second End Site.
  const std::string text =
      "HIERARCHY\n"
      "ROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Yrotation Xrotation Zrotation\n"
      " JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 6 Zrotation Xposition Yrotation Yposition Xrotation Zposition\n"
      "  JOINT C\n  {\n   OFFSET 0 1 0\n   CHANNELS 3 Yposition Zrotation Zrotation\n"
      "   End Site\n   {\n    OFFSET 0 0 1\n   }\n"
      "   End Site\n   {\n    OFFSET 0 0 2\n   }\n"
      "  }\n"
      "  JOINT D\n  {\n   OFFSET 0 0 1\n   CHANNELS 0\n  }\n"
      " }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n"
      "1 2 3 4 5 6 7 8 9 10 11 12\n";
  const BvhFile file = Read(text);
  ASSERT_EQ(file.joints.size(), 6u);
  EXPECT_EQ(file.channel_count, 12);
  EXPECT_EQ(file.joints[1].channels.size(), 6u);
  EXPECT_EQ(file.joints[1].channels[1], BvhChannel::kXposition);
  EXPECT_EQ(file.joints[2].first_channel, 9);
  EXPECT_EQ(file.Value(0, 2, 0), 10.0);
  EXPECT_EQ(file.joints[3].name, "C/EndSite");
  EXPECT_EQ(file.joints[4].name, "C/EndSite2");
  EXPECT_EQ(file.joints[4].offset.z(), 2.0);
  EXPECT_EQ(file.joints[5].name, "D");
  EXPECT_EQ(file.joints[5].parent, 1);
  EXPECT_TRUE(file.joints[5].channels.empty());
  EXPECT_EQ(BvhRotationOrder(file.joints[0]), core::EulerOrder::kYXZ);
  EXPECT_EQ(BvhRotationOrder(file.joints[1]), core::EulerOrder::kZYX);
  EXPECT_EQ(BvhRotationOrder(file.joints[2]), std::nullopt);  // Z twice
  EXPECT_EQ(BvhRotationChannelLetters(file.joints[2]), "ZZ");
}

TEST(BvhReader, ReadsSeveralRoots) {
  const std::string text =
      "HIERARCHY\n"
      "ROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
      "ROOT B\n{\n OFFSET 5 0 0\n CHANNELS 1 Yrotation\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.5\n"
      "1 2 3 4\n5 6 7 8\n9 10 11 12\n";
  const BvhFile file = Read(text);
  ASSERT_EQ(file.joints.size(), 3u);
  EXPECT_EQ(file.Roots(), (std::vector<int>{0, 2}));
  EXPECT_EQ(file.joints[2].first_channel, 3);
  EXPECT_EQ(file.Value(2, 2, 0), 12.0);
}

TEST(BvhReader, ReadsZeroFrames) {
  const BvhFile file = Read(Replace(Replace(kSmall, "Frames: 2", "Frames: 0"), "1 2 3 4 5 6 7 8 9\n-1 -2 -3 -4 -5 -6 -7 -8 -9.5\n", ""));
  EXPECT_EQ(file.frame_count, 0);
  EXPECT_TRUE(file.values.empty());
}

// Hostile or broken input: every case is a FileError naming the problem and
// the line.
struct BrokenCase {
  const char* what;
  std::string text;
  std::string message;  // expected in what()
};

std::vector<BrokenCase> BrokenCases() {
  const std::string s = kSmall;
  return {
      {"empty", "", "line 1: empty file"},
      {"blank", " \n\n \r\n", "empty file"},
      {"no HIERARCHY", Replace(s, "HIERARCHY", "HIERARCH"), "line 1: expected HIERARCHY, found 'HIERARCH'"},
      {"no ROOT", "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n", "line 2: MOTION before any ROOT"},
      {"no MOTION", s.substr(0, s.find("MOTION")), "line 16: file ends before MOTION"},
      {"truncated in hierarchy", s.substr(0, s.find("End Site")), "missing '}' of joint 'Spine' (opened on line 6), found end of file"},
      {"truncated inside OFFSET", s.substr(0, s.find("10 0")), "line 8: file ends in OFFSET of joint 'Spine'"},
      {"missing closing brace", Replace(s, "  }\n}\n", "}\n"), "line 15: missing '}' of joint 'Hips' (opened on line 2), found 'MOTION'"},
      {"extra closing brace", Replace(s, "}\nMOTION", "}\n}\nMOTION"), "line 16: expected ROOT or MOTION, found '}'"},
      {"missing opening brace", Replace(s, "JOINT Spine\n  {\n", "JOINT Spine\n"), "line 7: expected '{' after JOINT 'Spine', found 'OFFSET'"},
      {"ROOT without name", Replace(s, "ROOT Hips", "ROOT"), "line 2: ROOT without a name"},
      {"JOINT without name", Replace(s, "JOINT Spine", "JOINT   {"), "line 6: JOINT without a name"},
      {"no OFFSET", Replace(s, "    OFFSET 0 10 0\n", ""), "line 9: joint 'Spine' has no OFFSET"},
      {"no CHANNELS", Replace(s, "    CHANNELS 3 Xrotation Yrotation Zrotation\n", ""), "line 9: joint 'Spine' has no CHANNELS line"},
      {"second OFFSET", Replace(s, "OFFSET 0 10 0", "OFFSET 0 10 0\nOFFSET 0 1 0"), "line 9: second OFFSET in joint 'Spine'"},
      {"OFFSET after child", Replace(s, "    }\n  }\n}", "    }\n    OFFSET 0 0 0\n  }\n}"), "line 14: second OFFSET in joint 'Spine'"},
      {"short OFFSET", Replace(s, "OFFSET 0 10 0", "OFFSET 0 10"), "line 9: 'CHANNELS' in OFFSET of joint 'Spine' is not a number"},
      {"NaN OFFSET", Replace(s, "OFFSET 0 10 0", "OFFSET 0 nan 0"), "line 8: 'nan' in OFFSET of joint 'Spine' is not a finite number"},
      {"CHANNELS count too large", Replace(s, "CHANNELS 3 X", "CHANNELS 4 X"), "line 10: CHANNELS of joint 'Spine' declares 4 channels, but channel 4 is 'End', not a channel name"},
      {"CHANNELS count too small", Replace(s, "CHANNELS 3 X", "CHANNELS 2 X"), "line 9: unexpected 'Zrotation' in joint 'Spine'"},
      {"CHANNELS count negative", Replace(s, "CHANNELS 3 X", "CHANNELS -3 X"), "line 9: CHANNELS count '-3' of joint 'Spine' is not a non-negative integer"},
      {"CHANNELS count huge", Replace(s, "CHANNELS 3 X", "CHANNELS 99999999999999999999 X"), "line 9: CHANNELS count '99999999999999999999'"},
      {"unknown channel", Replace(s, "Yrotation Zrotation", "Wrotation Zrotation"), "channel 2 is 'Wrotation', not a channel name"},
      {"End Site with CHANNELS", Replace(s, "OFFSET 0 5 0", "OFFSET 0 5 0\nCHANNELS 1 Xrotation"), "line 13: CHANNELS in an End Site"},
      {"End Site with child", Replace(s, "OFFSET 0 5 0", "OFFSET 0 5 0\nJOINT X"), "line 13: an End Site cannot have children"},
      {"End without Site", Replace(s, "End Site", "End"), "line 10: expected 'End Site', found 'End' followed by '{'"},
      {"End Site without OFFSET", Replace(s, "      OFFSET 0 5 0\n", ""), "line 12: End Site of 'Spine' has no OFFSET"},
      {"repeated name", Replace(s, "JOINT Spine", "JOINT Hips"), "line 6: joint name 'Hips' used twice (first on line 2)"},
      {"unexpected token", Replace(s, "OFFSET 0 10 0", "OFSET 0 10 0"), "line 8: unexpected 'OFSET' in joint 'Spine'"},
      {"text after MOTION", Replace(s, "MOTION", "MOTION 3"), "line 16: unexpected '3' after MOTION"},
      {"no Frames", s.substr(0, s.find("Frames")), "file ends before 'Frames:'"},
      {"Frames misspelt", Replace(s, "Frames: 2", "Frame: 2"), "line 17: expected 'Frames:', found 'Frame: 2'"},
      {"Frames negative", Replace(s, "Frames: 2", "Frames: -2"), "line 17: frame count '-2' is not a non-negative integer"},
      {"Frames fractional", Replace(s, "Frames: 2", "Frames: 1.5"), "line 17: frame count '1.5'"},
      {"Frames missing number", Replace(s, "Frames: 2", "Frames:"), "line 17: frame count missing"},
      {"Frames beyond int", Replace(s, "Frames: 2", "Frames: 4294967296"), "line 17: frame count '4294967296'"},
      {"no Frame Time", s.substr(0, s.find("Frame Time")), "file ends before 'Frame Time:'"},
      {"Frame Time zero", Replace(s, "Frame Time: 0.04", "Frame Time: 0"), "line 18: frame time '0' is not positive"},
      {"Frame Time negative", Replace(s, "Frame Time: 0.04", "Frame Time: -0.04"), "line 18: frame time '-0.04' is not positive"},
      {"Frame Time NaN", Replace(s, "Frame Time: 0.04", "Frame Time: nan"), "line 18: frame time 'nan' is not a finite number"},
      {"Frame Time Inf", Replace(s, "Frame Time: 0.04", "Frame Time: inf"), "line 18: frame time 'inf' is not a finite number"},
      {"Frame Time text", Replace(s, "Frame Time: 0.04", "Frame Time: soon"), "line 18: frame time 'soon'"},
      {"NaN value", Replace(s, "-7 -8", "-7 NaN"), "line 20: 'NaN' (frame 1, joint 'Spine' Yrotation) is not a finite number"},
      {"Inf value", Replace(s, "1 2 3 4 5", "1 inf 3 4 5"), "line 19: 'inf' (frame 0, joint 'Hips' Yposition) is not a finite number"},
      {"value out of range", Replace(s, "1 2 3 4 5", "1 2 1e999 4 5"), "line 19: '1e999' (frame 0, joint 'Hips' Zposition) is not a number"},
      {"text value", Replace(s, "1 2 3 4 5", "1 2 x3 4 5"), "line 19: 'x3' (frame 0, joint 'Hips' Zposition) is not a number"},
      {"hex value", Replace(s, "1 2 3 4 5", "1 2 0x3 4 5"), "'0x3' (frame 0, joint 'Hips' Zposition) is not a number"},
      {"truncated frames", s.substr(0, s.size() - 8), "line 20: file ends after 16 of 18 values (Frames: 2 × 9 channels) (line 20 holds 7 values, a frame has 9)"},
      {"one value missing in a line", Replace(s, "4 5 6 7 8 9\n", "4 5 6 7 8\n"), "file ends after 17 of 18 values (Frames: 2 × 9 channels) (line 19 holds 8 values, a frame has 9)"},
      {"one value too many in a line", Replace(s, "4 5 6 7 8 9\n", "4 5 6 7 8 9 10\n"), "line 20: more values than Frames: 2 × 9 channels (line 19 holds 10 values, a frame has 9)"},
      {"extra frame", s + "1 2 3 4 5 6 7 8 9\n", "line 21: more values than Frames: 2 × 9 channels (line 21 holds 1 values, a frame has 9)"},
      {"absurd frame count", Replace(s, "Frames: 2", "Frames: 2000000000"), "line 18: Frames: 2000000000 with 9 channels needs 18000000000 values, but the 48 bytes left hold at most 24"},
      {"frames without channels",
       "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1000000000\nFrame Time: 1\n\n\n",
       "line 9: Frames: 1000000000 but the hierarchy has no channels and only 3 line breaks follow"},
      {"control characters are escaped", Replace(s, "OFFSET 0 10 0", std::string("OFFSET 0 1\x01\x1b 0")), "line 8: '1\\x01\\x1b' in OFFSET"},
      {"binary junk", std::string("HIERARCHY\nROOT \0\xff\nOFFSET", 24), "line 3: expected '{' after ROOT '\\x00"},
  };
}

TEST(BvhReader, RejectsBrokenFilesWithLineAndProblem) {
  for (const BrokenCase& broken : BrokenCases()) {
    SCOPED_TRACE(broken.what);
    EXPECT_THAT(ErrorOf(broken.text), HasSubstr(broken.message));
  }
}

TEST(BvhReader, AbsurdFrameCountFailsWithoutReadingTheData) {
  // A long valid-looking data section that still cannot hold the declared
  // count: the check happens before any value is parsed or stored.
  std::string text = Replace(kSmall, "Frames: 2", "Frames: 2147483647");
  for (int i = 0; i < 10000; ++i) text += "1 2 3 4 5 6 7 8 9\n";
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(ErrorOf(text), HasSubstr("line 18: Frames: 2147483647 with 9 channels needs 19327352823 values"));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

// A chain of `depth` nested joints.
std::string Chain(int depth) {
  std::string text = "HIERARCHY\n";
  for (int i = 0; i < depth; ++i) {
    text += (i == 0 ? "ROOT J" : "JOINT J") + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n";
  }
  for (int i = 0; i < depth; ++i) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 1\n";
  for (int i = 0; i < depth; ++i) text += "0 ";
  return text + "\n";
}

TEST(BvhReader, LimitsNestingDepthWithoutRecursion) {
  const BvhFile deepest = Read(Chain(kMaxBvhNestingDepth));
  EXPECT_EQ(static_cast<int>(deepest.joints.size()), kMaxBvhNestingDepth);
  EXPECT_EQ(deepest.joints.back().parent, kMaxBvhNestingDepth - 2);
  EXPECT_THAT(ErrorOf(Chain(kMaxBvhNestingDepth + 1)), HasSubstr("joints nested deeper than 1000 levels"));

  // A hostile file opening blocks without end fails at the limit too.
  std::string hostile = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 0; i < 200000; ++i) hostile += "JOINT B" + std::to_string(i) + "\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  EXPECT_THAT(ErrorOf(hostile), HasSubstr("nested deeper"));
}

TEST(BvhReader, ReadsFilesAndNamesThemInErrors) {
  const std::filesystem::path folder = testing::FreshTestFolder("bvh_reader", "files");
  const std::filesystem::path path = folder / "small.bvh";
  testing::WriteFileText(path, kSmall);
  EXPECT_EQ(ReadBvh(path).values, Read(kSmall).values);

  testing::WriteFileText(path, Replace(kSmall, "Frame Time: 0.04", "Frame Time: 0"));
  try {
    ReadBvh(path);
    ADD_FAILURE();
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), path);
    EXPECT_EQ(std::string(error.what()), path.string() + ": line 18: frame time '0' is not positive");
  }

  EXPECT_THROW(ReadBvh(folder / "missing.bvh"), core::FileError);
  try {
    ReadBvh(folder);
    ADD_FAILURE();
  } catch (const core::FileError& error) {
    EXPECT_THAT(error.what(), HasSubstr("is a directory"));
  }
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace opticap::io
