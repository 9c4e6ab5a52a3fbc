#include "opticap/calib/intrinsic_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "opticap/core/error.h"
#include "reprojection_cost.h"

namespace opticap::calib {

void IntrinsicCalibrationOptions::Check() const {
  auto require = [](bool ok, const char* message) {
    if (!ok) throw core::Error(std::string("intrinsic calibration options: ") + message);
  };
  require(distortion_model == DistortionModel::kOpenCv5 || distortion_model == DistortionModel::kOpenCv8,
          "distortion_model must be the 5- or 8-coefficient model");
  require(min_views >= 3, "min_views must be at least 3");
  require(min_corners_per_view >= 4, "min_corners_per_view must be at least 4 (a homography)");
  require(std::isfinite(loss_scale_px) && loss_scale_px > 0.0, "loss_scale_px must be positive");
  require(std::isfinite(outlier_threshold_sigmas) && outlier_threshold_sigmas > 0.0,
          "outlier_threshold_sigmas must be positive");
  require(std::isfinite(min_outlier_threshold_px) && min_outlier_threshold_px >= 0.0,
          "min_outlier_threshold_px must be >= 0");
  require(max_outlier_rounds >= 0, "max_outlier_rounds must be >= 0");
  require(max_iterations >= 1, "max_iterations must be at least 1");
  require(thread_count >= 1, "thread_count must be at least 1");
  require(std::isfinite(min_normal_spread_deg) && min_normal_spread_deg >= 0.0 && min_normal_spread_deg < 90.0,
          "min_normal_spread_deg must be in [0, 90)");
  require(std::isfinite(max_relative_focal_sigma) && max_relative_focal_sigma > 0.0,
          "max_relative_focal_sigma must be positive");
  require(std::isfinite(min_grid_coverage) && min_grid_coverage >= 0.0 && min_grid_coverage <= 1.0,
          "min_grid_coverage must be in [0, 1]");
}

namespace intrinsics_internal {

// calibrateCamera only gives the start the refinement polishes: its
// closed-form start and one of its iterations put the start close enough,
// and its further iterations (dense in every view's pose) would cost more
// than the whole refinement.
constexpr int kStartIterations = 1;

constexpr int kCoverageColumns = 10;
constexpr int kCoverageRows = 8;

// The median of a Rayleigh distribution (the norm of a 2-D Gaussian error of
// per-axis σ) is σ sqrt(2 ln 2).
const double kRayleighMedianPerSigma = std::sqrt(2.0 * std::numbers::ln2);

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string ViewName(std::span<const BoardView> views, int v) {
  const BoardView& view = views[v];
  return "board view " + std::to_string(v) + (view.source.empty() ? std::string() : " (" + view.source + ")");
}

void CheckView(std::span<const BoardView> views, int v) {
  const BoardView& view = views[v];
  const std::size_t n = view.position_px.size();
  if (view.p_in_board.size() != n || (!view.corner_index.empty() && view.corner_index.size() != n)) {
    throw core::Error(ViewName(views, v) + ": " + std::to_string(n) + " pixels but " +
                      std::to_string(view.p_in_board.size()) + " board points and " +
                      std::to_string(view.corner_index.size()) + " corner indices; give one of each per corner");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!view.position_px[i].allFinite() || !view.p_in_board[i].allFinite()) {
      throw core::Error(ViewName(views, v) + ": corner " + std::to_string(i) + " is not finite");
    }
    if (std::abs(view.p_in_board[i].z()) > 1e-9) {
      throw core::Error(ViewName(views, v) + ": board point " + std::to_string(i) + " is off the board plane (z = " +
                        std::to_string(view.p_in_board[i].z()) + " m); a planar board has z = 0");
    }
  }
}

// Whether a view's board points span the board plane rather than one line
// (a line of corners gives no homography, so no start and no pose).
bool SpansBoardPlane(const BoardView& view) {
  if (view.p_in_board.size() < 3) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& p : view.p_in_board) mean += p.head<2>();
  mean /= static_cast<double>(view.p_in_board.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& p : view.p_in_board) scatter += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
  const Eigen::Vector2d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvalues();
  return eigenvalues[1] > 0.0 && eigenvalues[0] > 1e-6 * eigenvalues[1];
}

struct Corner {
  int view = 0;    // index into the input views
  int corner = 0;  // index into that view's arrays
};

// The problem's unknowns, in the blocks the costs take.
struct Parameters {
  std::array<double, kIntrinsicParameterCount> intrinsics{};
  std::array<double, kDistortionParameterCount> distortion{};
  std::vector<std::array<double, kBoardPoseParameterCount>> cam_from_board;  // per input view
};

// Distortion coefficients held at 0 by the model and options.
std::vector<int> FixedDistortionTerms(const IntrinsicCalibrationOptions& options) {
  std::vector<int> fixed;
  if (options.fix_k3) fixed.push_back(4);
  if (options.distortion_model == DistortionModel::kOpenCv5) {
    for (int k = 5; k < kDistortionParameterCount; ++k) fixed.push_back(k);
  }
  return fixed;
}

std::vector<int> FreeDistortionTerms(const IntrinsicCalibrationOptions& options) {
  const std::vector<int> fixed = FixedDistortionTerms(options);
  std::vector<int> free;
  for (int k = 0; k < kDistortionParameterCount; ++k) {
    if (std::find(fixed.begin(), fixed.end(), k) == fixed.end()) free.push_back(k);
  }
  return free;
}

Eigen::Vector2d ResidualOf(const Parameters& parameters, const BoardView& view, int v, int i) {
  const BoardCornerReprojectionCost cost(view.p_in_board[i], view.position_px[i]);
  Eigen::Vector2d residual;
  cost(parameters.intrinsics.data(), parameters.distortion.data(), parameters.cam_from_board[v].data(),
       residual.data());
  return residual;
}

core::Rigid3 RigidFromAngleAxis(const std::array<double, kBoardPoseParameterCount>& block) {
  const Eigen::Vector3d omega(block[0], block[1], block[2]);
  const double angle = omega.norm();
  core::Rigid3 rigid;
  rigid.rotation =
      angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) : Eigen::Quaterniond::Identity();
  rigid.translation = Eigen::Vector3d(block[3], block[4], block[5]);
  return rigid;
}

// Largest angle between two of the boards' normals in the camera frame,
// each view's pose found alone (IPPE) with a nominal lens: focal length the
// image width, principal point the image centre, no distortion. Boards of
// the same orientation come out parallel whatever the lens, so this tells a
// degenerate set before calibrateCamera, which may fail on one.
double NominalNormalSpread_deg(core::ImageSize image_size, std::span<const BoardView> views,
                               const std::vector<int>& used_views) {
  const double f = image_size.width_px;
  const cv::Matx33d camera_matrix(f, 0.0, 0.5 * (image_size.width_px - 1), 0.0, f, 0.5 * (image_size.height_px - 1),
                                  0.0, 0.0, 1.0);
  std::vector<Eigen::Vector3d> normals;
  for (int v : used_views) {
    const BoardView& view = views[v];
    std::vector<cv::Point3d> board;
    std::vector<cv::Point2d> image;
    for (int i = 0; i < view.CornerCount(); ++i) {
      board.emplace_back(view.p_in_board[i].x(), view.p_in_board[i].y(), 0.0);
      image.emplace_back(view.position_px[i].x(), view.position_px[i].y());
    }
    cv::Vec3d rvec, tvec;
    try {
      if (!cv::solvePnP(board, image, camera_matrix, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) continue;
    } catch (const cv::Exception&) {
      continue;  // e.g. collinear corners; calibrateCamera reports what is wrong
    }
    cv::Matx33d rotation;
    cv::Rodrigues(rvec, rotation);
    normals.emplace_back(rotation(0, 2), rotation(1, 2), rotation(2, 2));
  }
  double spread = 0.0;
  for (std::size_t a = 0; a < normals.size(); ++a) {
    for (std::size_t b = a + 1; b < normals.size(); ++b) {
      spread = std::max(spread, std::acos(std::clamp(normals[a].dot(normals[b]), -1.0, 1.0)));
    }
  }
  return normals.size() < 2 ? 180.0 : spread * 180.0 / std::numbers::pi;
}

void StartFromOpenCv(core::ImageSize image_size, std::span<const BoardView> views, const std::vector<int>& used_views,
                     const IntrinsicCalibrationOptions& options, Parameters& parameters, double& start_rms_px) {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (int v : used_views) {
    const BoardView& view = views[v];
    std::vector<cv::Point3f> board;
    std::vector<cv::Point2f> image;
    for (int i = 0; i < view.CornerCount(); ++i) {
      board.emplace_back(static_cast<float>(view.p_in_board[i].x()), static_cast<float>(view.p_in_board[i].y()), 0.0f);
      image.emplace_back(static_cast<float>(view.position_px[i].x()), static_cast<float>(view.position_px[i].y()));
    }
    object_points.push_back(std::move(board));
    image_points.push_back(std::move(image));
  }
  int flags = 0;
  if (options.distortion_model == DistortionModel::kOpenCv8) flags |= cv::CALIB_RATIONAL_MODEL;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  cv::Mat camera_matrix, distortion;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    start_rms_px = cv::calibrateCamera(object_points, image_points, cv::Size(image_size.width_px, image_size.height_px),
                                       camera_matrix, distortion, rvecs, tvecs, flags,
                                       cv::TermCriteria(cv::TermCriteria::COUNT, kStartIterations, 0.0));
  } catch (const cv::Exception& e) {
    throw core::Error("OpenCV's calibrateCamera found no start from " + std::to_string(used_views.size()) +
                      " board views (" + e.err + "); check that the corners match their board points");
  }
  if (!std::isfinite(start_rms_px) || camera_matrix.empty() || !cv::checkRange(camera_matrix) ||
      !cv::checkRange(distortion)) {
    throw core::Error("OpenCV's calibrateCamera gave no finite start from " + std::to_string(used_views.size()) +
                      " board views; check that the corners match their board points");
  }
  camera_matrix.convertTo(camera_matrix, CV_64F);
  distortion.convertTo(distortion, CV_64F);
  parameters.intrinsics = {camera_matrix.at<double>(0, 0), camera_matrix.at<double>(1, 1),
                           camera_matrix.at<double>(0, 2), camera_matrix.at<double>(1, 2)};
  parameters.distortion.fill(0.0);
  const int count = std::min<int>(static_cast<int>(distortion.total()), kDistortionParameterCount);
  for (int k = 0; k < count; ++k) parameters.distortion[k] = distortion.ptr<double>()[k];
  for (int k : FixedDistortionTerms(options)) parameters.distortion[k] = 0.0;
  for (std::size_t u = 0; u < used_views.size(); ++u) {
    cv::Mat r, t;
    rvecs[u].convertTo(r, CV_64F);
    tvecs[u].convertTo(t, CV_64F);
    auto& block = parameters.cam_from_board[used_views[u]];
    for (int k = 0; k < 3; ++k) {
      block[k] = r.ptr<double>()[k];
      block[3 + k] = t.ptr<double>()[k];
    }
  }
}

struct SolveOutcome {
  int iterations = 0;
  bool converged = false;
};

SolveOutcome Refine(std::span<const BoardView> views, const std::vector<Corner>& inliers,
                    const std::vector<int>& used_views, const IntrinsicCalibrationOptions& options,
                    Parameters& parameters) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss huber(options.loss_scale_px);
  ceres::LossFunction* loss = options.robust_loss ? &huber : nullptr;
  for (const Corner& c : inliers) {
    const BoardView& view = views[c.view];
    problem.AddResidualBlock(
        new BoardCornerReprojectionAnalyticCost(view.p_in_board[c.corner], view.position_px[c.corner]), loss,
        parameters.intrinsics.data(), parameters.distortion.data(), parameters.cam_from_board[c.view].data());
  }
  const std::vector<int> fixed = FixedDistortionTerms(options);
  if (!fixed.empty()) {
    problem.SetManifold(parameters.distortion.data(), new ceres::SubsetManifold(kDistortionParameterCount, fixed));
  }

  // The poses are independent of one another given the lens: eliminate them
  // first (Schur complement), leaving a dense system in the lens terms.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int v : used_views) ordering->AddElementToGroup(parameters.cam_from_board[v].data(), 0);
  ordering->AddElementToGroup(parameters.intrinsics.data(), 1);
  ordering->AddElementToGroup(parameters.distortion.data(), 1);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.linear_solver_ordering = ordering;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.max_num_iterations = options.max_iterations;
  // Where the cost stops changing measurably; PolishWithGaussNewton takes
  // the parameters the rest of the way.
  solver_options.function_tolerance = 1e-10;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.num_threads = options.thread_count;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw core::Error("the intrinsics refinement failed (" + summary.message + ")");
  }
  return {static_cast<int>(summary.iterations.size()) - 1, summary.termination_type == ceres::CONVERGENCE};
}

// The normal equations of the problem, weighted by w_i per corner:
//   H = Σ w_i J_iᵀ J_i = [A B; Bᵀ C],  g = Σ w_i J_iᵀ r_i = [g_lens; g_v],
// lens terms first (the free ones), then 6 per view; C is block-diagonal
// (one 6 x 6 block per view), B one lens x 6 block per view.
struct NormalEquations {
  Eigen::MatrixXd a;
  Eigen::VectorXd g_lens;
  std::vector<Eigen::MatrixXd> b;                   // per input view
  std::vector<Eigen::Matrix<double, 6, 6>> c;       // per input view
  std::vector<Eigen::Matrix<double, 6, 1>> g_pose;  // per input view
};

// Huber weights (the loss's derivative ρ'(|r|²)) when robust; 1 otherwise.
bool BuildNormalEquations(std::span<const BoardView> views, const std::vector<Corner>& inliers,
                          const std::vector<int>& used_views, const std::vector<int>& free_distortion,
                          const Parameters& parameters, bool robust, double loss_scale_px, NormalEquations& n) {
  const int lens_count = kIntrinsicParameterCount + static_cast<int>(free_distortion.size());
  n.a = Eigen::MatrixXd::Zero(lens_count, lens_count);
  n.g_lens = Eigen::VectorXd::Zero(lens_count);
  n.b.assign(views.size(), Eigen::MatrixXd());
  n.c.assign(views.size(), Eigen::Matrix<double, 6, 6>::Zero());
  n.g_pose.assign(views.size(), Eigen::Matrix<double, 6, 1>::Zero());
  for (int v : used_views) n.b[v] = Eigen::MatrixXd::Zero(lens_count, kBoardPoseParameterCount);
  Eigen::Matrix<double, 2, kIntrinsicParameterCount, Eigen::RowMajor> d_intrinsics;
  Eigen::Matrix<double, 2, kDistortionParameterCount, Eigen::RowMajor> d_distortion;
  Eigen::Matrix<double, 2, kBoardPoseParameterCount, Eigen::RowMajor> d_pose;
  Eigen::MatrixXd j_lens(2, lens_count);
  for (const Corner& corner : inliers) {
    const BoardView& view = views[corner.view];
    const BoardCornerReprojectionAnalyticCost cost(view.p_in_board[corner.corner], view.position_px[corner.corner]);
    const double* blocks[] = {parameters.intrinsics.data(), parameters.distortion.data(),
                              parameters.cam_from_board[corner.view].data()};
    double* jacobians[] = {d_intrinsics.data(), d_distortion.data(), d_pose.data()};
    Eigen::Vector2d residual;
    if (!cost.Evaluate(blocks, residual.data(), jacobians)) return false;
    const double norm = residual.norm();
    const double w = robust && norm > loss_scale_px ? loss_scale_px / norm : 1.0;
    j_lens.leftCols(kIntrinsicParameterCount) = d_intrinsics;
    for (std::size_t k = 0; k < free_distortion.size(); ++k) {
      j_lens.col(kIntrinsicParameterCount + k) = d_distortion.col(free_distortion[k]);
    }
    n.a.noalias() += w * j_lens.transpose() * j_lens;
    n.g_lens.noalias() += w * j_lens.transpose() * residual;
    n.b[corner.view].noalias() += w * j_lens.transpose() * d_pose;
    n.c[corner.view].noalias() += w * d_pose.transpose() * d_pose;
    n.g_pose[corner.view].noalias() += w * d_pose.transpose() * residual;
  }
  return true;
}

// S = A − Σ_v B_v C_v⁻¹ B_vᵀ (the poses eliminated) and, when rhs is
// given, r = g_lens − Σ_v B_v C_v⁻¹ g_v. False when a view's C_v is singular.
bool ReducedSystem(const NormalEquations& n, const std::vector<int>& used_views, Eigen::MatrixXd& schur,
                   Eigen::VectorXd* rhs) {
  schur = n.a;
  if (rhs) *rhs = n.g_lens;
  for (int v : used_views) {
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> c_inverse(n.c[v]);
    if (c_inverse.info() != Eigen::Success || !(c_inverse.vectorD().minCoeff() > 0.0)) return false;
    schur.noalias() -= n.b[v] * c_inverse.solve(n.b[v].transpose());
    if (rhs) rhs->noalias() -= n.b[v] * c_inverse.solve(n.g_pose[v]);
  }
  return true;
}

// The inverse of a symmetric positive definite S, scaled to unit diagonal
// before inverting: focal lengths (1e3 px) and distortion terms (1e-2)
// differ by orders of magnitude. False when S is singular.
bool InverseOf(const Eigen::MatrixXd& schur, Eigen::MatrixXd& inverse) {
  const Eigen::VectorXd diagonal = schur.diagonal();
  if (!(diagonal.minCoeff() > 0.0)) return false;
  const Eigen::VectorXd scale = diagonal.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd normalised = scale.asDiagonal() * schur * scale.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normalised);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-14)) return false;
  inverse = scale.asDiagonal() * ldlt.solve(Eigen::MatrixXd::Identity(schur.rows(), schur.cols())) * scale.asDiagonal();
  return inverse.allFinite();
}

// Gauss-Newton steps on the robust cost (Huber weights, iteratively
// reweighted) from the solver's minimum. The trust-region solver stops once
// its steps no longer lower the cost measurably, which at this cost's size
// (its rounding about 1e-15 of it) leaves the weakly determined terms (k3,
// the poses) a few 1e-9 from the minimum, differently for another order of
// the views or thread count. Its gradient still points there: these steps
// take the parameters to where it vanishes, to rounding.
void PolishWithGaussNewton(std::span<const BoardView> views, const std::vector<Corner>& inliers,
                           const std::vector<int>& used_views, const std::vector<int>& free_distortion, bool robust,
                           double loss_scale_px, Parameters& parameters) {
  // The Huber cost, Σ ρ(|r|²) / 2 (or the plain one).
  if (!robust) loss_scale_px = std::numeric_limits<double>::infinity();
  auto cost = [&](const Parameters& at) {
    double sum = 0.0;
    for (const Corner& c : inliers) {
      const double norm = ResidualOf(at, views[c.view], c.view, c.corner).norm();
      sum += norm <= loss_scale_px ? norm * norm : 2.0 * loss_scale_px * norm - loss_scale_px * loss_scale_px;
    }
    return 0.5 * sum;
  };
  constexpr int kSteps = 2;
  const double start_cost = cost(parameters);
  const Parameters start = parameters;
  for (int step = 0; step < kSteps; ++step) {
    NormalEquations n;
    Eigen::MatrixXd schur, inverse;
    Eigen::VectorXd rhs;
    if (!BuildNormalEquations(views, inliers, used_views, free_distortion, parameters, robust, loss_scale_px, n) ||
        !ReducedSystem(n, used_views, schur, &rhs) || !InverseOf(schur, inverse)) {
      return;  // degenerate: the covariance below says so
    }
    const Eigen::VectorXd d_lens = -(inverse * rhs);
    if (!d_lens.allFinite()) return;
    for (int k = 0; k < kIntrinsicParameterCount; ++k) parameters.intrinsics[k] += d_lens[k];
    for (std::size_t k = 0; k < free_distortion.size(); ++k) {
      parameters.distortion[free_distortion[k]] += d_lens[kIntrinsicParameterCount + k];
    }
    for (int v : used_views) {
      const Eigen::Matrix<double, 6, 1> d_pose = -n.c[v].ldlt().solve(n.g_pose[v] + n.b[v].transpose() * d_lens);
      for (int k = 0; k < kBoardPoseParameterCount; ++k) parameters.cam_from_board[v][k] += d_pose[k];
    }
  }
  // Only ever a polish: should the solver have stopped far from the minimum
  // (max_iterations), undamped steps could overshoot.
  if (!(cost(parameters) <= start_cost * (1.0 + 1e-12))) parameters = start;
}

// The lens terms' covariance with the poses marginalised out,
//   Σ_lens = σ² (A − Σ_v B_v C_v⁻¹ B_vᵀ)⁻¹,
// from the plain residuals' Jacobian: the inliers lie where the Huber loss
// is quadratic, or nearly all of them do.
bool LensCovariance(std::span<const BoardView> views, const std::vector<Corner>& inliers,
                    const std::vector<int>& used_views, const std::vector<int>& free_distortion,
                    const Parameters& parameters, double sigma2, Eigen::MatrixXd& covariance) {
  NormalEquations n;
  Eigen::MatrixXd schur, inverse;
  if (!BuildNormalEquations(views, inliers, used_views, free_distortion, parameters, false, 0.0, n) ||
      !ReducedSystem(n, used_views, schur, nullptr) || !InverseOf(schur, inverse)) {
    return false;
  }
  covariance = sigma2 * inverse;
  return covariance.allFinite();
}

double HullArea(std::vector<Eigen::Vector2d> points) {
  if (points.size() < 3) return 0.0;
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return (p.x() - o.x()) * (q.y() - o.y()) - (p.y() - o.y()) * (q.x() - o.x());
  };
  // Andrew's monotone chain.
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  double area = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& p = hull[i];
    const Eigen::Vector2d& q = hull[(i + 1) % hull.size()];
    area += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * std::abs(area);
}

}  // namespace intrinsics_internal

IntrinsicCalibrationReport CalibrateIntrinsics(core::ImageSize image_size, std::span<const BoardView> views,
                                               const IntrinsicCalibrationOptions& options) {
  namespace in = intrinsics_internal;
  options.Check();
  if (image_size.width_px <= 0 || image_size.height_px <= 0) {
    throw core::Error("intrinsic calibration: image size " + std::to_string(image_size.width_px) + " x " +
                      std::to_string(image_size.height_px) + " px is not positive");
  }
  const int view_count = static_cast<int>(views.size());
  for (int v = 0; v < view_count; ++v) in::CheckView(views, v);

  IntrinsicCalibrationReport report;
  report.views.resize(view_count);
  std::vector<int> used_views;
  for (int v = 0; v < view_count; ++v) {
    if (views[v].CornerCount() >= options.min_corners_per_view && in::SpansBoardPlane(views[v])) {
      used_views.push_back(v);
    }
  }
  auto require_views = [&](const std::string& what) {
    if (static_cast<int>(used_views.size()) >= options.min_views) return;
    const int short_views = view_count - static_cast<int>(used_views.size());
    std::string message = std::to_string(used_views.size()) + " board views with at least " +
                          std::to_string(options.min_corners_per_view) + " corners off one line" + what;
    if (short_views > 0) message += " (" + std::to_string(short_views) + " more with fewer or on one line)";
    message += ", need at least " + std::to_string(options.min_views) +
               " spread over the image: add views with the whole board in sight";
    throw core::Error(message);
  };
  require_views("");

  const double spread_deg = in::NominalNormalSpread_deg(image_size, views, used_views);
  if (spread_deg < options.min_normal_spread_deg) {
    throw core::Error("the boards of all " + std::to_string(used_views.size()) +
                      " views face the same way (normals within " + in::Fixed(spread_deg, 1) +
                      " deg of one another): the focal length cannot be told from these "
                      "views; tilt the board by 20 deg or more, in different directions");
  }

  in::Parameters parameters;
  parameters.cam_from_board.assign(view_count, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  in::StartFromOpenCv(image_size, views, used_views, options, parameters, report.start_rms_px);

  // Rounds of solve, then rejection of the corners beyond the threshold.
  std::vector<std::vector<bool>> outlier(view_count);
  for (int v = 0; v < view_count; ++v) outlier[v].assign(views[v].CornerCount(), false);
  std::vector<in::Corner> inliers;
  in::SolveOutcome last;
  for (int round = 0;; ++round) {
    inliers.clear();
    for (int v : used_views) {
      for (int i = 0; i < views[v].CornerCount(); ++i) {
        if (!outlier[v][i]) inliers.push_back({v, i});
      }
    }
    last = in::Refine(views, inliers, used_views, options, parameters);
    in::PolishWithGaussNewton(views, inliers, used_views, in::FreeDistortionTerms(options), options.robust_loss,
                              options.loss_scale_px, parameters);
    report.iterations += last.iterations;
    if (round >= options.max_outlier_rounds) break;

    std::vector<double> errors;
    for (int v : used_views) {
      for (int i = 0; i < views[v].CornerCount(); ++i) {
        errors.push_back(in::ResidualOf(parameters, views[v], v, i).norm());
      }
    }
    std::vector<double> sorted = errors;
    const std::size_t middle = sorted.size() / 2;
    std::nth_element(sorted.begin(), sorted.begin() + middle, sorted.end());
    const double sigma = sorted[middle] / in::kRayleighMedianPerSigma;
    const double threshold = std::max(options.outlier_threshold_sigmas * sigma, options.min_outlier_threshold_px);
    bool changed = false;
    std::size_t e = 0;
    for (int v : used_views) {
      for (int i = 0; i < views[v].CornerCount(); ++i, ++e) {
        const bool is_outlier = errors[e] > threshold;
        changed |= is_outlier != outlier[v][i];
        outlier[v][i] = is_outlier;
      }
    }
    // A view left with too few inliers says too little about its pose.
    std::vector<int> kept;
    for (int v : used_views) {
      const int inlier_count = static_cast<int>(std::count(outlier[v].begin(), outlier[v].end(), false));
      if (inlier_count >= options.min_corners_per_view) {
        kept.push_back(v);
      } else {
        changed = true;
      }
    }
    used_views = kept;
    require_views(" left after outlier rejection");
    report.outlier_rounds = round + 1;
    if (!changed) break;
  }
  report.converged = last.converged;

  // Residuals, per view and overall.
  double sum_squared = 0.0;
  std::vector<Eigen::Vector2d> inlier_pixels;
  for (int v : used_views) {
    IntrinsicViewResult& result = report.views[v];
    result.used = true;
    result.cam_from_board = in::RigidFromAngleAxis(parameters.cam_from_board[v]);
    double view_sum = 0.0;
    for (int i = 0; i < views[v].CornerCount(); ++i) {
      if (outlier[v][i]) {
        result.outliers.push_back(i);
        continue;
      }
      view_sum += in::ResidualOf(parameters, views[v], v, i).squaredNorm();
      ++result.corners_used;
      inlier_pixels.push_back(views[v].position_px[i]);
    }
    result.rms_px = std::sqrt(view_sum / result.corners_used);
    sum_squared += view_sum;
    report.corners_used += result.corners_used;
    report.corners_rejected += static_cast<int>(result.outliers.size());
  }
  report.views_used = static_cast<int>(used_views.size());

  const std::vector<int> free_distortion = in::FreeDistortionTerms(options);
  report.parameter_count = kIntrinsicParameterCount + static_cast<int>(free_distortion.size()) +
                           kBoardPoseParameterCount * report.views_used;
  const int dof = 2 * report.corners_used - report.parameter_count;
  if (dof <= 0) {
    throw core::Error(std::to_string(report.corners_used) + " corners in " + std::to_string(report.views_used) +
                      " board views do not determine " + std::to_string(report.parameter_count) +
                      " parameters: add views");
  }
  report.rms_px = std::sqrt(sum_squared / report.corners_used);
  report.residual_sigma_px = std::sqrt(sum_squared / dof);

  report.intrinsics.fx_px = parameters.intrinsics[0];
  report.intrinsics.fy_px = parameters.intrinsics[1];
  report.intrinsics.cx_px = parameters.intrinsics[2];
  report.intrinsics.cy_px = parameters.intrinsics[3];
  report.distortion = core::Distortion::FromCoefficients(parameters.distortion.data(), kDistortionParameterCount);

  static const char* const kDistortionNames[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  report.parameter_names = {"fx", "fy", "cx", "cy"};
  for (int k : free_distortion) report.parameter_names.push_back(kDistortionNames[k]);
  if (!in::LensCovariance(views, inliers, used_views, free_distortion, parameters,
                          report.residual_sigma_px * report.residual_sigma_px, report.covariance)) {
    throw core::Error("the lens parameters cannot be told apart from these " + std::to_string(report.views_used) +
                      " board views (singular normal equations): the focal length cannot be told from them; "
                      "add views with the board tilted in different directions");
  }
  report.stddev = report.covariance.diagonal().cwiseSqrt();
  const double focal_ratio =
      std::max(report.stddev[0] / report.intrinsics.fx_px, report.stddev[1] / report.intrinsics.fy_px);
  if (!(focal_ratio <= options.max_relative_focal_sigma)) {
    throw core::Error(
        "the focal length cannot be told from these " + std::to_string(report.views_used) + " board views (1 sigma " +
        in::Fixed(100.0 * focal_ratio, 2) + " % of it, at most " +
        in::Fixed(100.0 * options.max_relative_focal_sigma, 2) +
        " % allowed): add views with the board tilted in different directions and at different distances");
  }

  // Coverage of the image.
  std::vector<bool> cell(in::kCoverageColumns * in::kCoverageRows, false);
  for (const Eigen::Vector2d& p : inlier_pixels) {
    const int column =
        std::clamp(static_cast<int>(std::floor((p.x() + 0.5) / image_size.width_px * in::kCoverageColumns)), 0,
                   in::kCoverageColumns - 1);
    const int row = std::clamp(static_cast<int>(std::floor((p.y() + 0.5) / image_size.height_px * in::kCoverageRows)),
                               0, in::kCoverageRows - 1);
    cell[row * in::kCoverageColumns + column] = true;
  }
  report.grid_coverage = static_cast<double>(std::count(cell.begin(), cell.end(), true)) / cell.size();
  report.hull_coverage =
      in::HullArea(inlier_pixels) / (static_cast<double>(image_size.width_px) * image_size.height_px);
  if (report.grid_coverage < options.min_grid_coverage) {
    report.warnings.push_back("the corners reach " + in::Fixed(100.0 * report.grid_coverage, 0) + " % of a " +
                              std::to_string(in::kCoverageColumns) + " x " + std::to_string(in::kCoverageRows) +
                              " grid over the image (their hull " + in::Fixed(100.0 * report.hull_coverage, 0) +
                              " % of it): the distortion is extrapolated beyond them; add views with the board "
                              "near the image borders and corners");
  }
  if (!report.converged) {
    report.warnings.push_back("the refinement stopped after " + std::to_string(last.iterations) +
                              " iterations before meeting its tolerances; raise max_iterations");
  }
  return report;
}

}  // namespace opticap::calib
