#pragma once
// The reprojection error of one board corner in one view, for Ceres
// (autodiff), shared by the intrinsic calibration and the rig bundle
// adjustment.
//
//   p_in_cam = R(ω) · p_in_board + t            cam_from_board = (ω, t)
//   x = p_x / p_z,  y = p_y / p_z,  r² = x² + y²
//   radial = (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
//   x' = x radial + 2 p1 x y + p2 (r² + 2 x²)
//   y' = y radial + p1 (r² + 2 y²) + 2 p2 x y
//   pixel = (fx x' + cx, fy y' + cy)
//   residual = pixel − observed                  (px)
//
// which is core::Camera::PixelFromCamera (core::Distortion::Apply) with
// skew 0, written once more over a scalar type T so that Ceres can
// differentiate it; BoardCornerReprojectionAnalyticCost gives the same
// residual with Jacobians written out (below), about three times faster than
// the autodiff one in the calibration. Parameter blocks:
//   intrinsics      4: fx, fy, cx, cy (px)
//   distortion      8: k1, k2, p1, p2, k3, k4, k5, k6 (OpenCV's order; the
//                      5-coefficient model holds k4..k6 at 0)
//   cam_from_board  6: angle-axis ω (rad; ceres/rotation.h), then t (m)

#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::calib {

inline constexpr int kIntrinsicParameterCount = 4;
inline constexpr int kDistortionParameterCount = 8;
inline constexpr int kBoardPoseParameterCount = 6;

// The pixel of a point given in the camera frame (p_in_cam[2] > 0).
template <typename T>
void PixelFromCameraPoint(const T* intrinsics, const T* distortion, const T* p_in_cam, T* pixel) {
  const T x = p_in_cam[0] / p_in_cam[2];
  const T y = p_in_cam[1] / p_in_cam[2];
  const T r2 = x * x + y * y;
  const T r4 = r2 * r2;
  const T r6 = r4 * r2;
  const T& k1 = distortion[0];
  const T& k2 = distortion[1];
  const T& p1 = distortion[2];
  const T& p2 = distortion[3];
  const T& k3 = distortion[4];
  const T& k4 = distortion[5];
  const T& k5 = distortion[6];
  const T& k6 = distortion[7];
  const T radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
  const T x_distorted = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const T y_distorted = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  pixel[0] = intrinsics[0] * x_distorted + intrinsics[2];
  pixel[1] = intrinsics[1] * y_distorted + intrinsics[3];
}

class BoardCornerReprojectionCost {
 public:
  BoardCornerReprojectionCost(const Eigen::Vector3d& p_in_board, const Eigen::Vector2d& observed_px)
      : p_in_board_(p_in_board), observed_px_(observed_px) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* distortion, const T* cam_from_board, T* residuals) const {
    const T p_in_board[3] = {T(p_in_board_.x()), T(p_in_board_.y()), T(p_in_board_.z())};
    T p_in_cam[3];
    ceres::AngleAxisRotatePoint(cam_from_board, p_in_board, p_in_cam);
    p_in_cam[0] += cam_from_board[3];
    p_in_cam[1] += cam_from_board[4];
    p_in_cam[2] += cam_from_board[5];
    T pixel[2];
    PixelFromCameraPoint(intrinsics, distortion, p_in_cam, pixel);
    residuals[0] = pixel[0] - observed_px_.x();
    residuals[1] = pixel[1] - observed_px_.y();
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& p_in_board, const Eigen::Vector2d& observed_px) {
    return new ceres::AutoDiffCostFunction<BoardCornerReprojectionCost, 2, kIntrinsicParameterCount,
                                           kDistortionParameterCount, kBoardPoseParameterCount>(
        new BoardCornerReprojectionCost(p_in_board, observed_px));
  }

 private:
  const Eigen::Vector3d p_in_board_;
  const Eigen::Vector2d observed_px_;
};

// The same residual with analytic Jacobians. With P = p_in_cam = (X, Y, Z),
// (x, y) = (X/Z, Y/Z), radial = n/d (n, d the numerator and denominator
// above) and radial' = d radial / d r² = (n' d − n d') / d²,
// n' = k1 + 2 k2 r² + 3 k3 r⁴, d' = k4 + 2 k5 r² + 3 k6 r⁴:
//   ∂x'/∂x = radial + 2 x² radial' + 2 p1 y + 6 p2 x
//   ∂x'/∂y = 2 x y radial' + 2 p1 x + 2 p2 y
//   ∂y'/∂x = 2 x y radial' + 2 p1 x + 2 p2 y
//   ∂y'/∂y = radial + 2 y² radial' + 6 p1 y + 2 p2 x
//   ∂(x, y)/∂P = [1/Z 0 −X/Z²; 0 1/Z −Y/Z²]
//   ∂P/∂t = I,   ∂P/∂ω = −R [p_in_board]× J_r(ω)
// with J_r the right Jacobian of SO(3) in angle-axis form,
//   J_r(ω) = I − (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²,  θ = |ω|,
// since R(ω + δ) = R(ω) Exp(J_r(ω) δ) to first order.
class BoardCornerReprojectionAnalyticCost final
    : public ceres::SizedCostFunction<2, kIntrinsicParameterCount, kDistortionParameterCount,
                                      kBoardPoseParameterCount> {
 public:
  BoardCornerReprojectionAnalyticCost(const Eigen::Vector3d& p_in_board, const Eigen::Vector2d& observed_px)
      : p_in_board_(p_in_board), observed_px_(observed_px) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* intrinsics = parameters[0];
    const double* k = parameters[1];
    const double* pose = parameters[2];
    const Eigen::Vector3d omega(pose[0], pose[1], pose[2]);
    const double theta2 = omega.squaredNorm();
    const double theta = std::sqrt(theta2);
    const Eigen::Matrix3d rotation =
        theta > 0.0 ? Eigen::AngleAxisd(theta, omega / theta).toRotationMatrix() : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d p = rotation * p_in_board_ + Eigen::Vector3d(pose[3], pose[4], pose[5]);
    const double inverse_z = 1.0 / p.z();
    const double x = p.x() * inverse_z;
    const double y = p.y() * inverse_z;
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    const double n = 1.0 + k[0] * r2 + k[1] * r4 + k[4] * r6;
    const double d = 1.0 + k[5] * r2 + k[6] * r4 + k[7] * r6;
    const double inverse_d = 1.0 / d;
    const double radial = n * inverse_d;
    const double x_distorted = x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
    const double y_distorted = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
    const double fx = intrinsics[0];
    const double fy = intrinsics[1];
    residuals[0] = fx * x_distorted + intrinsics[2] - observed_px_.x();
    residuals[1] = fy * y_distorted + intrinsics[3] - observed_px_.y();
    if (jacobians == nullptr) return true;

    if (jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[0]);
      j << x_distorted, 0.0, 1.0, 0.0,  //
          0.0, y_distorted, 0.0, 1.0;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 8, Eigen::RowMajor>> j(jacobians[1]);
      const double over_d = inverse_d;
      const double n_over_d2 = -n * inverse_d * inverse_d;
      const double radial_terms[6] = {r2 * over_d,    r4 * over_d,    r6 * over_d,
                                      r2 * n_over_d2, r4 * n_over_d2, r6 * n_over_d2};
      const int radial_columns[6] = {0, 1, 4, 5, 6, 7};
      for (int i = 0; i < 6; ++i) {
        j(0, radial_columns[i]) = fx * x * radial_terms[i];
        j(1, radial_columns[i]) = fy * y * radial_terms[i];
      }
      j(0, 2) = fx * 2.0 * x * y;
      j(0, 3) = fx * (r2 + 2.0 * x * x);
      j(1, 2) = fy * (r2 + 2.0 * y * y);
      j(1, 3) = fy * 2.0 * x * y;
    }
    if (jacobians[2] != nullptr) {
      const double dn = k[0] + 2.0 * k[1] * r2 + 3.0 * k[4] * r4;
      const double dd = k[5] + 2.0 * k[6] * r2 + 3.0 * k[7] * r4;
      const double radial_slope = (dn * d - n * dd) * inverse_d * inverse_d;
      Eigen::Matrix2d d_pixel_d_xy;
      d_pixel_d_xy << fx * (radial + 2.0 * x * x * radial_slope + 2.0 * k[2] * y + 6.0 * k[3] * x),
          fx * (2.0 * x * y * radial_slope + 2.0 * k[2] * x + 2.0 * k[3] * y),
          fy * (2.0 * x * y * radial_slope + 2.0 * k[2] * x + 2.0 * k[3] * y),
          fy * (radial + 2.0 * y * y * radial_slope + 6.0 * k[2] * y + 2.0 * k[3] * x);
      Eigen::Matrix<double, 2, 3> d_xy_d_p;
      d_xy_d_p << inverse_z, 0.0, -x * inverse_z,  //
          0.0, inverse_z, -y * inverse_z;
      const Eigen::Matrix<double, 2, 3> d_pixel_d_p = d_pixel_d_xy * d_xy_d_p;
      Eigen::Matrix3d omega_hat;
      omega_hat << 0.0, -omega.z(), omega.y(), omega.z(), 0.0, -omega.x(), -omega.y(), omega.x(), 0.0;
      double a, b;  // (1 − cos θ)/θ², (θ − sin θ)/θ³
      if (theta2 < 1e-8) {
        a = 0.5 - theta2 / 24.0;
        b = 1.0 / 6.0 - theta2 / 120.0;
      } else {
        a = (1.0 - std::cos(theta)) / theta2;
        b = (theta - std::sin(theta)) / (theta2 * theta);
      }
      const Eigen::Matrix3d right_jacobian = Eigen::Matrix3d::Identity() - a * omega_hat + b * omega_hat * omega_hat;
      Eigen::Matrix3d p_hat;
      p_hat << 0.0, -p_in_board_.z(), p_in_board_.y(), p_in_board_.z(), 0.0, -p_in_board_.x(), -p_in_board_.y(),
          p_in_board_.x(), 0.0;
      Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> j(jacobians[2]);
      j.leftCols<3>() = -d_pixel_d_p * rotation * p_hat * right_jacobian;
      j.rightCols<3>() = d_pixel_d_p;
    }
    return true;
  }

 private:
  const Eigen::Vector3d p_in_board_;
  const Eigen::Vector2d observed_px_;
};

}  // namespace opticap::calib
