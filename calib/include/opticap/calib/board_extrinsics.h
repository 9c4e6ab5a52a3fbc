#pragma once
// Extrinsic calibration of a camera rig from a calibration board seen by
// several cameras at once, by a pose graph and a bundle adjustment:
//
// 1. each view's cam_from_board by PnP (IPPE on the undistorted corners),
//    refined on the corners' reprojection with the camera's intrinsics;
// 2. the pose graph: cameras are its nodes; two cameras are linked by every
//    frame in which both saw the board, each giving a relative pose
//    cam_a_from_cam_b = cam_a_from_board · (cam_b_from_board)⁻¹. Each link
//    takes a robust average of its frames' poses (the frame closest to the
//    others, then the mean of the frames near it); a maximum spanning tree
//    (weight: shared frames) grown from the gauge camera chains every camera
//    to it. Each frame's rig_from_board comes from the camera that saw the
//    most of its corners;
// 3. bundle adjustment of every camera's pose and every board pose (one per
//    frame seen by two cameras or more: frames seen by one camera say
//    nothing of the extrinsics) against the reprojection of every corner,
//    under a Huber loss; corners that reproject badly are rejected and the
//    adjustment runs again.
//
// Frames, gauge, uncertainty and determinism as in wand_calibration.h: the
// result is in the frame of the gauge camera (the first camera by name,
// cam_from_rig the identity); each camera's 6x6 covariance is that of
// [δ, c], δ the rotation vector of a small turn (cam_from_rig ← Exp(δ) ·
// cam_from_rig, in the camera's frame, radians) and c the centre in the rig
// frame (metres), scaled by the residual variance, relative to the gauge
// camera. The board's printed geometry fixes the scale. Cameras are ordered
// by name and views by frame, so the order they are given in does not
// change the result, nor does the thread count.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/calib/board_view.h"
#include "opticap/calib/wand_calibration.h"  // IntrinsicPrior
#include "opticap/core/camera.h"
#include "opticap/core/rigid3.h"

namespace opticap::calib {

struct BoardExtrinsicsOptions {
  // Views with fewer corners are left out (a pose takes 6 parameters, and a
  // few corners give a poor one).
  int min_corners_per_view = 10;
  // Huber loss scale on each corner's reprojection error (pixels).
  double loss_scale_px = 1.0;
  // A corner is rejected when it reprojects further than
  // max(outlier_min_px, outlier_sigmas · σ), σ the residual standard
  // deviation per coordinate (a robust estimate from the median); rounds
  // stop when no corner is rejected or after max_rejection_rounds.
  double outlier_min_px = 0.5;
  double outlier_sigmas = 5.0;
  int max_rejection_rounds = 3;
  // Intrinsics free in the adjustment; fixed by default (each camera's own
  // board views calibrated them). With refine_intrinsics, a prior per
  // camera as WandCalibrationOptions takes them (cameras without one have
  // fx, fy, cx, cy, k1, k2, p1, p2, k3 free; k4..k6 stay as given unless a
  // prior names them).
  bool refine_intrinsics = false;
  std::vector<IntrinsicPrior> intrinsic_priors;
  int max_iterations = 100;
  int threads = 1;  // the result does not depend on it
  bool compute_covariance = true;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

struct BoardExtrinsicsCamera {
  std::string name;
  core::CameraId id;
  // The camera as given, its intrinsics refined when asked, with
  // cam_from_world set to cam_from_rig.
  core::Camera camera;
  core::Rigid3 cam_from_rig;
  int views_given = 0;
  // Views in the final adjustment (in frames seen by two cameras or more).
  int views_used = 0;
  int corners_used = 0;
  int corners_rejected = 0;   // as outliers, in the used views
  double image_rms_px = 0.0;  // RMS reprojection error per coordinate, used corners
  // [δ (3, rotation vector, rad), centre in rig (3, m)]; zero for the
  // gauge camera; NaN when not computed.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Constant(std::nan(""));
  Eigen::Vector3d centre_sigma_mm = Eigen::Vector3d::Constant(std::nan(""));        // per rig axis
  Eigen::Vector3d orientation_sigma_deg = Eigen::Vector3d::Constant(std::nan(""));  // per camera axis
};

struct BoardExtrinsicsReport {
  std::vector<BoardExtrinsicsCamera> cameras;  // by name; cameras[0] is the gauge
  std::string gauge_camera;
  int frames_used = 0;  // frames (seen by two cameras or more) in the final adjustment
  int corners_used = 0;
  int corners_rejected = 0;
  double image_rms_px = 0.0;       // over all used corners, per coordinate
  double residual_sigma_px = 0.0;  // √(Σr² / (residuals − free parameters)), per coordinate
  int rejection_rounds = 0;
  int iterations = 0;  // solver iterations over all rounds
  bool covariance_computed = false;
};

// Calibrates the rig from board views: views_per_camera[i] are the views of
// cameras[i] (parallel spans), each view's frame the capture instant shared
// across cameras. `cameras` give names, ids and calibrated intrinsics;
// their poses are ignored. Throws core::Error naming the camera and what
// to do when the spans' sizes differ, names or ids repeat, a camera gives
// one frame twice or a malformed view, has no view with enough corners,
// shares no frame with any other camera, or cannot be connected to the
// gauge camera.
BoardExtrinsicsReport CalibrateBoardExtrinsics(std::span<const core::Camera> cameras,
                                               std::span<const std::vector<BoardView>> views_per_camera,
                                               const BoardExtrinsicsOptions& options = {});

// The calibrated cameras (cam_from_world = cam_from_rig), in the report's order.
std::vector<core::Camera> CamerasInRig(const BoardExtrinsicsReport& report);

}  // namespace opticap::calib
