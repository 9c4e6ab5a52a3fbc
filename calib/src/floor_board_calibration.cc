#include "opticap/calib/floor_board_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "opticap/core/error.h"
#include "board_pose.h"
#include "reprojection_cost.h"

namespace opticap::calib {
namespace floor_board_internal {

// rig_from_board as Ceres holds it: angle-axis ω (rad), then t (m).
using PoseBlock = std::array<double, 6>;

// One corner seen by one camera, the rig fixed:
//   p_in_cam = R_cam_from_rig · (R(ω) · p_in_board + t) + t_cam_from_rig
//   residual = PixelFromCameraPoint(p_in_cam) − observed      (px)
class FloorBoardCornerCost {
 public:
  FloorBoardCornerCost(const core::Camera& camera_in_rig, const Eigen::Vector3d& p_in_board,
                       const Eigen::Vector2d& observed_px)
      : p_in_board_(p_in_board), observed_px_(observed_px) {
    cam_from_rig_rotation_ = camera_in_rig.cam_from_world.RotationMatrix();
    cam_from_rig_translation_ = camera_in_rig.cam_from_world.translation;
    intrinsics_ = {camera_in_rig.intrinsics.fx_px, camera_in_rig.intrinsics.fy_px, camera_in_rig.intrinsics.cx_px,
                   camera_in_rig.intrinsics.cy_px};
    distortion_ = camera_in_rig.distortion.Coefficients();
  }

  template <typename T>
  bool operator()(const T* rig_from_board, T* residuals) const {
    const T p_in_board[3] = {T(p_in_board_.x()), T(p_in_board_.y()), T(p_in_board_.z())};
    T p_in_rig[3];
    ceres::AngleAxisRotatePoint(rig_from_board, p_in_board, p_in_rig);
    for (int i = 0; i < 3; ++i) p_in_rig[i] += rig_from_board[3 + i];
    T p_in_cam[3];
    for (int r = 0; r < 3; ++r) {
      p_in_cam[r] = T(cam_from_rig_translation_[r]);
      for (int c = 0; c < 3; ++c) p_in_cam[r] += cam_from_rig_rotation_(r, c) * p_in_rig[c];
    }
    if (!(p_in_cam[2] > T(0.0))) return false;
    T intrinsics[kIntrinsicParameterCount];
    T distortion[kDistortionParameterCount];
    for (int i = 0; i < kIntrinsicParameterCount; ++i) intrinsics[i] = T(intrinsics_[static_cast<std::size_t>(i)]);
    for (int i = 0; i < kDistortionParameterCount; ++i) distortion[i] = T(distortion_[static_cast<std::size_t>(i)]);
    T pixel[2];
    PixelFromCameraPoint(intrinsics, distortion, p_in_cam, pixel);
    residuals[0] = pixel[0] - observed_px_.x();
    residuals[1] = pixel[1] - observed_px_.y();
    return true;
  }

  static ceres::CostFunction* Create(const core::Camera& camera_in_rig, const Eigen::Vector3d& p_in_board,
                                     const Eigen::Vector2d& observed_px) {
    return new ceres::AutoDiffCostFunction<FloorBoardCornerCost, 2, 6>(
        new FloorBoardCornerCost(camera_in_rig, p_in_board, observed_px));
  }

 private:
  Eigen::Vector3d p_in_board_;
  Eigen::Vector2d observed_px_;
  Eigen::Matrix3d cam_from_rig_rotation_;
  Eigen::Vector3d cam_from_rig_translation_;
  std::array<double, kIntrinsicParameterCount> intrinsics_{};
  std::array<double, kDistortionParameterCount> distortion_{};
};

struct Corner {
  int camera = 0;
  Eigen::Vector3d p_in_board;
  Eigen::Vector2d position_px;
  bool used = true;
};

core::Rigid3 RigidOf(const PoseBlock& pose) {
  const Eigen::Vector3d omega(pose[0], pose[1], pose[2]);
  const double angle = omega.norm();
  core::Rigid3 out;
  out.rotation = angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) : Eigen::Quaterniond::Identity();
  out.translation = Eigen::Vector3d(pose[3], pose[4], pose[5]);
  return out;
}

PoseBlock PoseBlockOf(const core::Rigid3& rigid) {
  const Eigen::AngleAxisd angle_axis(rigid.rotation.normalized());
  const Eigen::Vector3d omega = angle_axis.angle() * angle_axis.axis();
  return {omega.x(), omega.y(), omega.z(), rigid.translation.x(), rigid.translation.y(), rigid.translation.z()};
}

// The corner's reprojection error (px); infinite behind the camera.
double ResidualPx(const core::Camera& camera_in_rig, const core::Rigid3& rig_from_board, const Corner& corner) {
  const Eigen::Vector3d p_in_cam = camera_in_rig.cam_from_world * (rig_from_board * corner.p_in_board);
  if (!(p_in_cam.z() > 0.0)) return std::numeric_limits<double>::infinity();
  return (camera_in_rig.PixelFromCamera(p_in_cam) - corner.position_px).norm();
}

// cam_from_board by IPPE on one camera's undistorted corners.
bool CameraPose(const core::Camera& camera, const std::vector<Corner>& corners, int camera_index,
                core::Rigid3& cam_from_board) {
  std::vector<Eigen::Vector3d> p_in_board;
  std::vector<Eigen::Vector2d> position_px;
  for (const Corner& corner : corners) {
    if (corner.camera != camera_index) continue;
    p_in_board.push_back(corner.p_in_board);
    position_px.push_back(corner.position_px);
  }
  const auto pose = internal::BoardPoseByIppe(camera, p_in_board, position_px);
  if (!pose) return false;
  cam_from_board = RigidOf(*pose);
  return true;
}

// Solves rig_from_board over the used corners; false when Ceres gives no
// usable solution.
bool Solve(std::span<const core::Camera> cameras, const std::vector<Corner>& corners,
           const FloorBoardCalibrationOptions& options, PoseBlock& pose, ceres::Problem* problem) {
  for (const Corner& corner : corners) {
    if (!corner.used) continue;
    problem->AddResidualBlock(
        FloorBoardCornerCost::Create(cameras[static_cast<std::size_t>(corner.camera)], corner.p_in_board,
                                     corner.position_px),
        new ceres::HuberLoss(options.huber_px), pose.data());
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, problem, &summary);
  return summary.IsSolutionUsable();
}

}  // namespace floor_board_internal

void FloorBoardCalibrationOptions::Check() const {
  auto fail = [](const std::string& what) { throw core::Error("floor board calibration: " + what); };
  if (min_corners_per_camera < 4) fail("min_corners_per_camera must be at least 4");
  if (!(huber_px > 0.0) || !std::isfinite(huber_px)) fail("huber_px must be positive");
  if (!(max_residual_px > 0.0)) fail("max_residual_px must be positive");
  if (max_iterations < 1) fail("max_iterations must be at least 1");
}

FloorBoardCalibrationReport CalibrateFloorFromBoard(std::span<const core::Camera> cameras_in_rig,
                                                    const core::CalibrationBoard& board,
                                                    std::span<const std::vector<BoardView>> views_per_camera,
                                                    const FloorBoardCalibrationOptions& options) {
  using namespace floor_board_internal;
  options.Check();
  board.Check();
  if (views_per_camera.size() != cameras_in_rig.size()) {
    throw core::Error("floor board calibration: " + std::to_string(views_per_camera.size()) +
                      " cameras' views for " + std::to_string(cameras_in_rig.size()) + " cameras");
  }
  FloorBoardCalibrationReport report;
  std::vector<Corner> corners;
  for (std::size_t c = 0; c < cameras_in_rig.size(); ++c) {
    FloorBoardCameraReport camera_report;
    camera_report.name = cameras_in_rig[c].name;
    for (const BoardView& view : views_per_camera[c]) {
      if (view.p_in_board.size() != view.position_px.size()) {
        throw core::Error("floor board calibration: " + view.source + " has " +
                          std::to_string(view.p_in_board.size()) + " board points for " +
                          std::to_string(view.position_px.size()) + " pixels");
      }
      for (std::size_t i = 0; i < view.position_px.size(); ++i) {
        corners.push_back({static_cast<int>(c), view.p_in_board[i], view.position_px[i], true});
        ++camera_report.corners_found;
      }
    }
    report.cameras.push_back(camera_report);
  }
  // Cameras with too few corners take no part.
  for (Corner& corner : corners) {
    corner.used = report.cameras[static_cast<std::size_t>(corner.camera)].corners_found >= options.min_corners_per_camera;
  }

  // The start: the camera pose (mapped into the rig) with the lowest
  // truncated reprojection cost over every camera's corners.
  double best_cost = std::numeric_limits<double>::infinity();
  core::Rigid3 rig_from_board;
  for (std::size_t c = 0; c < cameras_in_rig.size(); ++c) {
    if (report.cameras[c].corners_found < options.min_corners_per_camera) continue;
    core::Rigid3 cam_from_board;
    if (!CameraPose(cameras_in_rig[c], corners, static_cast<int>(c), cam_from_board)) continue;
    const core::Rigid3 candidate = cameras_in_rig[c].cam_from_world.Inverse() * cam_from_board;
    double cost = 0.0;
    for (const Corner& corner : corners) {
      if (!corner.used) continue;
      const double r = std::min(ResidualPx(cameras_in_rig[static_cast<std::size_t>(corner.camera)], candidate, corner),
                                10.0 * options.max_residual_px);
      cost += r * r;
    }
    if (cost < best_cost) {
      best_cost = cost;
      rig_from_board = candidate;
      report.start_camera = cameras_in_rig[c].name;
    }
  }
  if (report.start_camera.empty()) {
    throw core::Error("floor board calibration: no camera found " + std::to_string(options.min_corners_per_camera) +
                      " corners of the board on the floor (and a pose from them); is the board in the cameras' view?");
  }

  PoseBlock pose = PoseBlockOf(rig_from_board);
  std::unique_ptr<ceres::Problem> problem;
  for (int pass = 0; pass < 2; ++pass) {
    problem = std::make_unique<ceres::Problem>();
    if (!Solve(cameras_in_rig, corners, options, pose, problem.get())) {
      throw core::Error("floor board calibration: the board pose did not converge");
    }
    if (pass == 1) break;
    const core::Rigid3 solved = RigidOf(pose);
    for (Corner& corner : corners) {
      if (!corner.used) continue;
      corner.used = ResidualPx(cameras_in_rig[static_cast<std::size_t>(corner.camera)], solved, corner) <=
                    options.max_residual_px;
    }
  }
  rig_from_board = RigidOf(pose);
  report.board_from_rig = rig_from_board.Inverse();

  double sum_squared = 0.0;
  std::vector<double> camera_sum(cameras_in_rig.size(), 0.0);
  for (const Corner& corner : corners) {
    const std::size_t c = static_cast<std::size_t>(corner.camera);
    if (!corner.used) {
      if (report.cameras[c].corners_found >= options.min_corners_per_camera) ++report.corners_rejected;
      continue;
    }
    const double r = ResidualPx(cameras_in_rig[c], rig_from_board, corner);
    sum_squared += r * r;
    camera_sum[c] += r * r;
    ++report.cameras[c].corners_used;
    ++report.corners_used;
  }
  for (std::size_t c = 0; c < cameras_in_rig.size(); ++c) {
    FloorBoardCameraReport& camera = report.cameras[c];
    camera.image_rms_px = camera.corners_used > 0 ? std::sqrt(camera_sum[c] / camera.corners_used) : std::nan("");
    if (camera.corners_used > 0) ++report.cameras_used;
  }
  if (report.corners_used < options.min_corners_per_camera) {
    throw core::Error("floor board calibration: only " + std::to_string(report.corners_used) +
                      " corners fit the board pose");
  }
  report.image_rms_px = std::sqrt(sum_squared / report.corners_used);

  // Uncertainty: the pose's covariance (Gauss-Newton, unit pixel noise)
  // scaled by the residuals' variance, turned into the board frame.
  ceres::Covariance::Options covariance_options;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{pose.data(), pose.data()}};
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> pose_covariance;
  const int dof = 2 * report.corners_used - 6;
  if (dof > 0 && covariance.Compute(blocks, problem.get()) &&
      covariance.GetCovarianceBlock(pose.data(), pose.data(), pose_covariance.data())) {
    const double variance = sum_squared / dof;
    // A step δ of rig_from_board's angle-axis ω turns the board by
    // J_l(ω) δ in the rig frame (R(ω + δ) = Exp(J_l(ω) δ) R(ω)), with
    // J_l(ω) = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²; that
    // rotation vector is then turned into the board frame.
    const Eigen::Vector3d omega(pose[0], pose[1], pose[2]);
    const double theta2 = omega.squaredNorm();
    const double theta = std::sqrt(theta2);
    const double a = theta2 < 1e-8 ? 0.5 - theta2 / 24.0 : (1.0 - std::cos(theta)) / theta2;
    const double b = theta2 < 1e-8 ? 1.0 / 6.0 - theta2 / 120.0 : (theta - std::sin(theta)) / (theta2 * theta);
    Eigen::Matrix3d omega_hat;
    omega_hat << 0.0, -omega.z(), omega.y(), omega.z(), 0.0, -omega.x(), -omega.y(), omega.x(), 0.0;
    const Eigen::Matrix3d left_jacobian = Eigen::Matrix3d::Identity() + a * omega_hat + b * omega_hat * omega_hat;
    const Eigen::Matrix3d board_from_rig = report.board_from_rig.RotationMatrix();
    const Eigen::Matrix3d turn = board_from_rig * left_jacobian;
    const Eigen::Matrix3d rotation = turn * pose_covariance.topLeftCorner<3, 3>() * turn.transpose();
    // The origin is rig_from_board's translation.
    const Eigen::Matrix3d origin = board_from_rig * pose_covariance.bottomRightCorner<3, 3>() * board_from_rig.transpose();
    report.tilt_sigma_rad = std::sqrt(variance * std::max(0.0, rotation(0, 0) + rotation(1, 1)));
    report.yaw_sigma_rad = std::sqrt(variance * std::max(0.0, rotation(2, 2)));
    for (int axis = 0; axis < 3; ++axis) report.origin_sigma_m[axis] = std::sqrt(variance * std::max(0.0, origin(axis, axis)));
  } else {
    report.tilt_sigma_rad = report.yaw_sigma_rad = std::nan("");
    report.origin_sigma_m.setConstant(std::nan(""));
  }
  return report;
}

}  // namespace opticap::calib
