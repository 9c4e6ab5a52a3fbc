// `opticap convert IN OUT [options]`: the conversion is chosen from the two
// file extensions.

#include <iostream>

#include "command_line.h"
#include "commands.h"
#include "file_kind.h"
#include "opticap/core/error.h"
#include "opticap/io/bvh_joint_csv.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_summary.h"
#include "opticap/io/bvh_writer.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_writer.h"
#include "opticap/io/marker_csv.h"
#include "opticap/io/trc_writer.h"
#include "warnings.h"

namespace opticap::cli {
namespace {

// Options of a bvh→bvh re-export.
struct BvhExportOptions {
  std::optional<core::EulerOrder> order;  // unset: keep each joint's order
  double scale = 1.0;                     // output lengths = input lengths × scale
  io::BvhUpAxis input_up = io::BvhUpAxis::kY;
  std::optional<io::BvhUpAxis> output_up;  // unset: as the input

  static BvhExportOptions Parse(const CommandLine& command_line) {
    BvhExportOptions options;
    if (const auto text = command_line.Value("--order")) {
      options.order = core::ParseEulerOrder(*text);
      if (!options.order) throw UsageError("convert: --order must be one of XYZ XZY YXZ YZX ZXY ZYX, got '" + *text + "'");
    }
    if (const auto scale = command_line.Number("--scale")) {
      if (!(*scale > 0.0)) throw UsageError("convert: --scale must be a positive number");
      options.scale = *scale;
    }
    const auto parse_up = [](const std::string& flag, const std::string& text) {
      const auto axis = io::ParseBvhUpAxis(text);
      if (!axis) throw UsageError("convert: " + flag + " must be y or z, got '" + text + "'");
      return *axis;
    };
    if (const auto text = command_line.Value("--input-up")) options.input_up = parse_up("--input-up", *text);
    if (const auto text = command_line.Value("--up")) options.output_up = parse_up("--up", *text);
    return options;
  }
};

void ConvertBvhToBvh(const std::filesystem::path& in, const std::filesystem::path& out,
                     const BvhExportOptions& options) {
  const io::BvhFile file = io::ReadBvh(in);
  // Into opticap's world with the file's own length unit (scale 1), then out
  // with the requested scale, order and up axis.
  const io::BvhMotion motion = io::MotionFromBvh(file, {1.0, options.input_up});
  io::BvhWriteOptions write;
  write.file_units_per_metre = options.scale;
  write.up_axis = options.output_up.value_or(options.input_up);
  if (options.order) {
    write.rotation_order = *options.order;
  } else {
    write.rotation_order = core::EulerOrder::kZXY;
    write.joint_rotation_orders = motion.rotation_orders;
  }
  io::WriteBvh(out, motion.skeleton, motion.motion, write);
}

void ConvertC3d(const std::filesystem::path& in, const std::filesystem::path& out, FileKind out_kind,
                const CommandLine& command_line) {
  if (out_kind != FileKind::kCsv && out_kind != FileKind::kTrc && out_kind != FileKind::kC3d) {
    throw UsageError("convert: cannot convert .c3d to '" + out.extension().string() + "' (use .csv, .trc or .c3d)");
  }
  io::C3dWriteOptions c3d_options;
  if (command_line.Has("--integer")) c3d_options.storage = io::C3dStorage::kInteger;
  if (const auto scale = command_line.Number("--point-scale")) c3d_options.point_scale = *scale;
  c3d_options.Check();

  const io::C3dFile file = io::ReadC3d(in);
  for (const io::C3dWarning& warning : file.warnings) PrintWarning(in, warning.message);
  switch (out_kind) {
    case FileKind::kCsv: io::WriteMarkerCsv(file, out); return;
    case FileKind::kTrc: io::WriteTrc(file, out); return;
    case FileKind::kC3d: io::WriteC3d(file, out, c3d_options); return;
    default: return;  // refused above
  }
}

// Options that belong to one kind of conversion are refused for the others.
void RejectOptions(const CommandLine& command_line, std::initializer_list<const char*> flags, std::string_view what) {
  for (const char* flag : flags) {
    if (command_line.Has(flag)) throw UsageError(std::string("convert: ") + flag + " applies only to " + std::string(what));
  }
}

}  // namespace

int RunConvert(const std::vector<std::string>& args) {
  const CommandLine command_line("convert", args, {"--order", "--scale", "--up", "--input-up", "--point-scale"},
                                 {"--integer"});
  command_line.ExpectPositional(2, "IN and OUT");
  const std::filesystem::path in = command_line.Positional()[0];
  const std::filesystem::path out = command_line.Positional()[1];
  const FileKind in_kind = FileKindOf(in);
  const FileKind out_kind = FileKindOf(out);

  if (in_kind != FileKind::kBvh || out_kind != FileKind::kBvh) {
    RejectOptions(command_line, {"--order", "--scale", "--up", "--input-up"}, "bvh→bvh");
  }
  if (in_kind != FileKind::kC3d || out_kind != FileKind::kC3d) {
    RejectOptions(command_line, {"--integer", "--point-scale"}, "c3d→c3d");
  }
  if (in_kind == FileKind::kC3d) {
    ConvertC3d(in, out, out_kind, command_line);
    return 0;
  }
  if (in_kind == FileKind::kBvh && out_kind == FileKind::kCsv) {
    io::WriteBvhJointPositionsCsv(io::ReadBvh(in), out);
    return 0;
  }
  if (in_kind == FileKind::kBvh && out_kind == FileKind::kBvh) {
    ConvertBvhToBvh(in, out, BvhExportOptions::Parse(command_line));
    return 0;
  }
  throw UsageError("convert: cannot convert '" + in.extension().string() + "' to '" + out.extension().string() +
                   "' (c3d→csv|trc|c3d, bvh→csv|bvh)");
}

}  // namespace opticap::cli
