#pragma once
// The body template file: one core::BodyTemplate (skeleton, marker set,
// body capsules) as TOML, described in docs/formats.md ("Body template
// file"). Lengths in metres, limits in degrees, every offset in the frame of
// the joint it hangs from, in the T-pose.
//
//   [template]
//   format = "opticap-body-template"   # optional; version with it
//   version = 1
//   name = "cmu41"
//   height_m = 1.75
//   marker_radius_m = 0.007
//
//   [[joints]]                          # parents first; one root, first
//   name = "Hips"
//   parent = ""
//   offset_m = [0.0, 0.0, 0.97]
//   type = "free"                       # free, ball, universal, hinge, fixed
//
//   [[joints]]
//   name = "LeftLeg"
//   parent = "LeftUpLeg"
//   offset_m = [0.0, 0.0, -0.415]
//   type = "hinge"
//   axis_a = [1.0, 0.0, 0.0]            # hinge and universal; axis_b universal
//   limits = { order = "XYZ", min_deg = [0.0, 0.0, 0.0], max_deg = [150.0, 0.0, 0.0] }
//
//   [[markers]]
//   name = "LKNE"
//   joint = "LeftUpLeg"
//   offset_m = [0.0777, 0.0, -0.405]
//   weight = 1.0                        # optional
//
//   [[capsules]]                        # optional: the body's shape
//   joint = "LeftUpLeg"
//   a_m = [0.0, 0.0, -0.035]
//   b_m = [0.0, 0.0, -0.375]
//   radius_m = 0.07
//
// Unknown tables and keys are rejected: a misspelt key would otherwise leave
// a default in place without a word.

#include <filesystem>
#include <string>
#include <string_view>

#include "opticap/core/body_template.h"

namespace opticap::io {

// Reads a body template file. Throws core::FileError "<path>: <problem>",
// the problem naming the table and the key ("joints[3] (LeftLeg) axis_a:
// ..."), when the file is missing, not TOML or too large; a key is unknown,
// missing or of the wrong type; a parent is unknown, the joint itself or
// listed after its child (so no cycle can be written); a joint or marker
// name repeats; a marker or capsule is on an unknown joint; a number is not
// finite or out of its range (lengths within 10 m, angles within ±360°,
// min ≤ max); an axis is not a unit vector; or the template fails
// core::BodyTemplate::Check.
core::BodyTemplate ReadBodyTemplateFile(const std::filesystem::path& path);

// ReadBodyTemplateFile on text in memory; `path` only names the source in
// errors.
core::BodyTemplate ParseBodyTemplateToml(std::string_view text, const std::filesystem::path& path);

// The TOML text WriteBodyTemplateFile writes. Numbers are written so that
// they read back to the same doubles (limits as the degree values whose
// conversion gives the same radians), so reading the text gives the template
// back bit for bit. Throws core::Error when the template fails Check or
// holds what the reader would reject.
std::string FormatBodyTemplateToml(const core::BodyTemplate& body);

// Writes FormatBodyTemplateToml(body) to `path` through a temporary file
// renamed into place. Errors: core::FileError naming `path`.
void WriteBodyTemplateFile(const core::BodyTemplate& body, const std::filesystem::path& path);

// A built-in template (core::BuiltInBodyTemplateNames, at its default size)
// when `name_or_path` is one of their names, else the body template file at
// that path: what the command line's --markerset and --skeleton take.
// Throws core::Error naming the built-in templates when `name_or_path` is
// neither a built-in name nor an existing file nor a path ending in .toml,
// and core::FileError as ReadBodyTemplateFile.
core::BodyTemplate LoadBodyTemplate(std::string_view name_or_path);

}  // namespace opticap::io
