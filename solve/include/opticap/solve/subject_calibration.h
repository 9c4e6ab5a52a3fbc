#pragma once
// Subject calibration: a body template fitted to one performer, from frames
// of a take in which they stand still (a static trial) and/or move each
// joint through its range, so that one calibration serves every take of
// that subject.
//
// 1. The template is scaled to the subject (EstimateSubjectScale).
// 2. The frames (at most 1500, evenly strided, and every static frame) are
//    solved frame to frame by inverse kinematics (PoseSolver); the
//    calibration frames are the static frames, then for every degree of
//    freedom of every joint the frames where it is least and greatest,
//    filled up with evenly spread ones to max_frames.
// 3. One least-squares problem (Ceres) over those poses together with every
//    joint's offset in its parent and every marker's offset in its joint:
//    the markers' residuals under the IK's robust loss, and priors, each in
//    marker-equivalent metres (a prior with sigma s weighs a deviation d as
//    a marker residual of d · noise_m / s):
//      - marker offsets near the scaled template's (marker_offset_sigma_m),
//      - joint offsets near the scaled template's (joint_offset_sigma_m),
//      - every bone's length within bone_length_range (a fraction) of the
//        scaled template's, a steep wall at either end: the markers of a
//        take can pull a bone far (a foot half as long again, a clavicle's
//        base onto the spine), and a skeleton is kept plausible for the
//        subject's size (segment lengths relative to stature vary among
//        adults by a few per cent; ±25 % leaves room for a template unlike
//        the subject, not for a bone no subject has),
//      - left/right symmetry: a Left… joint's offset mirrors (x → −x) its
//        Right… twin's (symmetry_sigma_m),
//    and the IK's joint limits and rest pull on every pose. Levenberg–
//    Marquardt runs until an iteration lowers the cost by less than 1e-7
//    of it, or for max_iterations (the report says which: converged).
// End Sites (no marker below them) keep the scaled template's offsets.
// What the markers cannot tell apart (where along a hinge's axis its joint
// lies, where in the pelvis the root's origin lies) the priors settle.

#include <string>
#include <vector>

#include "opticap/core/body_template.h"
#include "opticap/core/trajectories.h"
#include "opticap/solve/frame_range.h"
#include "opticap/solve/ik_options.h"

namespace opticap::solve {

struct SubjectCalibrationOptions {
  int max_frames = 60;
  double noise_m = 0.003;  // a marker's expected misfit (soft tissue, reconstruction)
  double marker_offset_sigma_m = 0.02;
  double joint_offset_sigma_m = 0.05;
  double symmetry_sigma_m = 0.002;
  double bone_length_range = 0.25;  // ±25 % of the scaled template's length
  int max_iterations = 1000;
  IkOptions ik;  // loss, limits, rest pull; its thread count is used

  void Check() const;  // throws core::Error naming the option
};

struct BoneLengthChange {
  std::string joint;   // the bone from its parent to this joint
  double template_m = 0.0;  // the scaled template's |offset|
  double subject_m = 0.0;   // the calibrated one
  // Within 0.5 mm of an end of its plausible range (or beyond): the take
  // pulled it further, so the template's proportions do not fit the subject
  // there, or its markers are placed other than the template has them.
  bool at_range_end = false;
};

struct MarkerOffsetChange {
  std::string marker;
  double moved_m = 0.0;  // from the scaled template's offset
};

struct SubjectCalibrationReport {
  int frames_used = 0;
  std::vector<int> frames;  // the calibration frames, indices into the take
  double scale = 1.0;
  double rms_before_m = 0.0;  // marker residual RMS with the scaled template
  double rms_after_m = 0.0;   // and with the calibrated subject
  double max_after_m = 0.0;
  int iterations = 0;
  // Levenberg–Marquardt met its tolerance (no iteration lowered the cost by
  // more than 1e-7 of it) within max_iterations; false when it stopped at
  // the limit, with the subject short of the optimum.
  bool converged = false;
  double seconds = 0.0;
  std::vector<BoneLengthChange> bones;
  std::vector<MarkerOffsetChange> markers;
};

struct SubjectCalibration {
  core::BodyTemplate subject;  // the template with the subject's offsets, named as the template
  SubjectCalibrationReport report;
};

// On the frames of `ranges` (frame_range.h): a one-frame range is a static
// trial, whose frame is always among the calibration frames; longer ranges
// (a range of motion) give the rest. Throws core::Error when the options
// fail Check, there is no range or one is empty or outside the take, the
// take's labels match none of the template's markers, a static frame has
// too few markers to solve, or no frame of the ranges has enough.
SubjectCalibration CalibrateSubject(const core::BodyTemplate& body, const core::MarkerTrajectories& take,
                                    const std::vector<FrameRange>& ranges, const SubjectCalibrationOptions& options);

}  // namespace opticap::solve
