#pragma once
// Extrinsic calibration of a camera rig from a waved wand (markers on a rod
// at known distances), with metric scale, by bundle adjustment:
//
// 1. the wand is found in each camera frame (wand_detection.h);
// 2. initial poses: for the pairs of a maximum spanning tree of the camera
//    graph (edge weight: frames in which both cameras found the wand), the
//    essential matrix of the pair's wand markers gives the relative pose,
//    the wand's known length its scale; the tree chains every camera to the
//    gauge camera;
// 3. bundle adjustment of every camera's pose and every wand frame's pose
//    (centre + unit direction, the markers at their known places along it,
//    so the wand's geometry is a hard constraint and fixes the scale)
//    against the reprojection of every identified marker, under a Huber
//    loss; camera frames whose wand reprojects badly (misidentified) are
//    rejected and the adjustment runs again.
//
// Frames: the result is in the "rig" frame, the frame of the gauge camera
// (the first camera by name): cam_from_rig of the gauge camera is the
// identity. The floor calibration (floor_calibration.h) maps it to the
// world.
//
// Uncertainty: each camera's 6x6 pose covariance is that of its parameters
// [δ, c]: δ the rotation vector of a small turn (cam_from_rig ← Exp(δ) ·
// cam_from_rig, δ in the camera's frame, radians) and c its centre in the
// rig frame (metres), from the inverse of the adjustment's normal equations
// scaled by the residual variance (sum of squared residuals / (residuals −
// free parameters)). It is the uncertainty relative to the gauge camera (whose
// pose is exact by definition): compare it with errors measured in the
// gauge camera's frame (truth mapped by the true gauge camera's
// cam_from_world). It does not include what the L-frame alignment adds.
//
// Determinism: cameras are ordered by name and observations by frame and
// camera inside, so the order in which they are given does not change the
// result.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/calib/wand_detection.h"
#include "opticap/core/calibration_objects.h"
#include "opticap/core/camera.h"
#include "opticap/core/observation.h"
#include "opticap/core/rigid3.h"

namespace opticap::calib {

// What is known of a camera's intrinsics before the wand: a Gaussian prior
// for the adjustment when it refines them (WandCalibrationOptions).
struct IntrinsicPrior {
  std::string camera;  // by name
  // Parameters among fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6 (those a
  // board calibration estimated), their values and covariance (px², as
  // IntrinsicCalibrationReport gives them).
  std::vector<std::string> names;
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
  // The pixel noise the prior's residuals are scaled by in the first
  // adjustment round (later rounds take the wand's own residual σ): the
  // board calibration's residual σ.
  double pixel_sigma_px = 0.0;

  // Throws core::Error naming the camera when a name is unknown or repeats,
  // the sizes disagree, or the covariance is not finite, symmetric and
  // positive definite.
  void Check() const;
};

struct WandCalibrationOptions {
  WandDetectionOptions detection;
  // A camera needs at least this many frames in which it and one other
  // camera both found the wand (for its initial pose).
  int min_shared_frames = 30;
  // Huber loss scale on each marker's reprojection error (pixels).
  double loss_scale_px = 1.0;
  // A camera frame is rejected when one of its markers reprojects further
  // than max(outlier_min_px, outlier_sigmas · σ), σ the residual standard
  // deviation per coordinate (a robust estimate from the median).
  double outlier_min_px = 0.5;
  double outlier_sigmas = 6.0;
  int max_rejection_rounds = 3;
  // Intrinsics (focal lengths, principal point, distortion) free in the
  // adjustment; fixed by default (calibrated beforehand from boards).
  bool refine_intrinsics = false;
  // With refine_intrinsics, a prior per camera (cameras without one have
  // free intrinsics). The boards' estimate: the wand seldom reaches the
  // image corners, where the boards fixed the distortion, and with the
  // prior the poses' covariance carries the intrinsics' uncertainty (held
  // fixed, their errors would move the cameras unseen by the covariance).
  std::vector<IntrinsicPrior> intrinsic_priors;
  int max_iterations = 100;
  int threads = 1;
  bool compute_covariance = true;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

struct WandCameraCalibration {
  std::string name;
  core::CameraId id;
  // The camera as given, its intrinsics refined when asked, with
  // cam_from_world set to cam_from_rig.
  core::Camera camera;
  core::Rigid3 cam_from_rig;
  int wand_frames_found = 0;     // camera frames in which the wand was found
  int wand_frames_used = 0;      // of those, in the final adjustment
  int wand_frames_rejected = 0;  // rejected as outliers (or left with one camera)
  double image_rms_px = 0.0;     // RMS reprojection error per coordinate, used frames
  // RMS distance between this camera's rays and the markers triangulated
  // freely (without the wand constraint) from all cameras' rays (mm).
  double world_rms_mm = 0.0;
  // [δ (3, rotation vector, rad), centre in rig (3, m)]; zero for the
  // gauge camera; NaN when not computed.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Constant(std::nan(""));
  Eigen::Vector3d centre_sigma_mm = Eigen::Vector3d::Constant(std::nan(""));        // per rig axis
  Eigen::Vector3d orientation_sigma_deg = Eigen::Vector3d::Constant(std::nan(""));  // per camera axis
};

// Wand length measured in each used frame by triangulating its end markers
// freely with the calibrated rig, minus the true length.
struct WandLengthError {
  int frames = 0;
  double mean_mm = 0.0;
  double sd_mm = 0.0;
  double max_abs_mm = 0.0;
};

struct WandCalibrationReport {
  std::vector<WandCameraCalibration> cameras;  // by name; cameras[0] is the gauge
  std::string gauge_camera;
  int wand_frames_used = 0;  // frames (seen by two cameras or more) in the final adjustment
  int camera_frames_rejected = 0;
  double image_rms_px = 0.0;       // over all used observations, per coordinate
  double residual_sigma_px = 0.0;  // √(Σr² / (residuals − free parameters)), per coordinate
  double world_rms_mm = 0.0;
  WandLengthError length_error;
  int rejection_rounds = 0;
  int iterations = 0;  // solver iterations over all rounds
  bool covariance_computed = false;
};

// Calibrates from wand observations already found (DetectWand). `cameras`
// give names, ids and intrinsics; their poses are ignored. Throws
// core::Error naming the camera and what to do when a camera never saw the
// wand, shares too few wand frames with the others, or cannot be connected
// to the gauge camera.
WandCalibrationReport CalibrateWandObservations(std::span<const core::Camera> cameras,
                                                const core::CalibrationWand& wand,
                                                std::span<const WandObservation> observations,
                                                const WandCalibrationOptions& options = {});

// DetectWand, then CalibrateWandObservations.
WandCalibrationReport CalibrateWithWand(std::span<const core::Camera> cameras, const core::CalibrationWand& wand,
                                        std::span<const core::CameraFrame> frames,
                                        const WandCalibrationOptions& options = {});

// The calibrated cameras (cam_from_world = cam_from_rig), in the report's order.
std::vector<core::Camera> CamerasInRig(const WandCalibrationReport& report);

}  // namespace opticap::calib
