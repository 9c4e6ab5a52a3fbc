#pragma once
// The floor and the origin from a calibration board lying flat on the floor,
// printed face up: with the rig calibrated in its own frame, the one board
// pose that best reprojects every corner that every camera found is solved
// for, the rig held fixed. The world is the board's frame
// (core/calibration_board.h): origin at the lower-left corner of the
// pattern, x along the board's columns, y along its rows, z out of the
// printed face, that is up. Lay the board with its printed face up and its
// x where the world's x should point; the origin is on the printed face, so
// the floor is the board's thickness below it.
//
// Unlike the L-frame's few markers, whose centroid biases do not average
// out while they stand still, a board gives hundreds of corners spread over
// its whole extent in several cameras, which pin the floor's tilt down far
// better (docs/calibration.md, "Floor from a board").
//
// Method: each camera that found enough corners gives a pose by IPPE on its
// undistorted corners (OpenCV's solvePnP), mapped into the rig; the one that
// reprojects all corners best starts a Gauss-Newton (Ceres) over the six
// parameters of rig_from_board with a Huber loss; corners whose residual
// exceeds max_residual_px are dropped and the pose solved again.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/calib/board_view.h"
#include "opticap/core/calibration_board.h"
#include "opticap/core/camera.h"
#include "opticap/core/rigid3.h"

namespace opticap::calib {

struct FloorBoardCalibrationOptions {
  // A camera takes part with at least this many corners; its own pose
  // (the start) needs as many.
  int min_corners_per_camera = 8;
  // Huber loss scale (px) of the reprojection residuals.
  double huber_px = 1.0;
  // Corners farther than this (px) from their reprojection after the first
  // solve are outliers.
  double max_residual_px = 2.0;
  int max_iterations = 50;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

struct FloorBoardCameraReport {
  std::string name;
  int corners_found = 0;
  int corners_used = 0;
  double image_rms_px = 0.0;  // over the corners used; NaN when none
};

struct FloorBoardCalibrationReport {
  // world_from_rig: the world frame is the board's.
  core::Rigid3 board_from_rig;
  int cameras_used = 0;
  int corners_used = 0;
  int corners_rejected = 0;
  double image_rms_px = 0.0;  // over every corner used
  // The camera whose own pose started the solve.
  std::string start_camera;
  std::vector<FloorBoardCameraReport> cameras;  // in the order given
  // 1 sigma of the floor's tilt (the RMS angle of the board's normal, rad),
  // of the turn about the normal (rad) and of the origin (m, along each axis
  // of the board frame), from the solve's covariance scaled by the
  // residuals' variance.
  double tilt_sigma_rad = 0.0;
  double yaw_sigma_rad = 0.0;
  Eigen::Vector3d origin_sigma_m = Eigen::Vector3d::Zero();
};

// `cameras_in_rig`: the calibrated cameras, cam_from_world meaning
// cam_from_rig. `views_per_camera`: parallel to them, each camera's views of
// the board lying still (usually one image; several images of the same
// still board all count). Throws core::Error when the inputs do not match,
// or when no camera found min_corners_per_camera corners or no pose fits.
FloorBoardCalibrationReport CalibrateFloorFromBoard(std::span<const core::Camera> cameras_in_rig,
                                                    const core::CalibrationBoard& board,
                                                    std::span<const std::vector<BoardView>> views_per_camera,
                                                    const FloorBoardCalibrationOptions& options = {});

}  // namespace opticap::calib
