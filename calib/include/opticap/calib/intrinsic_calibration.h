#pragma once
// Intrinsic calibration of one camera from views of a planar board: the
// pinhole intrinsics and OpenCV distortion, with every view's pose, their
// uncertainty and how well the corners covered the image.
//
// OpenCV's calibrateCamera gives the start; a Ceres refinement of the
// intrinsics, the distortion and every view's pose under a robust loss
// follows, with iterated outlier rejection (a corner whose reprojection error
// exceeds outlier_threshold_sigmas robust standard deviations is left out
// and the problem solved again, until the set of outliers stops changing).
// Messages do not name the camera: the caller prefixes its name.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/calib/board_view.h"
#include "opticap/core/camera.h"
#include "opticap/core/rigid3.h"

namespace opticap::calib {

enum class DistortionModel {
  kOpenCv5,  // k1, k2, p1, p2, k3
  kOpenCv8,  // k1, k2, p1, p2, k3, k4, k5, k6 (OpenCV's rational model)
};

struct IntrinsicCalibrationOptions {
  DistortionModel distortion_model = DistortionModel::kOpenCv5;
  // Hold k3 at 0 (lenses with little distortion, or corners that do not
  // reach the image corners, where k3 only fits noise).
  bool fix_k3 = false;

  // Views with fewer corners than min_corners_per_view, or with all their
  // corners on one line of the board, are left out (a pose takes 6
  // parameters, and few corners on a board say little about the lens);
  // fewer than min_views views left is an error.
  int min_views = 8;
  int min_corners_per_view = 10;

  // Huber loss scale: reprojection errors beyond it count linearly.
  // robust_loss = false: plain least squares, calibrateCamera's cost.
  bool robust_loss = true;
  double loss_scale_px = 1.0;
  // A corner is an outlier when its reprojection error exceeds
  // max(outlier_threshold_sigmas · σ, min_outlier_threshold_px), σ the
  // per-axis standard deviation of the residuals estimated robustly (from
  // the median error). Rejection rounds stop when the outliers stop
  // changing or after max_outlier_rounds; 0 rounds: no rejection.
  double outlier_threshold_sigmas = 5.0;
  double min_outlier_threshold_px = 1.0;
  int max_outlier_rounds = 5;

  // Solver iterations per round.
  int max_iterations = 100;
  // Ceres threads; the result does not depend on it.
  int thread_count = 1;

  // Degenerate view sets (an error): the boards' normals in the camera all
  // within min_normal_spread_deg of one another (parallel boards do not fix
  // the focal length), or the focal length's standard deviation above
  // max_relative_focal_sigma of it.
  double min_normal_spread_deg = 5.0;
  double max_relative_focal_sigma = 0.01;

  // A warning in the report when the corners reach fewer than this share of
  // the cells of a 10 x 8 grid over the image.
  double min_grid_coverage = 0.6;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

// One input view as the calibration used it.
struct IntrinsicViewResult {
  // Whether the view took part (false: fewer than min_corners_per_view
  // corners, all on one line, or too few left after outlier rejection).
  bool used = false;
  core::Rigid3 cam_from_board;  // identity when not used
  double rms_px = 0.0;          // its inlier corners' RMS reprojection error
  int corners_used = 0;
  // Indices into the view's corner arrays of the corners rejected as outliers.
  std::vector<int> outliers;
};

struct IntrinsicCalibrationReport {
  core::Intrinsics intrinsics;             // skew 0
  core::Distortion distortion;             // k4..k6 zero for the 5-coefficient model
  std::vector<IntrinsicViewResult> views;  // one per input view, in input order

  // Over every inlier corner of every used view: sqrt(mean |r|²), OpenCV's
  // convention for calibrateCamera's return value.
  double rms_px = 0.0;
  // Per-axis residual standard deviation, sqrt(Σ r² / (2 n − p)) with p the
  // parameter count: the σ that scales the covariance.
  double residual_sigma_px = 0.0;
  int views_used = 0;
  int corners_used = 0;
  int corners_rejected = 0;
  int parameter_count = 0;  // p above: intrinsics, free distortion terms, 6 per view

  // The estimated parameters' names ("fx", "fy", "cx", "cy", "k1", "k2",
  // "p1", "p2", then "k3" unless fixed, then "k4", "k5", "k6" for the
  // 8-coefficient model), their covariance (px² for the first four, the
  // views' poses marginalised out) scaled by residual_sigma_px², and 1σ.
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance;
  Eigen::VectorXd stddev;

  // Share of the cells of a 10 x 8 grid over the image holding an inlier
  // corner, and the share of the image inside the corners' convex hull.
  double grid_coverage = 0.0;
  double hull_coverage = 0.0;

  double start_rms_px = 0.0;  // calibrateCamera's, before the refinement
  int iterations = 0;         // solver iterations over all rounds
  int outlier_rounds = 0;
  bool converged = false;  // the last solve met its tolerances
  std::vector<std::string> warnings;
};

// Throws core::Error when the options are invalid, a view is malformed
// (arrays of different lengths, a board point off z = 0, non-finite
// values), fewer than min_views views have enough corners, the views are
// degenerate, or calibrateCamera fails.
IntrinsicCalibrationReport CalibrateIntrinsics(core::ImageSize image_size, std::span<const BoardView> views,
                                               const IntrinsicCalibrationOptions& options = {});

}  // namespace opticap::calib
