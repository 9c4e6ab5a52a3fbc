#include "opticap/calib/board_extrinsics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/normal_prior.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>
#include <ceres/solver.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "opticap/core/error.h"
#include "opticap/core/parallel_for.h"
#include "board_pose.h"
#include "reprojection_cost.h"

namespace opticap::calib {
namespace board_extrinsics_internal {

// A camera's intrinsics block: fx, fy, cx, cy, then the distortion in
// OpenCV's order (the intrinsics 4 + distortion 8 of reprojection_cost.h,
// side by side), which is also the order of IntrinsicPrior's names.
constexpr int kLensParameterCount = kIntrinsicParameterCount + kDistortionParameterCount;
using LensBlock = std::array<double, kLensParameterCount>;

LensBlock LensOf(const core::Camera& camera) {
  const core::Intrinsics& k = camera.intrinsics;
  const std::array<double, 8> d = camera.distortion.Coefficients();
  return {k.fx_px, k.fy_px, k.cx_px, k.cy_px, d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7]};
}

void SetLens(const LensBlock& lens, core::Camera* camera) {
  camera->intrinsics.fx_px = lens[0];
  camera->intrinsics.fy_px = lens[1];
  camera->intrinsics.cx_px = lens[2];
  camera->intrinsics.cy_px = lens[3];
  camera->distortion = core::Distortion::FromCoefficients(lens.data() + kIntrinsicParameterCount, 8);
}

int LensIndexOf(const std::string& name) {
  static const char* const kNames[kLensParameterCount] = {"fx", "fy", "cx", "cy", "k1", "k2",
                                                          "p1", "p2", "k3", "k4", "k5", "k6"};
  for (int i = 0; i < kLensParameterCount; ++i) {
    if (name == kNames[i]) return i;
  }
  return -1;
}

// One corner's reprojection in the rig adjustment:
//   p_in_rig = rig_from_board · p_in_board
//   p_in_cam = R (p_in_rig − c)              (R = cam_from_rig, c its centre)
//   r = PixelFromCameraPoint(lens, p_in_cam) − observed   (reprojection_cost.h)
// Camera block: [qx qy qz qw cx cy cz] (Eigen's quaternion order), so that
// its tangent is the covariance's [δ/2, c]; board block: [qx qy qz qw t]
// (rig_from_board). kFreeLens adds the lens block between them.
template <bool kFreeLens>
struct RigCornerReprojection {
  Eigen::Vector3d p_in_board;
  Eigen::Vector2d observed_px;
  LensBlock lens;

  template <typename T>
  bool Project(const T* camera, const T* lens_block, const T* board, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> cam_from_rig(camera);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> centre(camera + 4);
    const Eigen::Map<const Eigen::Quaternion<T>> rig_from_board(board);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(board + 4);
    const Eigen::Matrix<T, 3, 1> p_in_rig = rig_from_board * p_in_board.cast<T>() + translation;
    const Eigen::Matrix<T, 3, 1> p_in_cam = cam_from_rig * (p_in_rig - centre);
    if (!(p_in_cam.z() > T(1e-6))) return false;
    T pixel[2];
    PixelFromCameraPoint(lens_block, lens_block + kIntrinsicParameterCount, p_in_cam.data(), pixel);
    residual[0] = pixel[0] - observed_px.x();
    residual[1] = pixel[1] - observed_px.y();
    return true;
  }

  template <typename T>
  bool operator()(const T* camera, const T* board, T* residual) const requires(!kFreeLens) {
    T k[kLensParameterCount];
    for (int i = 0; i < kLensParameterCount; ++i) k[i] = T(lens[static_cast<std::size_t>(i)]);
    return Project(camera, k, board, residual);
  }

  template <typename T>
  bool operator()(const T* camera, const T* lens_block, const T* board, T* residual) const requires(kFreeLens) {
    return Project(camera, lens_block, board, residual);
  }
};

struct View {
  int camera = 0;  // index in name order
  int frame = 0;   // index into Workspace::frames
  std::string source;
  std::vector<Eigen::Vector3d> p_in_board;
  std::vector<Eigen::Vector2d> position_px;
  std::vector<bool> corner_active;
  core::Rigid3 cam_from_board;
  bool usable = false;  // enough corners and a PnP pose
  bool active = false;  // in the adjustment

  int ActiveCorners() const {
    return static_cast<int>(std::count(corner_active.begin(), corner_active.end(), true));
  }
};

struct CameraState {
  std::array<double, 7> block{};  // qx qy qz qw (cam_from_rig), centre in rig
  LensBlock lens{};
  std::vector<int> free_lens;  // indices of the lens block refined

  void Set(const core::Rigid3& cam_from_rig) {
    const Eigen::Quaterniond q = cam_from_rig.rotation.normalized();
    const Eigen::Vector3d c = -(q.conjugate() * cam_from_rig.translation);
    block = {q.x(), q.y(), q.z(), q.w(), c.x(), c.y(), c.z()};
  }
  core::Rigid3 CamFromRig() const {
    const Eigen::Quaterniond q = Eigen::Quaterniond(block[3], block[0], block[1], block[2]).normalized();
    return {q, -(q * Eigen::Vector3d(block[4], block[5], block[6]))};
  }
};

struct FrameState {
  std::int64_t frame = 0;
  std::vector<int> views;         // by camera
  std::array<double, 7> block{};  // qx qy qz qw (rig_from_board), translation
  bool active = false;

  void Set(const core::Rigid3& rig_from_board) {
    const Eigen::Quaterniond q = rig_from_board.rotation.normalized();
    const Eigen::Vector3d& t = rig_from_board.translation;
    block = {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()};
  }
};

struct Workspace {
  std::vector<core::Camera> cameras;  // by name
  std::vector<int> views_given;       // per camera
  std::vector<CameraState> states;
  std::vector<View> views;  // by frame, then camera
  std::vector<FrameState> frames;
};

std::string CameraList(const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + names[i];
  return list;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

// Cameras by name, views by frame then camera; malformed input throws.
Workspace PrepareWorkspace(std::span<const core::Camera> cameras_given,
                           std::span<const std::vector<BoardView>> views_given,
                           const BoardExtrinsicsOptions& options) {
  if (cameras_given.size() != views_given.size()) {
    throw core::Error("board extrinsics: " + std::to_string(cameras_given.size()) + " cameras but " +
                      std::to_string(views_given.size()) + " lists of views; give one list per camera");
  }
  if (cameras_given.size() < 2) throw core::Error("board extrinsics: needs at least two cameras");
  std::vector<int> order(cameras_given.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return cameras_given[a].name < cameras_given[b].name; });
  Workspace w;
  std::map<core::CameraId, int> ids;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const core::Camera& camera = cameras_given[order[i]];
    if (i > 0 && camera.name == w.cameras.back().name) {
      throw core::Error("board extrinsics: camera name " + camera.name + " given twice");
    }
    if (!ids.emplace(camera.id, static_cast<int>(i)).second) {
      throw core::Error("board extrinsics: camera id " + std::to_string(camera.id.value()) + " given twice");
    }
    if (!(camera.intrinsics.fx_px > 0.0) || !(camera.intrinsics.fy_px > 0.0)) {
      throw core::Error(camera.name + ": has no calibrated intrinsics (focal length not positive); calibrate them "
                                      "from its board views first");
    }
    w.cameras.push_back(camera);
  }
  const int camera_count = static_cast<int>(w.cameras.size());
  // (frame, camera, given view) sorted.
  std::vector<std::array<std::int64_t, 3>> keys;
  w.views_given.assign(camera_count, 0);
  for (int c = 0; c < camera_count; ++c) {
    const std::vector<BoardView>& list = views_given[order[c]];
    w.views_given[c] = static_cast<int>(list.size());
    for (std::size_t v = 0; v < list.size(); ++v) keys.push_back({list[v].frame, c, static_cast<std::int64_t>(v)});
  }
  std::sort(keys.begin(), keys.end());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const int c = static_cast<int>(keys[k][1]);
    const std::string& name = w.cameras[c].name;
    const BoardView& given = views_given[order[c]][static_cast<std::size_t>(keys[k][2])];
    if (k > 0 && keys[k - 1][0] == keys[k][0] && keys[k - 1][1] == keys[k][1]) {
      throw core::Error(name + ": frame " + std::to_string(given.frame) + " given twice (" + given.source + ")");
    }
    const std::size_t n = given.position_px.size();
    if (given.p_in_board.size() != n || (!given.corner_index.empty() && given.corner_index.size() != n)) {
      throw core::Error(name + ": view " + given.source + " has corner arrays of different lengths");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!given.p_in_board[i].allFinite() || !given.position_px[i].allFinite() ||
          std::abs(given.p_in_board[i].z()) > 1e-9) {
        throw core::Error(name + ": view " + given.source +
                          " has a non-finite corner or a board point off the board plane (z = 0)");
      }
    }
    if (w.frames.empty() || w.frames.back().frame != given.frame) {
      w.frames.emplace_back();
      w.frames.back().frame = given.frame;
    }
    View view;
    view.camera = c;
    view.frame = static_cast<int>(w.frames.size()) - 1;
    view.source = given.source;
    view.p_in_board = given.p_in_board;
    view.position_px = given.position_px;
    view.corner_active.assign(n, true);
    view.usable = static_cast<int>(n) >= options.min_corners_per_view;
    w.frames.back().views.push_back(static_cast<int>(w.views.size()));
    w.views.push_back(std::move(view));
  }
  w.states.resize(camera_count);
  for (int c = 0; c < camera_count; ++c) w.states[c].lens = LensOf(w.cameras[c]);
  return w;
}

// cam_from_board of one view: IPPE on the undistorted corners, then the
// corners' reprojection minimised with the camera's lens held fixed.
// false when no pose is found.
bool ViewPose(const core::Camera& camera, View& view) {
  const auto ippe = internal::BoardPoseByIppe(camera, view.p_in_board, view.position_px);
  if (!ippe) return false;
  std::array<double, kBoardPoseParameterCount> pose = *ippe;
  LensBlock lens = LensOf(camera);
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  for (std::size_t i = 0; i < view.position_px.size(); ++i) {
    problem.AddResidualBlock(new BoardCornerReprojectionAnalyticCost(view.p_in_board[i], view.position_px[i]),
                             nullptr, lens.data(), lens.data() + kIntrinsicParameterCount, pose.data());
  }
  problem.SetParameterBlockConstant(lens.data());
  problem.SetParameterBlockConstant(lens.data() + kIntrinsicParameterCount);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = 50;
  solver_options.function_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  const Eigen::Vector3d omega(pose[0], pose[1], pose[2]);
  const double angle = omega.norm();
  view.cam_from_board.rotation =
      angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) : Eigen::Quaterniond::Identity();
  view.cam_from_board.translation = Eigen::Vector3d(pose[3], pose[4], pose[5]);
  return view.cam_from_board.translation.allFinite() && view.cam_from_board.rotation.coeffs().allFinite();
}

double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a * b.conjugate()).angle();
}

// A robust average of relative poses: the pose whose median distance to
// the others is smallest, then the mean of the poses near it. Distance:
// rotation angle plus translation difference over the median baseline.
core::Rigid3 RobustMean(const std::vector<core::Rigid3>& poses) {
  const std::size_t n = poses.size();
  std::vector<double> lengths;
  for (const core::Rigid3& pose : poses) lengths.push_back(pose.translation.norm());
  const double baseline = std::max(Median(lengths), 1e-3);
  const auto distance = [&](std::size_t i, std::size_t j) {
    return RotationAngle(poses[i].rotation, poses[j].rotation) +
           (poses[i].translation - poses[j].translation).norm() / baseline;
  };
  std::size_t best = 0;
  double best_median = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> d;
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i) d.push_back(distance(i, j));
    }
    const double median = Median(d);
    if (median < best_median) {
      best_median = median;
      best = i;
    }
  }
  const double threshold = 3.0 * best_median + 1e-9;
  Eigen::Vector4d quaternion_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  int count = 0;
  const Eigen::Vector4d reference = poses[best].rotation.coeffs();
  for (std::size_t i = 0; i < n; ++i) {
    if (i != best && distance(best, i) > threshold) continue;
    Eigen::Vector4d q = poses[i].rotation.coeffs();
    if (q.dot(reference) < 0.0) q = -q;
    quaternion_sum += q;
    translation_sum += poses[i].translation;
    ++count;
  }
  Eigen::Quaterniond mean(quaternion_sum / count);
  return {mean.normalized(), translation_sum / count};
}

// Every camera needs a usable view, and a frame shared with another camera.
// shared[a][b]: pairs of views (of a, of b) in the frames both saw.
using SharedViews = std::vector<std::vector<std::vector<std::pair<int, int>>>>;

SharedViews SharedViewsOf(const Workspace& w, const BoardExtrinsicsOptions& options) {
  const int camera_count = static_cast<int>(w.cameras.size());
  std::vector<int> usable(camera_count, 0);
  for (const View& view : w.views) usable[view.camera] += view.usable ? 1 : 0;
  for (int c = 0; c < camera_count; ++c) {
    if (usable[c] == 0) {
      throw core::Error(w.cameras[c].name + ": none of its " + std::to_string(w.views_given[c]) +
                        " board views has a pose from " + std::to_string(options.min_corners_per_view) +
                        " corners or more; hold the board closer to it, whole in its image");
    }
  }
  SharedViews shared(camera_count, std::vector<std::vector<std::pair<int, int>>>(camera_count));
  for (const FrameState& frame : w.frames) {
    for (std::size_t a = 0; a < frame.views.size(); ++a) {
      for (std::size_t b = a + 1; b < frame.views.size(); ++b) {
        const int va = frame.views[a];
        const int vb = frame.views[b];
        if (!w.views[va].usable || !w.views[vb].usable) continue;
        shared[w.views[va].camera][w.views[vb].camera].push_back({va, vb});
        shared[w.views[vb].camera][w.views[va].camera].push_back({vb, va});
      }
    }
  }
  for (int c = 0; c < camera_count; ++c) {
    bool any = false;
    for (int d = 0; d < camera_count; ++d) any = any || !shared[c][d].empty();
    if (!any) {
      throw core::Error(w.cameras[c].name + ": shares no board frame with any other camera (" +
                        std::to_string(usable[c]) + " usable views, all seen by it alone); hold the board where " +
                        w.cameras[c].name + " and a neighbour both see it whole");
    }
  }
  return shared;
}

// Initial cam_from_rig of every camera: the pose graph's links along a
// maximum spanning tree (weight: shared frames) grown from the gauge camera
// (Prim; ties go to the lower camera indices).
void InitialCameraPoses(const SharedViews& shared, Workspace& w) {
  const int camera_count = static_cast<int>(w.cameras.size());
  std::vector<bool> in_tree(camera_count, false);
  std::vector<core::Rigid3> cam_from_rig(camera_count);
  in_tree[0] = true;
  for (int added = 1; added < camera_count; ++added) {
    int best_parent = -1, best_child = -1, best_count = 0;
    for (int i = 0; i < camera_count; ++i) {
      if (!in_tree[i]) continue;
      for (int j = 0; j < camera_count; ++j) {
        const int count = static_cast<int>(shared[i][j].size());
        if (!in_tree[j] && count > best_count) {
          best_count = count;
          best_parent = i;
          best_child = j;
        }
      }
    }
    if (best_child < 0) {
      std::vector<std::string> connected, apart;
      for (int i = 0; i < camera_count; ++i) (in_tree[i] ? connected : apart).push_back(w.cameras[i].name);
      throw core::Error(apart.front() + ": shares no board frame with any of " + CameraList(connected) +
                        " (cameras " + CameraList(apart) + " see the board only among themselves); hold the board "
                        "where " + apart.front() + " and one of those cameras both see it");
    }
    // child_from_parent = child_from_board · (parent_from_board)⁻¹ per frame.
    std::vector<core::Rigid3> relative;
    for (const auto& [parent_view, child_view] : shared[best_parent][best_child]) {
      relative.push_back(w.views[child_view].cam_from_board * w.views[parent_view].cam_from_board.Inverse());
    }
    cam_from_rig[best_child] = RobustMean(relative) * cam_from_rig[best_parent];
    in_tree[best_child] = true;
  }
  for (int c = 0; c < camera_count; ++c) w.states[c].Set(cam_from_rig[c]);
}

// A view takes part while it keeps enough corners, a frame while two of its
// views take part.
void UpdateActivity(const BoardExtrinsicsOptions& options, Workspace& w) {
  for (View& view : w.views) view.active = view.usable && view.ActiveCorners() >= options.min_corners_per_view;
  for (FrameState& frame : w.frames) {
    int active = 0;
    for (int v : frame.views) active += w.views[v].active ? 1 : 0;
    frame.active = active >= 2;
    if (!frame.active) {
      for (int v : frame.views) w.views[v].active = false;
    }
  }
}

// rig_from_board of each active frame from its view with the most corners.
void InitialBoardPoses(Workspace& w) {
  for (FrameState& frame : w.frames) {
    if (!frame.active) continue;
    int best = -1;
    for (int v : frame.views) {
      if (w.views[v].active && (best < 0 || w.views[v].ActiveCorners() > w.views[best].ActiveCorners())) best = v;
    }
    const View& view = w.views[best];
    frame.Set(w.states[view.camera].CamFromRig().Inverse() * view.cam_from_board);
  }
}

// The free parameters of each camera's lens block: a prior's names, or
// fx..k3 without one.
void ChooseFreeLens(const BoardExtrinsicsOptions& options, Workspace& w) {
  for (std::size_t c = 0; c < w.cameras.size(); ++c) {
    std::vector<int>& free = w.states[c].free_lens;
    free.clear();
    if (!options.refine_intrinsics) continue;
    const IntrinsicPrior* prior = nullptr;
    for (const IntrinsicPrior& candidate : options.intrinsic_priors) {
      if (candidate.camera == w.cameras[c].name) prior = &candidate;
    }
    if (prior == nullptr) {
      for (int i = 0; i < 9; ++i) free.push_back(i);
    } else {
      for (const std::string& name : prior->names) free.push_back(LensIndexOf(name));
      std::sort(free.begin(), free.end());
    }
  }
}

// The prior as a residual over the whole lens block, A (x − b) with
// AᵀA = Sᵀ Σ⁻¹ S / scale² (S selects the prior's parameters).
ceres::CostFunction* LensPriorCost(const IntrinsicPrior& prior, const LensBlock& start, double scale_px) {
  const int n = static_cast<int>(prior.names.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(prior.covariance);
  const Eigen::VectorXd inverse_sqrt = eigen.eigenvalues().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd whitening = inverse_sqrt.asDiagonal() * eigen.eigenvectors().transpose();
  ceres::Matrix a = ceres::Matrix::Zero(n, kLensParameterCount);
  ceres::Vector b(kLensParameterCount);
  for (int i = 0; i < kLensParameterCount; ++i) b[i] = start[static_cast<std::size_t>(i)];
  for (int p = 0; p < n; ++p) {
    const int index = LensIndexOf(prior.names[static_cast<std::size_t>(p)]);
    b[index] = prior.mean[p];
    a.col(index) = scale_px * whitening.col(p);
  }
  return new ceres::NormalPrior(a, b);
}

// The adjustment over the active views. Gauge: the first camera's pose is
// held constant (the reprojections do not change under a rigid motion of
// the whole rig with the boards: six degrees of freedom to fix for a unique
// solution and a finite covariance); the board's printed size fixes the
// scale. Board blocks are eliminated first (Schur).
std::unique_ptr<ceres::Problem> BuildAdjustment(const BoardExtrinsicsOptions& options, Workspace& w,
                                                std::shared_ptr<ceres::ParameterBlockOrdering>* ordering,
                                                double prior_scale_px) {
  auto problem = std::make_unique<ceres::Problem>();
  ceres::LossFunction* loss = new ceres::HuberLoss(options.loss_scale_px);
  ceres::Manifold* pose_manifold =
      new ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>();
  *ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  const int camera_count = static_cast<int>(w.cameras.size());
  std::vector<bool> camera_used(camera_count, false);
  for (FrameState& frame : w.frames) {
    if (!frame.active) continue;
    double* board_block = frame.block.data();
    for (int v : frame.views) {
      const View& view = w.views[v];
      if (!view.active) continue;
      CameraState& camera = w.states[view.camera];
      camera_used[view.camera] = true;
      const bool free_lens = !camera.free_lens.empty();
      for (std::size_t i = 0; i < view.position_px.size(); ++i) {
        if (!view.corner_active[i]) continue;
        if (free_lens) {
          auto* cost = new ceres::AutoDiffCostFunction<RigCornerReprojection<true>, 2, 7, kLensParameterCount, 7>(
              new RigCornerReprojection<true>{view.p_in_board[i], view.position_px[i], camera.lens});
          problem->AddResidualBlock(cost, loss, camera.block.data(), camera.lens.data(), board_block);
        } else {
          auto* cost = new ceres::AutoDiffCostFunction<RigCornerReprojection<false>, 2, 7, 7>(
              new RigCornerReprojection<false>{view.p_in_board[i], view.position_px[i], camera.lens});
          problem->AddResidualBlock(cost, loss, camera.block.data(), board_block);
        }
      }
    }
    problem->SetManifold(board_block, pose_manifold);
    (*ordering)->AddElementToGroup(board_block, 0);
  }
  for (int c = 0; c < camera_count; ++c) {
    CameraState& state = w.states[c];
    if (!camera_used[c]) {
      throw core::Error(w.cameras[c].name +
                        ": none of its board views shared with another camera survived the outlier rejection; "
                        "hold the board where it and a neighbour both see it whole");
    }
    problem->SetManifold(state.block.data(), pose_manifold);
    (*ordering)->AddElementToGroup(state.block.data(), 1);
    if (state.free_lens.empty()) continue;
    std::vector<int> constant;
    for (int i = 0; i < kLensParameterCount; ++i) {
      if (std::find(state.free_lens.begin(), state.free_lens.end(), i) == state.free_lens.end()) constant.push_back(i);
    }
    if (!constant.empty()) problem->SetManifold(state.lens.data(), new ceres::SubsetManifold(kLensParameterCount, constant));
    (*ordering)->AddElementToGroup(state.lens.data(), 1);
    for (const IntrinsicPrior& prior : options.intrinsic_priors) {
      if (prior.camera != w.cameras[c].name) continue;
      problem->AddResidualBlock(
          LensPriorCost(prior, state.lens, prior_scale_px > 0.0 ? prior_scale_px : prior.pixel_sigma_px), nullptr,
          state.lens.data());
    }
  }
  problem->SetParameterBlockConstant(w.states[0].block.data());
  return problem;
}

int SolveAdjustment(const BoardExtrinsicsOptions& options,
                    const std::shared_ptr<ceres::ParameterBlockOrdering>& ordering, ceres::Problem* problem) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.linear_solver_ordering = ordering;
  solver_options.max_num_iterations = options.max_iterations;
  // One thread: Ceres's threaded Schur elimination sums in an order that
  // depends on the scheduling, which moved the poses by a few 1e-9 from
  // run to run; the adjustment takes a fraction of a second alone.
  solver_options.num_threads = 1;
  // Tight tolerances: the poses must not depend on where the solver stops.
  solver_options.function_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw core::Error("board extrinsics: the bundle adjustment failed: " + summary.message);
  }
  return static_cast<int>(summary.iterations.size());
}

struct Residuals {
  double sum_squared = 0.0;
  int count = 0;  // residual components
  std::vector<double> abs_components;
  std::vector<std::vector<double>> corner_px;  // per view, per corner: |r| (active corners)
  std::vector<double> camera_sum_squared;
  std::vector<int> camera_count;
};

Residuals ResidualsOf(const Workspace& w) {
  Residuals residuals;
  residuals.corner_px.resize(w.views.size());
  residuals.camera_sum_squared.assign(w.cameras.size(), 0.0);
  residuals.camera_count.assign(w.cameras.size(), 0);
  for (std::size_t v = 0; v < w.views.size(); ++v) {
    const View& view = w.views[v];
    if (!view.active) continue;
    const CameraState& camera = w.states[view.camera];
    residuals.corner_px[v].assign(view.position_px.size(), 0.0);
    for (std::size_t i = 0; i < view.position_px.size(); ++i) {
      if (!view.corner_active[i]) continue;
      const RigCornerReprojection<true> functor{view.p_in_board[i], view.position_px[i], camera.lens};
      double r[2] = {1e6, 1e6};
      functor(camera.block.data(), camera.lens.data(), w.frames[view.frame].block.data(), r);
      residuals.abs_components.push_back(std::abs(r[0]));
      residuals.abs_components.push_back(std::abs(r[1]));
      const double squared = r[0] * r[0] + r[1] * r[1];
      residuals.sum_squared += squared;
      residuals.count += 2;
      residuals.camera_sum_squared[view.camera] += squared;
      residuals.camera_count[view.camera] += 2;
      residuals.corner_px[v][i] = std::sqrt(squared);
    }
  }
  return residuals;
}

// Each non-gauge camera's pose covariance (the inverse of JᵀJ in the
// tangent spaces, the boards and lenses marginalised), times the residual
// variance.
void AddCovariances(const BoardExtrinsicsOptions& options, const Workspace& w, ceres::Problem* problem,
                    BoardExtrinsicsReport* report) {
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::SPARSE_QR;
  covariance_options.num_threads = options.threads;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t c = 1; c < w.states.size(); ++c) blocks.push_back({w.states[c].block.data(), w.states[c].block.data()});
  if (!covariance.Compute(blocks, problem)) return;
  const double variance = report->residual_sigma_px * report->residual_sigma_px;
  for (std::size_t c = 1; c < w.states.size(); ++c) {
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> matrix;
    if (!covariance.GetCovarianceBlockInTangentSpace(w.states[c].block.data(), w.states[c].block.data(),
                                                     matrix.data())) {
      return;
    }
    // Ceres's quaternion tangent is half the rotation vector (its Plus
    // multiplies by (cos|δ|, sin|δ| δ/|δ|), a turn by 2|δ|): the rotation's
    // rows and columns are doubled into rotation-vector units.
    Eigen::Matrix<double, 6, 6> to_rotation_vector = Eigen::Matrix<double, 6, 6>::Identity();
    to_rotation_vector.topLeftCorner<3, 3>() *= 2.0;
    BoardExtrinsicsCamera& out = report->cameras[c];
    out.covariance = variance * to_rotation_vector * matrix * to_rotation_vector;
    for (int axis = 0; axis < 3; ++axis) {
      out.orientation_sigma_deg[axis] = std::sqrt(out.covariance(axis, axis)) * 180.0 / std::numbers::pi;
      out.centre_sigma_mm[axis] = 1e3 * std::sqrt(out.covariance(3 + axis, 3 + axis));
    }
  }
  report->covariance_computed = true;
}

BoardExtrinsicsReport Calibrate(std::span<const core::Camera> cameras,
                                std::span<const std::vector<BoardView>> views_per_camera,
                                const BoardExtrinsicsOptions& options) {
  options.Check();
  Workspace w = PrepareWorkspace(cameras, views_per_camera, options);
  for (const IntrinsicPrior& prior : options.intrinsic_priors) {
    const bool known = std::any_of(w.cameras.begin(), w.cameras.end(),
                                   [&](const core::Camera& camera) { return camera.name == prior.camera; });
    if (!known) throw core::Error("board extrinsics: an intrinsic prior names camera " + prior.camera + ", not given");
  }

  // (a) Each view's pose, (b) the pose graph's start.
  core::ParallelFor(static_cast<int>(w.views.size()), core::ThreadCount(options.threads), [&](int v) {
    View& view = w.views[static_cast<std::size_t>(v)];
    if (view.usable) view.usable = ViewPose(w.cameras[static_cast<std::size_t>(view.camera)], view);
  });
  const SharedViews shared = SharedViewsOf(w, options);
  InitialCameraPoses(shared, w);
  UpdateActivity(options, w);
  InitialBoardPoses(w);
  ChooseFreeLens(options, w);

  // (c) Adjust, reject the corners that reproject badly, adjust again.
  BoardExtrinsicsReport report;
  std::unique_ptr<ceres::Problem> problem;
  Residuals residuals;
  double prior_scale_px = 0.0;  // the boards' own σ first, then this adjustment's
  for (int round = 0;; ++round) {
    std::shared_ptr<ceres::ParameterBlockOrdering> ordering;
    problem = BuildAdjustment(options, w, &ordering, prior_scale_px);
    report.iterations += SolveAdjustment(options, ordering, problem.get());
    residuals = ResidualsOf(w);
    const double robust_sigma_px = 1.4826 * Median(residuals.abs_components);
    prior_scale_px = robust_sigma_px;
    if (round >= options.max_rejection_rounds) break;
    const double threshold_px = std::max(options.outlier_min_px, options.outlier_sigmas * robust_sigma_px);
    int rejected = 0;
    for (std::size_t v = 0; v < w.views.size(); ++v) {
      View& view = w.views[v];
      if (!view.active) continue;
      for (std::size_t i = 0; i < view.position_px.size(); ++i) {
        if (view.corner_active[i] && residuals.corner_px[v][i] > threshold_px) {
          view.corner_active[i] = false;
          ++rejected;
        }
      }
    }
    if (rejected == 0) break;
    UpdateActivity(options, w);
    ++report.rejection_rounds;
  }

  // The report.
  const int camera_count = static_cast<int>(w.cameras.size());
  report.gauge_camera = w.cameras[0].name;
  for (const FrameState& frame : w.frames) report.frames_used += frame.active ? 1 : 0;
  int free_parameters = 6 * (camera_count - 1) + 6 * report.frames_used;
  for (const CameraState& state : w.states) free_parameters += static_cast<int>(state.free_lens.size());
  report.residual_sigma_px =
      residuals.count > free_parameters ? std::sqrt(residuals.sum_squared / (residuals.count - free_parameters)) : 0.0;
  report.image_rms_px = residuals.count > 0 ? std::sqrt(residuals.sum_squared / residuals.count) : 0.0;
  report.cameras.resize(camera_count);
  for (int c = 0; c < camera_count; ++c) {
    BoardExtrinsicsCamera& out = report.cameras[c];
    out.name = w.cameras[c].name;
    out.id = w.cameras[c].id;
    out.camera = w.cameras[c];
    SetLens(w.states[c].lens, &out.camera);
    out.cam_from_rig = w.states[c].CamFromRig();
    out.camera.cam_from_world = out.cam_from_rig;
    out.views_given = w.views_given[c];
    out.image_rms_px =
        residuals.camera_count[c] > 0 ? std::sqrt(residuals.camera_sum_squared[c] / residuals.camera_count[c]) : 0.0;
  }
  for (const View& view : w.views) {
    BoardExtrinsicsCamera& out = report.cameras[view.camera];
    if (!view.usable) continue;
    const int active = view.ActiveCorners();
    const int rejected = static_cast<int>(view.corner_active.size()) - active;
    out.corners_rejected += rejected;
    report.corners_rejected += rejected;
    if (!view.active) continue;
    ++out.views_used;
    out.corners_used += active;
    report.corners_used += active;
  }
  report.cameras[0].covariance.setZero();
  report.cameras[0].centre_sigma_mm.setZero();
  report.cameras[0].orientation_sigma_deg.setZero();
  // (d) The poses' uncertainty.
  if (options.compute_covariance) AddCovariances(options, w, problem.get(), &report);
  return report;
}

}  // namespace board_extrinsics_internal

void BoardExtrinsicsOptions::Check() const {
  for (const IntrinsicPrior& prior : intrinsic_priors) prior.Check();
  auto fail = [](const std::string& what) { throw core::Error("board extrinsics: " + what); };
  if (min_corners_per_view < 4) {
    fail("min_corners_per_view must be at least 4, got " + std::to_string(min_corners_per_view));
  }
  if (!(loss_scale_px > 0.0) || !std::isfinite(loss_scale_px)) fail("loss_scale_px must be positive");
  if (!(outlier_min_px > 0.0) || !std::isfinite(outlier_min_px)) fail("outlier_min_px must be positive");
  if (!(outlier_sigmas > 0.0) || !std::isfinite(outlier_sigmas)) fail("outlier_sigmas must be positive");
  if (max_rejection_rounds < 0) fail("max_rejection_rounds must not be negative");
  if (max_iterations < 1) fail("max_iterations must be at least 1");
  if (threads < 1) fail("threads must be at least 1");
}

BoardExtrinsicsReport CalibrateBoardExtrinsics(std::span<const core::Camera> cameras,
                                               std::span<const std::vector<BoardView>> views_per_camera,
                                               const BoardExtrinsicsOptions& options) {
  return board_extrinsics_internal::Calibrate(cameras, views_per_camera, options);
}

std::vector<core::Camera> CamerasInRig(const BoardExtrinsicsReport& report) {
  std::vector<core::Camera> cameras;
  for (const BoardExtrinsicsCamera& camera : report.cameras) cameras.push_back(camera.camera);
  return cameras;
}

}  // namespace opticap::calib
