#include "opticap/io/body_template_file.h"

#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/cmu41_template.h"
#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;
using testing::FileText;
using testing::FreshTestFolder;
using testing::WriteFileText;

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

::testing::AssertionResult SameVector(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (int i = 0; i < 3; ++i) {
    if (!SameBits(a[i], b[i])) {
      return ::testing::AssertionFailure() << "component " << i << ": " << a[i] << " vs " << b[i];
    }
  }
  return ::testing::AssertionSuccess();
}

// Every field of the two templates the same, doubles bit for bit.
void ExpectIdentical(const core::BodyTemplate& a, const core::BodyTemplate& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_TRUE(SameBits(a.height_m, b.height_m));
  EXPECT_TRUE(SameBits(a.marker_radius_m, b.marker_radius_m));
  ASSERT_EQ(a.skeleton.JointCount(), b.skeleton.JointCount());
  for (int j = 0; j < a.skeleton.JointCount(); ++j) {
    const core::Joint& x = a.skeleton.joint(j);
    const core::Joint& y = b.skeleton.joint(j);
    SCOPED_TRACE(x.name);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.type, y.type);
    EXPECT_TRUE(SameVector(x.offset_in_parent, y.offset_in_parent));
    EXPECT_TRUE(SameVector(x.axis_a, y.axis_a));
    EXPECT_TRUE(SameVector(x.axis_b, y.axis_b));
    EXPECT_EQ(x.limits.enabled, y.limits.enabled);
    EXPECT_EQ(x.limits.order, y.limits.order);
    EXPECT_TRUE(SameVector(x.limits.min_rad, y.limits.min_rad));
    EXPECT_TRUE(SameVector(x.limits.max_rad, y.limits.max_rad));
  }
  EXPECT_EQ(a.marker_set.name, b.marker_set.name);
  ASSERT_EQ(a.marker_set.markers.size(), b.marker_set.markers.size());
  for (std::size_t i = 0; i < a.marker_set.markers.size(); ++i) {
    const core::MarkerAttachment& x = a.marker_set.markers[i];
    const core::MarkerAttachment& y = b.marker_set.markers[i];
    SCOPED_TRACE(x.name);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.joint, y.joint);
    EXPECT_TRUE(SameVector(x.offset_in_joint, y.offset_in_joint));
    EXPECT_TRUE(SameBits(x.weight, y.weight));
  }
  ASSERT_EQ(a.capsules.size(), b.capsules.size());
  for (std::size_t i = 0; i < a.capsules.size(); ++i) {
    SCOPED_TRACE("capsule " + std::to_string(i));
    EXPECT_EQ(a.capsules[i].joint, b.capsules[i].joint);
    EXPECT_TRUE(SameVector(a.capsules[i].a_in_joint, b.capsules[i].a_in_joint));
    EXPECT_TRUE(SameVector(a.capsules[i].b_in_joint, b.capsules[i].b_in_joint));
    EXPECT_TRUE(SameBits(a.capsules[i].radius_m, b.capsules[i].radius_m));
  }
}

TEST(BodyTemplateFile, BuiltInTemplatesRoundTripExactly) {
  const fs::path folder = FreshTestFolder("BodyTemplateFile", "BuiltInTemplatesRoundTripExactly");
  for (const core::BodyTemplateOptions& options :
       {core::BodyTemplateOptions{}, core::BodyTemplateOptions{1.63, 0.0095}}) {
    for (const std::string_view name : core::BuiltInBodyTemplateNames()) {
      SCOPED_TRACE(std::string(name) + " " + std::to_string(options.height_m));
      const core::BodyTemplate body = core::BuiltInBodyTemplate(name, options);
      const fs::path path = folder / (std::string(name) + ".toml");
      WriteBodyTemplateFile(body, path);
      const core::BodyTemplate read = ReadBodyTemplateFile(path);
      ExpectIdentical(read, body);
      EXPECT_EQ(FormatBodyTemplateToml(read), FileText(path));
    }
  }
}

TEST(BodyTemplateFile, WritesLimitsAsTheDegreesTheyWereGivenIn) {
  const std::string text = FormatBodyTemplateToml(core::MakeCmu41Template());
  EXPECT_NE(text.find("name = \"LeftLeg\"\nparent = \"LeftUpLeg\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("axis_a = [1.0, 0.0, 0.0]\n"
                      "limits = { enabled = true, order = \"XYZ\", min_deg = [0.0], max_deg = [150.0] }\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("limits = { enabled = true, order = \"XYZ\", min_deg = [-120.0, -45.0, -40.0], "
                      "max_deg = [30.0, 25.0, 40.0] }\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("format = \"opticap-body-template\"\nversion = 1\nname = \"cmu41\"\n"), std::string::npos);
  // The root has no limits and no axes to write.
  EXPECT_NE(text.find("name = \"Hips\"\nparent = \"\"\noffset_m = [0.0, 0.0, 0.97]\ntype = \"free\"\n\n"),
            std::string::npos)
      << text;
}

TEST(BodyTemplateFile, ReadsAHandWrittenTemplate) {
  const fs::path folder = FreshTestFolder("BodyTemplateFile", "ReadsAHandWrittenTemplate");
  const fs::path path = folder / "leg.toml";
  WriteFileText(path, R"(
[template]
name = "leg"
marker_set = "leg markers"
height_m = 1
marker_radius_m = 0.005

[[joints]]
name = "Pelvis"
parent = ""
offset_m = [0, 0, 1]
type = "free"

[[joints]]
name = "Thigh"
parent = "Pelvis"
offset_m = [0.1, 0, 0]
type = "ball"
limits = { order = "zxy", min_deg = [-10, -20, -30], max_deg = [10, 20, 30] }

[[joints]]
name = "Shank"
parent = "Thigh"
offset_m = [0, 0, -0.45]
type = "hinge"
axis_a = [0, 0, -1]
limits = { min_deg = [0], max_deg = [140.5], enabled = false }

[[markers]]
name = "KNE"
joint = "Thigh"
offset_m = [0.05, 0, -0.45]
weight = 2

[[markers]]
name = "ANK"
joint = "Shank"
offset_m = [0.04, 0, -0.4]

[[capsules]]
joint = "Shank"
a_m = [0, 0, 0]
b_m = [0, 0, -0.4]
radius_m = 0.05
)");
  const core::BodyTemplate body = ReadBodyTemplateFile(path);
  EXPECT_EQ(body.name, "leg");
  EXPECT_EQ(body.marker_set.name, "leg markers");
  ASSERT_EQ(body.skeleton.JointCount(), 3);
  EXPECT_EQ(body.skeleton.joint(2).parent, 1);
  EXPECT_EQ(body.skeleton.joint(2).type, core::JointType::kHinge);
  EXPECT_EQ(body.skeleton.joint(2).axis_a, Eigen::Vector3d(0, 0, -1));
  EXPECT_FALSE(body.skeleton.joint(2).limits.enabled);
  EXPECT_DOUBLE_EQ(body.skeleton.joint(2).limits.max_rad[0], 140.5 * 3.141592653589793 / 180.0);
  EXPECT_EQ(body.skeleton.joint(2).limits.max_rad[1], 0.0);
  EXPECT_EQ(body.skeleton.joint(1).limits.order, core::EulerOrder::kZXY);
  EXPECT_TRUE(body.skeleton.joint(1).limits.enabled);
  EXPECT_FALSE(body.skeleton.joint(0).limits.enabled);
  ASSERT_EQ(body.marker_set.markers.size(), 2u);
  EXPECT_EQ(body.marker_set.markers[0].weight, 2.0);
  EXPECT_EQ(body.marker_set.markers[1].weight, 1.0);
  EXPECT_EQ(body.marker_set.markers[1].joint, 2);
  ASSERT_EQ(body.capsules.size(), 1u);
  EXPECT_EQ(body.capsules[0].joint, 2);
  ExpectIdentical(ParseBodyTemplateToml(FormatBodyTemplateToml(body), "again.toml"), body);
}

constexpr const char* kHeader = "[template]\nname = \"t\"\nheight_m = 1.7\nmarker_radius_m = 0.007\n";
constexpr const char* kRoot = "\n[[joints]]\nname = \"Root\"\nparent = \"\"\noffset_m = [0, 0, 1]\ntype = \"free\"\n";

std::string Joint(const std::string& name, const std::string& parent, const std::string& extra = "",
                  const std::string& type = "ball") {
  return "\n[[joints]]\nname = \"" + name + "\"\nparent = \"" + parent + "\"\noffset_m = [0, 0, 0.3]\ntype = \"" +
         type + "\"\n" + extra;
}

std::string Marker(const std::string& name, const std::string& joint, const std::string& extra = "") {
  return "\n[[markers]]\nname = \"" + name + "\"\njoint = \"" + joint + "\"\noffset_m = [0.05, 0, 0]\n" + extra;
}

// The problem of the FileError that reading `text` from a file throws, or
// "" when it reads.
std::string ReadError(const std::string& text) {
  const fs::path folder = FreshTestFolder("BodyTemplateFile", "ReadError");
  const fs::path path = folder / "body.toml";
  WriteFileText(path, text);
  try {
    ReadBodyTemplateFile(path);
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), path);
    EXPECT_EQ(std::string(error.what()).rfind(path.string() + ": ", 0), 0u) << error.what();
    return error.problem();
  }
  return "";
}

TEST(BodyTemplateFile, AWellFormedBaseReads) {
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot + Joint("Spine", "Root") + Marker("C7", "Spine")), "");
}

TEST(BodyTemplateFile, SyntaxErrorsUnknownKeysAndWrongTypes) {
  const std::string base = std::string(kRoot) + Joint("Spine", "Root");
  EXPECT_EQ(ReadError(std::string(kHeader) + base + "[[joints]\n").rfind("TOML syntax error at line", 0), 0u);
  EXPECT_EQ(ReadError(std::string(kHeader) + base + "\n[extra]\nx = 1\n"), "extra: unknown key");
  EXPECT_EQ(ReadError(std::string(kHeader) + "colour = \"red\"\n" + base), "template.colour: unknown key");
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot + Joint("Spine", "Root", "colour = 1\n")),
            "joints[1] (Spine) colour: unknown key");
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot + Joint("Spine", "Root") + Marker("C7", "Spine", "size = 1\n")),
            "markers[0] (C7) size: unknown key");
  EXPECT_EQ(ReadError(std::string(kHeader) + base + "\n[[capsules]]\njoint = \"Spine\"\na_m = [0, 0, 0]\n"
                                                    "b_m = [0, 0, 0.1]\nradius_m = 0.1\nlength = 2\n"),
            "capsules[0] length: unknown key");
  EXPECT_EQ(ReadError("[template]\nname = \"t\"\nheight_m = \"tall\"\nmarker_radius_m = 0.007\n" + base),
            "template.height_m: expected a number, found a string");
  EXPECT_EQ(ReadError(std::string(kHeader) + "\n[[joints]]\nname = \"Root\"\nparent = \"\"\noffset_m = \"up\"\n"
                                             "type = \"free\"\n"),
            "joints[0] (Root) offset_m: expected an array, found a string");
  EXPECT_EQ(ReadError(std::string(kHeader) + "\n[[joints]]\nname = \"Root\"\nparent = \"\"\noffset_m = [0, 1]\n"
                                             "type = \"free\"\n"),
            "joints[0] (Root) offset_m: expected 3 values, found 2");
  EXPECT_EQ(ReadError(std::string(kHeader) + "\n[[joints]]\nname = 3\n"),
            "joints[0] name: expected a string, found an integer");
  EXPECT_EQ(ReadError(std::string(kHeader) + "\n[joints]\nname = \"Root\"\n"),
            "joints: expected an array of tables ([[joints]]), found a table");
  EXPECT_EQ(ReadError(std::string(kHeader) + "joints = [1]\n"), "template.joints: unknown key");
  EXPECT_EQ(ReadError("joints = [1]\n" + std::string(kHeader)), "joints[0]: expected a table, found an integer");
  EXPECT_EQ(ReadError(base), "template: missing (expected a [template] table)");
  EXPECT_EQ(ReadError(kHeader), "joints: missing (expected [[joints]] tables)");
  EXPECT_EQ(ReadError(std::string(kHeader) + Joint("Root", "", "", "slider")),
            "joints[0] (Root) type: 'slider' is not free, ball, universal, hinge or fixed");
  const std::string bad_order = "limits = { order = \"XXY\", min_deg = [0, 0, 0], max_deg = [1, 1, 1] }\n";
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot + Joint("Spine", "Root", bad_order)),
            "joints[1] (Spine) limits.order: 'XXY' is not an Euler order (XYZ, ZXY, ...)");
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot + Joint("Spine", "Root", "limits = 3\n")),
            "joints[1] (Spine) limits: expected a table, found an integer");
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot +
                      Joint("Spine", "Root", "limits = { min_deg = [0, 0, 0], max_deg = [1, 1, 1], x = 1 }\n")),
            "joints[1] (Spine) limits.x: unknown key");
  EXPECT_EQ(ReadError(std::string(kHeader) + kRoot + Joint("Spine", "Root", "limits = { min_deg = [0, 0] }\n")),
            "joints[1] (Spine) limits.min_deg: expected 3 values, found 2");
}

TEST(BodyTemplateFile, FormatAndVersionAreChecked) {
  const std::string rest = "name = \"t\"\nheight_m = 1.7\nmarker_radius_m = 0.007\n" + std::string(kRoot);
  EXPECT_EQ(ReadError("[template]\nformat = \"opticap-body-template\"\nversion = 1\n" + rest), "");
  EXPECT_EQ(ReadError("[template]\nformat = \"opticap-rig\"\nversion = 1\n" + rest),
            "template.format: 'opticap-rig' is not opticap-body-template");
  EXPECT_EQ(ReadError("[template]\nformat = \"opticap-body-template\"\nversion = 2\n" + rest),
            "template.version: 2 is not supported (this opticap reads version 1)");
  EXPECT_EQ(ReadError("[template]\nformat = \"opticap-body-template\"\n" + rest), "template.version: missing");
  EXPECT_EQ(ReadError("[template]\nversion = 1\n" + rest), "template.version: given without format");
}

TEST(BodyTemplateFile, ParentsMustBeKnownAndComeFirst) {
  const std::string head = std::string(kHeader) + kRoot;
  EXPECT_EQ(ReadError(head + Joint("Spine", "Pelvis")),
            "joints[1] (Spine) parent: 'Pelvis' is no joint of the template");
  EXPECT_EQ(ReadError(head + Joint("Spine", "Spine")), "joints[1] (Spine) parent: 'Spine' is the joint itself");
  EXPECT_EQ(ReadError(head + Joint("Neck", "Spine") + Joint("Spine", "Root")),
            "joints[1] (Neck) parent: 'Spine' comes after its child (joints[2]); list parents first");
  // A cycle cannot be written without a parent after its child.
  EXPECT_EQ(ReadError(head + Joint("A", "B") + Joint("B", "A")),
            "joints[1] (A) parent: 'B' comes after its child (joints[2]); list parents first");
  EXPECT_EQ(ReadError(std::string(kHeader) + Joint("A", "B") + Joint("B", "A")),
            "joints[0] (A) parent: 'B' comes after its child (joints[1]); list parents first");
  EXPECT_EQ(ReadError(head + Joint("Other", "")),
            "joints[1] (Other) parent: is empty, but only the first joint may be the root");
  EXPECT_EQ(ReadError(std::string(kHeader) + "\n[[joints]]\nname = \"Root\"\noffset_m = [0, 0, 1]\ntype = \"free\"\n"),
            "joints[0] (Root) parent: missing");
}

TEST(BodyTemplateFile, NamesMustBeUniqueAndMarkersOnKnownJoints) {
  const std::string head = std::string(kHeader) + kRoot + Joint("Spine", "Root");
  EXPECT_EQ(ReadError(head + Joint("Spine", "Root")),
            "joints[2] name: 'Spine' (line 19) is the name of joints[1] (line 13) too");
  EXPECT_EQ(ReadError(head + Joint("", "Root")), "joints[2] name: is empty");
  EXPECT_EQ(ReadError(head + Marker("C7", "Spine") + Marker("C7", "Root")),
            "markers[1] (C7) name: 'C7' (line 24) is the name of markers[0] (line 19) too");
  EXPECT_EQ(ReadError(head + Marker("C7", "Neck")), "markers[0] (C7) joint: 'Neck' is no joint of the template");
  EXPECT_EQ(ReadError(head + "\n[[capsules]]\njoint = \"Neck\"\na_m = [0, 0, 0]\nb_m = [0, 0, 0.1]\nradius_m = 0.1\n"),
            "capsules[0] joint: 'Neck' is no joint of the template");
  EXPECT_EQ(ReadError(head + Marker("C\\u00017", "Spine")), "markers[0] name: 'C?7' holds a control character");
}

TEST(BodyTemplateFile, NumbersMustBeFiniteAndPlausible) {
  const std::string head = std::string(kHeader) + kRoot;
  const std::string joint_s = "\n[[joints]]\nname = \"S\"\nparent = \"Root\"\ntype = \"ball\"\n";
  EXPECT_EQ(ReadError(head + joint_s + "offset_m = [nan, 0, 0]\n"),
            "joints[1] (S) offset_m[0]: is not finite");
  EXPECT_EQ(ReadError(head + joint_s + "offset_m = [0, 20, 0]\n"),
            "joints[1] (S) offset_m: a coordinate is beyond 10.0 m");
  EXPECT_EQ(ReadError("[template]\nname = \"t\"\nheight_m = 0\nmarker_radius_m = 0.007\n" + std::string(kRoot)),
            "template.height_m: 0.0 is outside (0.0, 10.0]");
  EXPECT_EQ(ReadError("[template]\nname = \"t\"\nheight_m = inf\nmarker_radius_m = 0.007\n" + std::string(kRoot)),
            "template.height_m: is not finite");
  EXPECT_EQ(ReadError("[template]\nname = \"t\"\nheight_m = 1.7\nmarker_radius_m = 0.5\n" + std::string(kRoot)),
            "template.marker_radius_m: 0.5 is outside [0.0, 0.1]");
  EXPECT_EQ(ReadError(head + Marker("M", "Root", "weight = -1\n")),
            "markers[0] (M) weight: -1.0 is outside [0.0, 1e+06]");
  EXPECT_EQ(ReadError(head + "\n[[capsules]]\njoint = \"Root\"\na_m = [0, 0, 0]\nb_m = [0, 0, 0.1]\nradius_m = 0\n"),
            "capsules[0] radius_m: 0.0 is outside (0.0, 10.0]");
  EXPECT_EQ(ReadError(head + Joint("S", "Root", "limits = { min_deg = [0, 0, -720], max_deg = [1, 1, 1] }\n")),
            "joints[1] (S) limits.min_deg[2]: -720.0 is outside [-360.0, 360.0] degrees");
  EXPECT_EQ(ReadError(head + Joint("S", "Root", "limits = { min_deg = [0, 5, 0], max_deg = [1, 1, 1] }\n")),
            "joints[1] (S) limits.min_deg[1]: is greater than max_deg[1]");
}

TEST(BodyTemplateFile, AxesMustBeUnitAndUsable) {
  const std::string head = std::string(kHeader) + kRoot;
  EXPECT_EQ(ReadError(head + Joint("K", "Root", "axis_a = [2, 0, 0]\n", "hinge")),
            "joints[1] (K) axis_a: is not a unit vector (length 2.0); write it normalised");
  EXPECT_EQ(ReadError(head + Joint("K", "Root", "axis_a = [0, 0, 0]\n", "hinge")),
            "joints[1] (K) axis_a: is zero (an axis needs a direction)");
  EXPECT_EQ(ReadError(head + Joint("K", "Root", "", "hinge")), "joints[1] (K) axis_a: missing");
  EXPECT_EQ(ReadError(head + Joint("W", "Root", "axis_a = [1, 0, 0]\n", "universal")), "joints[1] (W) axis_b: missing");
  EXPECT_EQ(ReadError(head + Joint("W", "Root", "axis_a = [1, 0, 0]\naxis_b = [-1, 0, 0]\n", "universal")),
            "body template 't': joint 'W' axis_a and axis_b are parallel (a universal joint needs two directions)");
  EXPECT_EQ(ReadError(head + Joint("B", "Root", "axis_b = [0, 0.6, 0.8]\n")), "");  // unused by a ball joint, kept
}

TEST(BodyTemplateFile, MissingFilesAndFolders) {
  const fs::path folder = FreshTestFolder("BodyTemplateFile", "MissingFilesAndFolders");
  try {
    ReadBodyTemplateFile(folder / "none.toml");
    FAIL() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.problem(), "no such file");
  }
  try {
    ReadBodyTemplateFile(folder);
    FAIL() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.problem(), "is a folder, not a body template file");
  }
}

TEST(BodyTemplateFile, WritingRefusesWhatCouldNotBeRead) {
  const fs::path folder = FreshTestFolder("BodyTemplateFile", "WritingRefusesWhatCouldNotBeRead");
  core::BodyTemplate body = core::MakeCmu41Template();
  body.marker_set.markers[0].offset_in_joint.x() = 25.0;
  EXPECT_THROW(FormatBodyTemplateToml(body), core::Error);
  try {
    WriteBodyTemplateFile(body, folder / "far.toml");
    FAIL() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_NE(error.problem().find("markers[0] (LFWT) offset_m: a coordinate is beyond 10.0 m"), std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(fs::exists(folder / "far.toml"));
  body = core::MakeCmu41Template();
  body.capsules[0].joint = 99;
  EXPECT_THROW(FormatBodyTemplateToml(body), core::Error);
}

TEST(LoadBodyTemplate, TakesABuiltInNameOrAFile) {
  const fs::path folder = FreshTestFolder("LoadBodyTemplate", "TakesABuiltInNameOrAFile");
  EXPECT_EQ(LoadBodyTemplate("cmu41").name, "cmu41");
  EXPECT_EQ(LoadBodyTemplate("hdm05").marker_set.markers.front().name, "LFHD");
  core::BodyTemplate body = core::MakeCmu41Template({1.9});
  body.name = "tall";
  body.marker_set.name = "tall";
  const fs::path path = folder / "tall.toml";
  WriteBodyTemplateFile(body, path);
  ExpectIdentical(LoadBodyTemplate(path.string()), body);
  try {
    LoadBodyTemplate("vicon");
    FAIL() << "no error";
  } catch (const core::FileError& error) {
    FAIL() << "a file error for a name: " << error.what();
  } catch (const core::Error& error) {
    EXPECT_EQ(std::string(error.what()), "'vicon' is neither a built-in body template (cmu41, hdm05, generic) nor a file");
  }
  EXPECT_THROW(LoadBodyTemplate((folder / "missing.toml").string()), core::FileError);
}

// The labels of the real takes, without their subject prefix and without
// the unlabelled points ("*0") HDM05 keeps before them.
std::vector<std::string> TakeLabels(const fs::path& path) {
  std::vector<std::string> labels;
  for (const std::string& label : ReadC3d(path).PointLabels()) {
    if (!label.empty() && label[0] != '*') labels.emplace_back(core::WithoutSubjectPrefix(label));
  }
  return labels;
}

TEST(BodyTemplateFile, BuiltInLabelsAreThoseOfTheRealTakes) {
  const fs::path folder = testing::RealC3dFolder();
  for (const auto& [file, name] : {std::pair{"85_02.c3d", "cmu41"}, std::pair{"HDM_bd_05-01_01_120.c3d", "hdm05"},
                                   std::pair{"HDM_mm_01-02_03_120.c3d", "hdm05"}}) {
    SCOPED_TRACE(file);
    const fs::path path = folder / file;
    if (!fs::exists(path)) GTEST_SKIP() << "real test data missing: " << path << " (set OPTICAP_SHARED_DATA_DIR)";
    const core::BodyTemplate body = core::BuiltInBodyTemplate(name);
    const std::vector<std::string> labels = TakeLabels(path);
    ASSERT_EQ(labels.size(), body.marker_set.markers.size());
    for (std::size_t i = 0; i < labels.size(); ++i) EXPECT_EQ(labels[i], body.marker_set.markers[i].name);
  }
}

}  // namespace
}  // namespace opticap::io
