// `opticap solve TAKE.c3d --skeleton NAME|FILE [--subject SUBJECT.toml |
// --calibrate-frames A:B[,C:D…] [--calibrate-iterations N] [--save-subject SUBJECT.toml]]
// --out TAKE.bvh
// [--report FILE.json] [--fill-gaps N] [--filter-hz F] [--smooth W] [--height M]
// [--threads N] [--euler ORDER] [--units m|cm|mm|in|NUMBER] [--up y|z]`:
// labelled marker trajectories, gaps filled and low-pass filtered if asked
// (triangulate/gap_filling.h, triangulate/trajectory_filter.h), to joint
// rotations (solve/take_solver.h), with the subject calibrated
// (solve/subject_calibration.h) or read from a subject file, written as BVH.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_line.h"
#include "commands.h"
#include "gap_fill_report.h"
#include "opticap/core/body_template.h"
#include "opticap/core/error.h"
#include "opticap/core/euler.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/body_template_file.h"
#include "opticap/io/bvh_units.h"
#include "opticap/io/bvh_up_axis.h"
#include "opticap/io/bvh_writer.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/solve/ik_options.h"
#include "opticap/solve/marker_binding.h"
#include "opticap/solve/skeleton_model.h"
#include "opticap/solve/subject_calibration.h"
#include "opticap/solve/take_solver.h"
#include "opticap/triangulate/gap_filling.h"
#include "opticap/triangulate/trajectory_filter.h"
#include "warnings.h"

namespace opticap::cli {
namespace {

namespace fs = std::filesystem;

// Added to the error of a take whose labels the template does not know.
constexpr const char* kLabelHint = "label it first: opticap reconstruct ... --markerset ";
constexpr long long kMaxThreads = 1024;
constexpr std::size_t kWorstMarkersShown = 3;
constexpr long long kMaxGapFrames = 100000;
constexpr long long kMaxCalibrationIterations = 100000;
// --smooth beyond this holds every joint still.
constexpr double kMaxSmoothMmPerDeg = 1000.0;

constexpr const char* kSolveHelp =
    "usage: opticap solve TAKE.c3d --skeleton NAME|FILE --out TAKE.bvh [--report FILE.json]\n"
    "                     [--subject SUBJECT.toml | --calibrate-frames A:B[,C:D...] [--calibrate-iterations N]\n"
    "                      [--save-subject SUBJECT.toml]]\n"
    "                     [--fill-gaps N] [--filter-hz F] [--smooth W] [--height M] [--threads N]\n"
    "                     [--euler ORDER] [--units m|cm|mm|in|NUMBER] [--up y|z]\n"
    "\n"
    "Solves a labelled take (`opticap reconstruct ... --markerset NAME`) into the\n"
    "joint rotations of a skeleton: per-frame inverse kinematics of the template's\n"
    "markers, warm-started frame to frame (docs/solve.md). Frames with too few\n"
    "markers are interpolated between their solved neighbours, counted below and\n"
    "flagged in the report. Writes the motion as BVH at the take's rate.\n"
    "\n"
    "  TAKE.c3d                the labelled take\n"
    "  --skeleton NAME|FILE    the body template: a built-in (cmu41, hdm05, generic)\n"
    "                          or a template file (docs/formats.md)\n"
    "  --out TAKE.bvh          the motion to write\n"
    "  --report FILE.json      the summary, every marker and every frame as JSON\n"
    "  --calibrate-frames A:B  calibrate the subject (bone lengths, marker offsets)\n"
    "                          on frames A to B of the take (C3D numbering; 'all'\n"
    "                          for every frame): a range of motion and/or standing;\n"
    "                          A:A is a static frame, always used; several ranges\n"
    "                          join with commas (1:1,200:900)\n"
    "  --calibrate-iterations N  the calibration's limit of solver iterations\n"
    "                          (default 1000); a calibration stopped at it warns\n"
    "  --save-subject FILE     write that calibration as a subject file\n"
    "  --subject FILE          solve with a subject file saved before (a body\n"
    "                          template calibrated from --skeleton)\n"
    "  --fill-gaps N           first fill gaps of up to N frames in each marker's\n"
    "                          trajectory, from its segment's markers or a spline\n"
    "                          (default 0: none; reconstruct fills them already)\n"
    "  --filter-hz F           then low-pass the trajectories at F Hz (zero-phase\n"
    "                          Butterworth; default 0: off). Residuals are then\n"
    "                          measured from the filtered markers.\n"
    "  --smooth W              after solving, smooth the motion over the whole take\n"
    "                          (forward and backward, no lag): a joint turning 1 deg\n"
    "                          from one frame to the next costs what a marker W mm\n"
    "                          off costs. Averages away the jitter of joints the\n"
    "                          markers fix poorly; rounds off sharp motion. Try 0.6\n"
    "                          (default 0: off).\n"
    "  --height M              a built-in skeleton's standing height in metres\n"
    "                          (default 1.75; 1.0 to 2.3)\n"
    "  --threads N             solver threads (default 0: one per core)\n"
    "  --euler ORDER           BVH rotation order: XYZ XZY YXZ YZX ZXY ZYX (default ZXY)\n"
    "  --units U               BVH length unit: m, cm, mm, in, or file units per metre\n"
    "                          (default cm)\n"
    "  --up y|z                BVH up axis (default y)\n";

// What the command line asks for, parsed and checked.
struct SolveCommandOptions {
  fs::path take_path;
  std::string skeleton;  // a built-in name or a template file
  fs::path out_path;
  std::optional<fs::path> report_path;
  std::optional<double> height_m;  // built-in skeletons only
  std::optional<fs::path> subject_path;
  // --calibrate-frames: C3D frame numbers, inclusive (first, last); empty
  // for "all".
  bool calibrate = false;
  std::vector<std::pair<int, int>> calibrate_ranges;
  int calibrate_iterations = solve::SubjectCalibrationOptions{}.max_iterations;
  std::optional<fs::path> save_subject_path;
  triangulate::GapFillOptions gap_filling;
  triangulate::TrajectoryFilterOptions filter;
  solve::IkOptions ik;
  io::BvhWriteOptions bvh;

  static SolveCommandOptions Parse(const CommandLine& command_line) {
    command_line.ExpectPositional(1, "one take TAKE.c3d");
    SolveCommandOptions options;
    options.take_path = command_line.Positional()[0];
    const auto skeleton = command_line.Value("--skeleton");
    const auto out = command_line.Value("--out");
    if (!skeleton || !out) throw UsageError("solve: --skeleton NAME|FILE and --out TAKE.bvh are required");
    options.skeleton = *skeleton;
    options.out_path = *out;
    if (const auto report = command_line.Value("--report")) options.report_path = *report;
    if (const auto subject = command_line.Value("--subject")) options.subject_path = *subject;
    if (const auto frames = command_line.Value("--calibrate-frames")) {
      options.calibrate = true;
      if (*frames != "all") options.calibrate_ranges = ParseFrameRanges(*frames);
    }
    if (const auto iterations = command_line.Integer("--calibrate-iterations")) {
      if (!options.calibrate) throw UsageError("solve: --calibrate-iterations needs --calibrate-frames");
      if (*iterations < 1 || *iterations > kMaxCalibrationIterations) {
        throw UsageError("solve: --calibrate-iterations must be in 1.." + std::to_string(kMaxCalibrationIterations));
      }
      options.calibrate_iterations = static_cast<int>(*iterations);
    }
    if (const auto save = command_line.Value("--save-subject")) {
      if (!options.calibrate) throw UsageError("solve: --save-subject needs --calibrate-frames");
      options.save_subject_path = *save;
    }
    if (options.subject_path && options.calibrate) {
      throw UsageError("solve: --subject and --calibrate-frames exclude each other");
    }
    options.gap_filling.max_gap_frames = 0;
    if (const auto fill = command_line.Integer("--fill-gaps")) {
      if (*fill < 0 || *fill > kMaxGapFrames) {
        throw UsageError("solve: --fill-gaps must be in 0.." + std::to_string(kMaxGapFrames));
      }
      options.gap_filling.max_gap_frames = static_cast<int>(*fill);
    }
    if (const auto hz = command_line.Number("--filter-hz")) {
      if (*hz < 0.0) throw UsageError("solve: --filter-hz must be 0 (off) or a positive frequency");
      options.filter.cutoff_hz = *hz;  // checked against the take's rate once it is read
    }
    if (const auto smooth = command_line.Number("--smooth")) {
      if (*smooth < 0.0 || *smooth > kMaxSmoothMmPerDeg) {
        throw UsageError("solve: --smooth must be 0 (off) to " + std::to_string(static_cast<int>(kMaxSmoothMmPerDeg)) +
                         " mm per degree");
      }
      options.ik.smoothing_m_per_rad = *smooth / 1000.0 * 180.0 / std::numbers::pi;
    }
    if (const auto height = command_line.Number("--height")) {
      if (!IsBuiltIn(options.skeleton)) throw UsageError("solve: --height applies to built-in skeletons only");
      core::BodyTemplateOptions size;
      size.height_m = *height;
      try {
        size.Check();
      } catch (const core::Error& error) {
        throw UsageError(std::string("solve: --height: ") + error.what());
      }
      options.height_m = *height;
    }
    if (const auto threads = command_line.Integer("--threads")) {
      if (*threads < 0 || *threads > kMaxThreads) {
        throw UsageError("solve: --threads must be in 0.." + std::to_string(kMaxThreads) + " (0: one per core)");
      }
      options.ik.threads = static_cast<int>(*threads);
    } else {
      options.ik.threads = 0;
    }
    if (const auto text = command_line.Value("--euler")) {
      const auto order = core::ParseEulerOrder(*text);
      if (!order) throw UsageError("solve: --euler must be one of XYZ XZY YXZ YZX ZXY ZYX, got '" + *text + "'");
      options.bvh.rotation_order = *order;
    }
    if (const auto text = command_line.Value("--units")) {
      const auto units = io::ParseBvhUnits(*text);
      if (!units) throw UsageError("solve: --units must be m, cm, mm, in or a positive number, got '" + *text + "'");
      options.bvh.file_units_per_metre = *units;
    }
    if (const auto text = command_line.Value("--up")) {
      const auto axis = io::ParseBvhUpAxis(*text);
      if (!axis) throw UsageError("solve: --up must be y or z, got '" + *text + "'");
      options.bvh.up_axis = *axis;
    }
    options.ik.Check();
    options.bvh.Check();
    return options;
  }

  // "A:B[,C:D…]", each A <= B, all at least 1.
  static std::vector<std::pair<int, int>> ParseFrameRanges(const std::string& text) {
    const auto bad = [&text]() {
      return UsageError(
          "solve: --calibrate-frames must be A:B (frame numbers from 1, A <= B; A:A for a static frame), several "
          "of them joined by commas, or all, got '" +
          text + "'");
    };
    const auto number = [&bad](const std::string& part) {
      std::size_t used = 0;
      long long value = 0;
      try {
        value = std::stoll(part, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != part.size() || value < 1 || value > 1000000000) throw bad();
      return static_cast<int>(value);
    };
    std::vector<std::pair<int, int>> ranges;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = text.find(',', start);
      const std::string range = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const std::size_t colon = range.find(':');
      if (colon == std::string::npos) throw bad();
      ranges.emplace_back(number(range.substr(0, colon)), number(range.substr(colon + 1)));
      if (ranges.back().first > ranges.back().second) throw bad();
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return ranges;
  }

  static bool IsBuiltIn(std::string_view name) {
    const auto& names = core::BuiltInBodyTemplateNames();
    return std::find(names.begin(), names.end(), name) != names.end();
  }
};

core::BodyTemplate LoadSkeleton(const SolveCommandOptions& options) {
  if (options.height_m) {
    core::BodyTemplateOptions size;
    size.height_m = *options.height_m;
    return core::BuiltInBodyTemplate(options.skeleton, size);
  }
  return io::LoadBodyTemplate(options.skeleton);
}

// The subject the take is solved with: the template as it is, a subject
// file, or the template calibrated on a range of the take.
struct Subject {
  core::BodyTemplate body;
  std::optional<solve::SubjectCalibrationReport> calibration;
};

Subject MakeSubject(const SolveCommandOptions& options, const core::BodyTemplate& body,
                    const core::MarkerTrajectories& take) {
  if (options.subject_path) {
    core::BodyTemplate subject = io::ReadBodyTemplateFile(*options.subject_path);
    if (subject.name != body.name) {
      throw core::FileError(*options.subject_path, "is a subject of '" + subject.name + "', not of --skeleton " +
                                                       options.skeleton + " ('" + body.name + "')");
    }
    return {std::move(subject), std::nullopt};
  }
  if (!options.calibrate) return {body, std::nullopt};
  std::vector<solve::FrameRange> ranges;
  for (const auto& [first, last] : options.calibrate_ranges) {
    ranges.push_back({first - take.FirstFrame(), last - take.FirstFrame()});
    if (ranges.back().first < 0 || ranges.back().last >= take.FrameCount()) {
      throw core::FileError(options.take_path, "has frames " + std::to_string(take.FirstFrame()) + " to " +
                                                   std::to_string(take.FirstFrame() + take.FrameCount() - 1) +
                                                   "; --calibrate-frames asks for " + std::to_string(first) + ":" +
                                                   std::to_string(last));
    }
  }
  if (ranges.empty()) ranges.push_back({0, take.FrameCount() - 1});
  solve::SubjectCalibrationOptions calibration_options;
  calibration_options.ik = options.ik;
  calibration_options.max_iterations = options.calibrate_iterations;
  if (::isatty(STDERR_FILENO) != 0) std::fprintf(stderr, "solve: calibrating the subject...\n");
  solve::SubjectCalibration calibration;
  try {
    calibration = solve::CalibrateSubject(body, take, ranges, calibration_options);
  } catch (const core::Error& error) {
    throw core::FileError(options.take_path, error.what());
  }
  if (options.save_subject_path) io::WriteBodyTemplateFile(calibration.subject, *options.save_subject_path);
  return {std::move(calibration.subject), std::move(calibration.report)};
}

// What was done to the take before solving it.
struct TakePreparation {
  std::optional<triangulate::GapFillReport> gap_filling;
  std::optional<triangulate::TrajectoryFilterReport> filter;
};

// Fills the take's gaps (each marker from the markers the template attaches
// to its joint, or a spline), then low-pass filters it, as the options ask.
TakePreparation PrepareTake(const SolveCommandOptions& options, const solve::SkeletonModel& model,
                            const solve::MarkerBinding& binding, core::MarkerTrajectories& take) {
  TakePreparation preparation;
  if (options.gap_filling.max_gap_frames > 0) {
    preparation.gap_filling =
        triangulate::FillGaps(take, solve::TrajectoriesBySegment(model, binding), options.gap_filling);
    PrintGapFillSummary(*preparation.gap_filling, options.gap_filling.max_gap_frames);
  }
  if (options.filter.cutoff_hz > 0.0) {
    try {
      preparation.filter = triangulate::LowPassFilterTrajectories(take, options.filter);
    } catch (const core::Error& error) {
      throw core::FileError(options.take_path, std::string("--filter-hz: ") + error.what());
    }
    const triangulate::TrajectoryFilterReport& report = *preparation.filter;
    std::printf("filtered:       at %g Hz, %lld samples in %lld runs", options.filter.cutoff_hz,
                static_cast<long long>(report.samples_filtered), static_cast<long long>(report.runs_filtered));
    if (report.runs_too_short > 0) {
      std::printf("; %lld runs shorter than %d samples left as measured", static_cast<long long>(report.runs_too_short),
                  options.filter.min_run_samples);
    }
    std::printf("\n");
  }
  return preparation;
}

// Adds "gap_filling" and "filter" to a report, where they were done.
void AddPreparationJson(const SolveCommandOptions& options, const TakePreparation& preparation,
                        nlohmann::ordered_json& out) {
  if (preparation.gap_filling) {
    out["gap_filling"] = GapFillReportJson(*preparation.gap_filling);
    out["gap_filling"]["max_gap_frames"] = options.gap_filling.max_gap_frames;
  }
  if (preparation.filter) {
    out["filter"] = {{"cutoff_hz", options.filter.cutoff_hz},
                     {"runs_filtered", preparation.filter->runs_filtered},
                     {"runs_too_short", preparation.filter->runs_too_short},
                     {"samples_filtered", preparation.filter->samples_filtered}};
  }
}

// `first_frame`: the take's first C3D frame number, to number the frames by.
nlohmann::ordered_json CalibrationJson(const solve::SubjectCalibrationReport& report, int first_frame) {
  nlohmann::ordered_json bones = nlohmann::ordered_json::array();
  for (const solve::BoneLengthChange& bone : report.bones) {
    bones.push_back({{"joint", bone.joint}, {"template_mm", bone.template_m * 1000.0},
                     {"subject_mm", bone.subject_m * 1000.0}, {"at_range_end", bone.at_range_end}});
  }
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (const solve::MarkerOffsetChange& marker : report.markers) {
    markers.push_back({{"name", marker.marker}, {"moved_mm", marker.moved_m * 1000.0}});
  }
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (int frame : report.frames) frames.push_back(first_frame + frame);
  return {{"frames_used", report.frames_used},     {"frames", std::move(frames)}, {"scale", report.scale},
          {"rms_before_mm", report.rms_before_m * 1000.0}, {"rms_after_mm", report.rms_after_m * 1000.0},
          {"max_after_mm", report.max_after_m * 1000.0},   {"iterations", report.iterations},
          {"converged", report.converged},         {"time_s", report.seconds},
          {"bones", std::move(bones)},
          {"markers", std::move(markers)}};
}

core::MarkerTrajectories ReadTake(const fs::path& path) {
  const io::C3dFile file = io::ReadC3d(path);
  for (const io::C3dWarning& warning : file.warnings) PrintWarning(path, warning.message);
  std::vector<io::C3dWarning> warnings;
  core::MarkerTrajectories take;
  try {
    take = io::TrajectoriesFromC3d(file, {}, &warnings);
  } catch (const core::FileError&) {
    throw;
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  for (const io::C3dWarning& warning : warnings) PrintWarning(path, warning.message);
  if (take.FrameCount() == 0) throw core::FileError(path, "holds no frames");
  if (!(take.RateHz() > 0.0)) throw core::FileError(path, "has no point rate (POINT:RATE), which the BVH needs");
  return take;
}

// "1-3, 7, 10-12": the frames (C3D numbering) of a sorted list, as ranges.
std::string FrameRanges(const std::vector<int>& frames) {
  constexpr std::size_t kShown = 8;
  std::string text;
  std::size_t ranges = 0;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (ranges == kShown) {
      text += ", ...";
      break;
    }
    if (ranges > 0) text += ", ";
    text += std::to_string(frames[i]);
    if (j > i) {
      text += '-';
      text += std::to_string(frames[j]);
    }
    ++ranges;
    i = j + 1;
  }
  return text;
}

// "1 frame", "60 frames".
std::string Counted(int count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

std::string Joined(const std::vector<std::string>& names, const char* separator = " ") {
  std::string text;
  for (const std::string& name : names) {
    if (!text.empty()) text += separator;
    text += name;
  }
  return text;
}

const char* OutcomeName(solve::FrameOutcome outcome) {
  return outcome == solve::FrameOutcome::kSolved ? "solved" : "interpolated";
}

nlohmann::ordered_json ReportJson(const solve::TakeSolveReport& report, const solve::MarkerBinding& binding,
                                  const core::MarkerTrajectories& take, const std::string& skeleton,
                                  const std::vector<std::string>& warnings) {
  nlohmann::ordered_json out;
  out["skeleton"] = skeleton;
  out["frames"] = report.frames.size();
  out["frames_solved"] = report.frames_solved;
  out["frames_interpolated"] = report.frames_interpolated;
  out["cold_starts"] = report.cold_starts;
  out["frames_mended_at_seams"] = report.frames_mended_at_seams;
  out["smoothing_sweeps"] = report.smoothing_sweeps;
  out["threads"] = report.threads;
  out["time_s"] = report.seconds;
  out["rms_mm"] = report.rms_m * 1000.0;
  out["max_mm"] = report.max_m * 1000.0;
  out["missing_markers"] = report.missing_markers;
  out["unused_labels"] = binding.unused_labels;
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (const solve::MarkerSolveReport& marker : report.markers) {
    markers.push_back({{"name", marker.name},
                       {"samples", marker.samples},
                       {"rms_mm", marker.rms_m * 1000.0},
                       {"max_mm", marker.max_m * 1000.0}});
  }
  out["per_marker"] = std::move(markers);
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < report.frames.size(); ++i) {
    const solve::FrameSolveReport& frame = report.frames[i];
    frames.push_back({{"frame", take.FirstFrame() + static_cast<int>(i)},
                      {"outcome", OutcomeName(frame.outcome)},
                      {"markers_seen", frame.markers_seen},
                      {"rms_mm", frame.rms_m * 1000.0},
                      {"max_mm", frame.max_m * 1000.0},
                      {"iterations", frame.iterations},
                      {"cold_start", frame.cold_start},
                      {"converged", frame.converged}});
  }
  out["per_frame"] = std::move(frames);
  out["warnings"] = warnings;
  return out;
}

// The markers of largest residual RMS, "RFHD 0.41 mm, LWRA 0.38 mm, ...".
std::string WorstMarkers(const solve::TakeSolveReport& report) {
  std::vector<const solve::MarkerSolveReport*> seen;
  for (const solve::MarkerSolveReport& marker : report.markers) {
    if (marker.samples > 0) seen.push_back(&marker);
  }
  std::stable_sort(seen.begin(), seen.end(), [](const auto* a, const auto* b) { return a->rms_m > b->rms_m; });
  std::string text;
  for (std::size_t i = 0; i < seen.size() && i < kWorstMarkersShown; ++i) {
    char figure[64];
    std::snprintf(figure, sizeof figure, " %.3f mm", seen[i]->rms_m * 1000.0);
    if (i > 0) text += ", ";
    text += seen[i]->name;
    text += figure;
  }
  return text.empty() ? "none" : text;
}

// What is solved, said before the long part: the take and the skeleton.
void PrintTakeAndSkeleton(const SolveCommandOptions& options, const core::MarkerTrajectories& take,
                          const core::BodyTemplate& body, const solve::SkeletonModel& model,
                          const solve::MarkerBinding& binding) {
  std::printf("take:           %s (%d frames)\n", options.take_path.c_str(), take.FrameCount());
  std::printf("skeleton:       %s (%d joints, %d markers; %d in the take)\n", body.name.c_str(), model.JointCount(),
              model.MarkerCount(), binding.BoundCount());
}

// What the solve did, after it.
void PrintSummary(const SolveCommandOptions& options, const solve::TakeSolveReport& report,
                  const solve::MarkerBinding& binding) {
  const int frames = static_cast<int>(report.frames.size());
  std::printf("frames:         %d solved, %d interpolated (too few markers), %d cold starts\n", report.frames_solved,
              report.frames_interpolated, report.cold_starts);
  if (report.smoothing_sweeps > 0) {
    std::printf("smoothing:      %.2f mm per degree, %d sweeps\n",
                options.ik.smoothing_m_per_rad * 1000.0 * std::numbers::pi / 180.0, report.smoothing_sweeps);
  }
  std::printf("residual:       %.3f mm RMS, %.3f mm max\n", report.rms_m * 1000.0, report.max_m * 1000.0);
  std::printf("worst markers:  %s\n", WorstMarkers(report).c_str());
  if (!report.missing_markers.empty()) {
    std::printf("missing:        %zu template markers not in the take: %s\n", report.missing_markers.size(),
                Joined(report.missing_markers).c_str());
  }
  if (!binding.unused_labels.empty()) {
    std::printf("unused labels:  %zu (%s)\n", binding.unused_labels.size(), Joined(binding.unused_labels).c_str());
  }
  std::printf("time:           %.2f s (%.0f frames/s, %d threads)\n", report.seconds,
              report.seconds > 0.0 ? frames / report.seconds : 0.0, report.threads);
  std::printf("written to:     %s\n", options.out_path.c_str());
}

}  // namespace

int RunSolve(const std::vector<std::string>& args) {
  const CommandLine command_line("solve", args,
                                 {"--skeleton", "--out", "--report", "--height", "--threads", "--euler", "--units",
                                  "--up", "--subject", "--calibrate-frames", "--save-subject", "--fill-gaps",
                                  "--filter-hz", "--smooth", "--calibrate-iterations"},
                                 {"--help"});
  if (command_line.Has("--help")) {
    std::cout << kSolveHelp;
    return 0;
  }
  const SolveCommandOptions options = SolveCommandOptions::Parse(command_line);

  // Everything is loaded and bound before the long part, so a bad input
  // fails at once.
  const core::BodyTemplate body = LoadSkeleton(options);
  core::MarkerTrajectories take = ReadTake(options.take_path);
  const auto bind = [&](const solve::SkeletonModel& model) {
    try {
      return solve::BindMarkers(model, take);
    } catch (const core::Error& error) {
      throw core::FileError(options.take_path, std::string(error.what()) + "; " + kLabelHint + options.skeleton);
    }
  };
  // Before calibrating, so that an unlabelled take fails at once.
  const solve::SkeletonModel template_model(body);
  const solve::MarkerBinding template_binding = bind(template_model);
  PrintTakeAndSkeleton(options, take, body, template_model, template_binding);
  const TakePreparation preparation = PrepareTake(options, template_model, template_binding, take);
  const Subject subject = MakeSubject(options, body, take);
  std::vector<std::string> warnings;
  if (subject.calibration) {
    const solve::SubjectCalibrationReport& calibration = *subject.calibration;
    std::printf("subject:        calibrated on %s, scale %.3f, marker residual RMS %.2f -> %.2f mm, %s (%.1f s)\n",
                Counted(calibration.frames_used, "frame").c_str(), calibration.scale,
                calibration.rms_before_m * 1000.0, calibration.rms_after_m * 1000.0,
                Counted(calibration.iterations, "iteration").c_str(), calibration.seconds);
    if (options.save_subject_path) std::printf("subject file:   %s\n", options.save_subject_path->c_str());
    if (!calibration.converged) {
      const std::string iterations = Counted(calibration.iterations, "iteration");
      warnings.push_back(calibration.iterations >= options.calibrate_iterations
                             ? "the subject calibration stopped at its limit of " + iterations +
                                   " before converging, short of its best fit; --calibrate-iterations raises the limit"
                             : "the subject calibration stopped after " + iterations +
                                   " without converging (the solver found no further step), short of its best fit");
      PrintWarning(options.take_path, warnings.back());
    }
    std::vector<std::string> stretched;
    for (const solve::BoneLengthChange& bone : calibration.bones) {
      if (!bone.at_range_end) continue;
      char text[128];
      std::snprintf(text, sizeof text, "%s (%.0f -> %.0f mm)", bone.joint.c_str(), bone.template_m * 1000.0,
                    bone.subject_m * 1000.0);
      stretched.emplace_back(text);
    }
    if (!stretched.empty()) {
      warnings.push_back(std::to_string(stretched.size()) +
                         " bones ended the calibration at an end of their plausible range (the template's proportions "
                         "or marker placement do not fit this subject there): " +
                         Joined(stretched, ", "));
      PrintWarning(options.take_path, warnings.back());
    }
  }
  const solve::SkeletonModel model(subject.body);
  const solve::MarkerBinding binding = bind(model);
  if (!binding.missing_markers.empty()) {
    warnings.push_back(std::to_string(binding.missing_markers.size()) + " markers of " + body.name +
                       " are not in the take: " + Joined(binding.missing_markers));
    PrintWarning(options.take_path, warnings.back());
  }

  if (::isatty(STDERR_FILENO) != 0) {
    std::fprintf(stderr, "solve: %d frames...\n", take.FrameCount());
  }
  solve::TakeSolution solution;
  try {
    solution = solve::SolveTake(model, take, options.ik);
  } catch (const core::Error& error) {
    // The options were checked above: what is left is about the take.
    throw core::FileError(options.take_path, error.what());
  }
  const solve::TakeSolveReport& report = solution.report;
  if (report.frames_interpolated > 0) {
    std::vector<int> interpolated;
    for (std::size_t i = 0; i < report.frames.size(); ++i) {
      if (report.frames[i].outcome == solve::FrameOutcome::kInterpolated) {
        interpolated.push_back(take.FirstFrame() + static_cast<int>(i));
      }
    }
    warnings.push_back(std::to_string(report.frames_interpolated) +
                       " frames had too few markers and were interpolated between solved frames: " +
                       FrameRanges(interpolated));
    PrintWarning(options.take_path, warnings.back());
  }

  io::WriteBvh(options.out_path, model.skeleton(), solution.motion, options.bvh);
  PrintSummary(options, report, binding);
  if (options.report_path) {
    nlohmann::ordered_json json = ReportJson(report, binding, take, body.name, warnings);
    AddPreparationJson(options, preparation, json);
    if (subject.calibration) json["calibration"] = CalibrationJson(*subject.calibration, take.FirstFrame());
    io::WriteFileAtomically(*options.report_path, [&](std::ostream& stream) { stream << json.dump(2) << "\n"; });
    std::printf("report:         %s\n", options.report_path->c_str());
  }
  return 0;
}

}  // namespace opticap::cli
