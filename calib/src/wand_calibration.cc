#include "opticap/calib/wand_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/normal_prior.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>
#include <ceres/solver.h>
#include <ceres/sphere_manifold.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "opticap/core/error.h"
#include "point_views.h"

namespace opticap::calib {
namespace wand_calibration_internal {

// Index order of a camera's intrinsics block.
enum IntrinsicIndex { kFx, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3, kK4, kK5, kK6, kIntrinsicCount };

std::array<double, kIntrinsicCount> IntrinsicsOf(const core::Camera& camera) {
  const core::Intrinsics& k = camera.intrinsics;
  const core::Distortion& d = camera.distortion;
  return {k.fx_px, k.fy_px, k.cx_px, k.cy_px, d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6};
}

void SetIntrinsics(const std::array<double, kIntrinsicCount>& values, core::Camera* camera) {
  camera->intrinsics.fx_px = values[kFx];
  camera->intrinsics.fy_px = values[kFy];
  camera->intrinsics.cx_px = values[kCx];
  camera->intrinsics.cy_px = values[kCy];
  camera->distortion = core::Distortion::FromCoefficients(values.data() + kK1, 8);
}

// The camera model of core::Camera::PixelFromCamera, on any scalar.
template <typename T>
void PixelOfCameraPoint(const T* k, double skew, const T* p_in_cam, T* pixel) {
  const T x = p_in_cam[0] / p_in_cam[2];
  const T y = p_in_cam[1] / p_in_cam[2];
  const T r2 = x * x + y * y;
  const T r4 = r2 * r2;
  const T r6 = r4 * r2;
  const T radial = (1.0 + k[kK1] * r2 + k[kK2] * r4 + k[kK3] * r6) / (1.0 + k[kK4] * r2 + k[kK5] * r4 + k[kK6] * r6);
  const T xd = x * radial + 2.0 * k[kP1] * x * y + k[kP2] * (r2 + 2.0 * x * x);
  const T yd = y * radial + k[kP1] * (r2 + 2.0 * y * y) + 2.0 * k[kP2] * x * y;
  pixel[0] = k[kFx] * xd + skew * yd + k[kCx];
  pixel[1] = k[kFy] * yd + k[kCy];
}

// Residual of one wand marker in one camera, pixels:
//   p_in_rig = wand_centre + offset · wand_direction   (|wand_direction| = 1)
//   p_in_cam = R (p_in_rig − c)                         (R = cam_from_rig, c its centre)
//   r = π_K(p_in_cam) − observed
// Camera block: [qx qy qz qw cx cy cz] (Eigen's quaternion order); wand
// block: [centre (3), direction (3)]. kFreeIntrinsics adds the intrinsics
// block between them; otherwise the intrinsics are the functor's.
template <bool kFreeIntrinsics>
struct WandMarkerReprojection {
  Eigen::Vector2d observed_px;
  double offset_m;
  double skew;
  std::array<double, kIntrinsicCount> intrinsics;

  template <typename T>
  bool Project(const T* camera, const T* k, const T* wand, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> cam_from_rig(camera);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> centre(camera + 4);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> wand_centre(wand);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> wand_direction(wand + 3);
    const Eigen::Matrix<T, 3, 1> p_in_rig = wand_centre + T(offset_m) * wand_direction;
    const Eigen::Matrix<T, 3, 1> p_in_cam = cam_from_rig * (p_in_rig - centre);
    if (!(p_in_cam.z() > T(1e-6))) return false;
    T pixel[2];
    PixelOfCameraPoint(k, skew, p_in_cam.data(), pixel);
    residual[0] = pixel[0] - observed_px.x();
    residual[1] = pixel[1] - observed_px.y();
    return true;
  }

  template <typename T>
  bool operator()(const T* camera, const T* wand, T* residual) const requires(!kFreeIntrinsics) {
    T k[kIntrinsicCount];
    for (int i = 0; i < kIntrinsicCount; ++i) k[i] = T(intrinsics[i]);
    return Project(camera, k, wand, residual);
  }

  template <typename T>
  bool operator()(const T* camera, const T* k, const T* wand, T* residual) const requires(kFreeIntrinsics) {
    return Project(camera, k, wand, residual);
  }
};

struct Observation {
  int camera = 0;  // index in name order
  int frame = 0;   // index into frames
  std::vector<Eigen::Vector2d> pixel_px;
  std::vector<Eigen::Vector2d> normalized;
  bool active = true;
};

struct CameraState {
  std::array<double, 7> block{};  // qx qy qz qw (cam_from_rig), centre in rig
  std::array<double, kIntrinsicCount> intrinsics{};
  double skew = 0.0;

  Eigen::Quaterniond Rotation() const { return Eigen::Quaterniond(block[3], block[0], block[1], block[2]); }
  Eigen::Vector3d Centre() const { return {block[4], block[5], block[6]}; }
  void Set(const core::Rigid3& cam_from_rig) {
    const Eigen::Quaterniond q = cam_from_rig.rotation.normalized();
    block = {q.x(), q.y(), q.z(), q.w(), 0, 0, 0};
    const Eigen::Vector3d c = -(q.conjugate() * cam_from_rig.translation);
    block[4] = c.x();
    block[5] = c.y();
    block[6] = c.z();
  }
  core::Rigid3 CamFromRig() const {
    const Eigen::Quaterniond q = Rotation().normalized();
    return {q, -(q * Centre())};
  }
};

struct FrameState {
  std::int64_t frame = 0;
  std::vector<int> observations;
  std::array<double, 6> block{};  // wand centre, unit direction
  bool active = false;
};

using internal::PointView;

// The wand's markers triangulated from their views.
Eigen::Vector3d TriangulateViews(const std::vector<PointView>& views) { return internal::TriangulatePointViews(views); }

double DistanceToRay(const PointView& view, const Eigen::Vector3d& p_in_rig) {
  const Eigen::Vector3d centre = -(view.rotation.transpose() * view.translation);
  const Eigen::Vector3d direction =
      (view.rotation.transpose() * Eigen::Vector3d(view.normalized.x(), view.normalized.y(), 1.0)).normalized();
  return (p_in_rig - centre).cross(direction).norm();
}

PointView ViewOf(const CameraState& camera, const Eigen::Vector2d& normalized) {
  const core::Rigid3 cam_from_rig = camera.CamFromRig();
  return {cam_from_rig.RotationMatrix(), cam_from_rig.translation, normalized,
          0.5 * (camera.intrinsics[kFx] + camera.intrinsics[kFy])};
}

std::string CameraList(const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + names[i];
  return list;
}

// Relative pose cam_j_from_cam_i from the wand markers both saw, scaled by
// the wand's length. Throws when the essential matrix cannot be found.
core::Rigid3 RelativePose(const std::vector<Observation>& observations, const std::vector<std::pair<int, int>>& shared,
                          const core::CalibrationWand& wand, double focal_px, const std::string& name_i,
                          const std::string& name_j) {
  std::vector<cv::Point2d> points_i, points_j;
  for (const auto& [oi, oj] : shared) {
    for (std::size_t m = 0; m < observations[oi].normalized.size(); ++m) {
      points_i.emplace_back(observations[oi].normalized[m].x(), observations[oi].normalized[m].y());
      points_j.emplace_back(observations[oj].normalized[m].x(), observations[oj].normalized[m].y());
    }
  }
  const double threshold = 1.0 / focal_px;  // 1 px
  cv::Mat inliers;
  const cv::Mat essential =
      cv::findEssentialMat(points_i, points_j, 1.0, cv::Point2d(0.0, 0.0), cv::RANSAC, 0.999, threshold, inliers);
  if (essential.rows != 3 || essential.cols != 3) {
    throw core::Error(name_j + ": no relative pose to " + name_i + " from the wand frames they share (" +
                      std::to_string(shared.size()) + "); wave the wand through more of the volume they both see");
  }
  cv::Mat rotation_cv, translation_cv;
  cv::recoverPose(essential, points_i, points_j, rotation_cv, translation_cv, 1.0, cv::Point2d(0.0, 0.0), inliers);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation(r, c) = rotation_cv.at<double>(r, c);
    translation[r] = translation_cv.at<double>(r, 0);
  }
  // Scale: the wand's end markers triangulated with the unit baseline.
  std::vector<double> ratios;
  const int last = wand.MarkerCount() - 1;
  for (const auto& [oi, oj] : shared) {
    Eigen::Vector3d ends[2];
    for (int e = 0; e < 2; ++e) {
      const int m = e == 0 ? 0 : last;
      ends[e] = TriangulateViews(
          {{Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), observations[oi].normalized[m], focal_px},
           {rotation, translation, observations[oj].normalized[m], focal_px}});
    }
    const double length = (ends[1] - ends[0]).norm();
    if (std::isfinite(length) && length > 1e-9 && ends[0].z() > 0 && ends[1].z() > 0)
      ratios.push_back(wand.Length_m() / length);
  }
  if (ratios.empty()) {
    throw core::Error(name_j + ": the wand frames it shares with " + name_i +
                      " give no scale; wave the wand where both see it");
  }
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  const double scale = ratios[ratios.size() / 2];
  return {Eigen::Quaterniond(rotation).normalized(), scale * translation};
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Everything the calibration works on, in canonical order.
struct Workspace {
  std::vector<core::Camera> cameras;      // by name
  std::vector<CameraState> states;        // per camera
  std::vector<Observation> observations;  // by frame, then camera
  std::vector<FrameState> frames;         // by frame number
  // shared[i][j]: (observation of i, observation of j) of the frames in
  // which cameras i and j both found the wand.
  std::vector<std::vector<std::vector<std::pair<int, int>>>> shared;
  double wand_mid_m = 0.0;  // the wand's centre along its axis
};

// Cameras by name, observations by frame then camera: the order given
// does not matter.
Workspace PrepareWorkspace(std::span<const core::Camera> cameras_given, const core::CalibrationWand& wand,
                           std::span<const WandObservation> observations_given) {
  Workspace w;
  w.wand_mid_m = 0.5 * (wand.positions_m.front() + wand.positions_m.back());
  w.cameras.assign(cameras_given.begin(), cameras_given.end());
  std::sort(w.cameras.begin(), w.cameras.end(),
            [](const core::Camera& a, const core::Camera& b) { return a.name < b.name; });
  const int camera_count = static_cast<int>(w.cameras.size());
  std::map<core::CameraId, int> index_of_id;
  for (int i = 0; i < camera_count; ++i) {
    if (i > 0 && w.cameras[i].name == w.cameras[i - 1].name) {
      throw core::Error("wand calibration: camera name " + w.cameras[i].name + " given twice");
    }
    if (!index_of_id.emplace(w.cameras[i].id, i).second) {
      throw core::Error("wand calibration: camera id " + std::to_string(w.cameras[i].id.value()) + " given twice");
    }
  }
  std::vector<std::pair<std::int64_t, int>> keys;  // (frame, camera) per given observation
  for (const WandObservation& given : observations_given) {
    const auto found = index_of_id.find(given.camera);
    if (found == index_of_id.end()) {
      throw core::Error("wand calibration: an observation of frame " + std::to_string(given.frame) +
                        " is of camera id " + std::to_string(given.camera.value()) + ", not among the cameras given");
    }
    if (static_cast<int>(given.marker_px.size()) != wand.MarkerCount()) {
      throw core::Error("wand calibration: " + w.cameras[found->second].name + ": frame " +
                        std::to_string(given.frame) + " has " + std::to_string(given.marker_px.size()) +
                        " wand markers, the wand " + std::to_string(wand.MarkerCount()));
    }
    keys.push_back({given.frame, found->second});
  }
  std::vector<int> order(keys.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto [frame_number, camera_index] = keys[order[k]];
    const core::Camera& camera = w.cameras[camera_index];
    if (k > 0 && keys[order[k - 1]] == keys[order[k]]) {
      throw core::Error("wand calibration: " + camera.name + ": frame " + std::to_string(frame_number) +
                        " given twice");
    }
    if (w.frames.empty() || w.frames.back().frame != frame_number) {
      w.frames.emplace_back();
      w.frames.back().frame = frame_number;
    }
    Observation observation;
    observation.camera = camera_index;
    observation.frame = static_cast<int>(w.frames.size()) - 1;
    observation.pixel_px = observations_given[order[k]].marker_px;
    for (const Eigen::Vector2d& pixel : observation.pixel_px)
      observation.normalized.push_back(camera.RayInCamera(pixel).head<2>());
    w.frames.back().observations.push_back(static_cast<int>(w.observations.size()));
    w.observations.push_back(std::move(observation));
  }
  w.states.resize(camera_count);
  for (int i = 0; i < camera_count; ++i) {
    w.states[i].intrinsics = IntrinsicsOf(w.cameras[i]);
    w.states[i].skew = w.cameras[i].intrinsics.skew;
  }
  w.shared.assign(camera_count, std::vector<std::vector<std::pair<int, int>>>(camera_count));
  for (const FrameState& frame : w.frames) {
    for (std::size_t a = 0; a < frame.observations.size(); ++a) {
      for (std::size_t b = a + 1; b < frame.observations.size(); ++b) {
        const int oa = frame.observations[a];
        const int ob = frame.observations[b];
        w.shared[w.observations[oa].camera][w.observations[ob].camera].push_back({oa, ob});
        w.shared[w.observations[ob].camera][w.observations[oa].camera].push_back({ob, oa});
      }
    }
  }
  return w;
}

// Every camera must see the wand, and with another camera often enough.
void CheckCoverage(const Workspace& w, const WandCalibrationOptions& options) {
  const int camera_count = static_cast<int>(w.cameras.size());
  std::vector<int> found(camera_count, 0);
  for (const Observation& observation : w.observations) ++found[observation.camera];
  for (int i = 0; i < camera_count; ++i) {
    if (found[i] == 0) {
      throw core::Error(w.cameras[i].name +
                        ": the wand was found in none of its frames; check that the camera sees the "
                        "volume and the wand's markers, and wave the wand where it sees it");
    }
  }
  for (int i = 0; i < camera_count; ++i) {
    int best = 0;
    for (int j = 0; j < camera_count; ++j) best = std::max(best, j == i ? 0 : static_cast<int>(w.shared[i][j].size()));
    if (best < options.min_shared_frames) {
      throw core::Error(w.cameras[i].name + ": sees the wand with another camera in " + std::to_string(best) +
                        " frames, need at least " + std::to_string(options.min_shared_frames) +
                        "; wave the wand where " + w.cameras[i].name + " and its neighbours see it");
    }
  }
}

// Initial cam_from_rig of every camera: relative poses along a maximum
// spanning tree of the pair graph grown from the gauge camera (Prim; ties
// go to the lower camera indices), over pairs with enough shared frames.
void InitialCameraPoses(const core::CalibrationWand& wand, const WandCalibrationOptions& options, Workspace& w) {
  const int camera_count = static_cast<int>(w.cameras.size());
  const auto shared_count = [&](int i, int j) { return static_cast<int>(w.shared[i][j].size()); };
  std::vector<bool> in_tree(camera_count, false);
  std::vector<core::Rigid3> cam_from_rig(camera_count);
  in_tree[0] = true;
  for (int added = 1; added < camera_count; ++added) {
    int best_parent = -1, best_child = -1, best_count = options.min_shared_frames - 1;
    for (int i = 0; i < camera_count; ++i) {
      if (!in_tree[i]) continue;
      for (int j = 0; j < camera_count; ++j) {
        if (!in_tree[j] && shared_count(i, j) > best_count) {
          best_count = shared_count(i, j);
          best_parent = i;
          best_child = j;
        }
      }
    }
    if (best_child < 0) {
      std::vector<std::string> connected, apart;
      for (int i = 0; i < camera_count; ++i) (in_tree[i] ? connected : apart).push_back(w.cameras[i].name);
      throw core::Error(apart.front() + ": shares fewer than " + std::to_string(options.min_shared_frames) +
                        " wand frames with any of " + CameraList(connected) + " (cameras " + CameraList(apart) +
                        " see the wand only among themselves); wave the wand where " + apart.front() +
                        " and those cameras see it together");
    }
    const std::array<double, kIntrinsicCount>& parent = w.states[best_parent].intrinsics;
    const std::array<double, kIntrinsicCount>& child = w.states[best_child].intrinsics;
    const double focal_px = 0.25 * (parent[kFx] + parent[kFy] + child[kFx] + child[kFy]);
    const core::Rigid3 child_from_parent =
        RelativePose(w.observations, w.shared[best_parent][best_child], wand, focal_px, w.cameras[best_parent].name,
                     w.cameras[best_child].name);
    cam_from_rig[best_child] = child_from_parent * cam_from_rig[best_parent];
    in_tree[best_child] = true;
  }
  for (int i = 0; i < camera_count; ++i) w.states[i].Set(cam_from_rig[i]);
}

std::vector<PointView> ActiveViews(const Workspace& w, const FrameState& frame, int marker) {
  std::vector<PointView> views;
  for (int o : frame.observations) {
    const Observation& observation = w.observations[o];
    if (observation.active) views.push_back(ViewOf(w.states[observation.camera], observation.normalized[marker]));
  }
  return views;
}

// A frame takes part while two cameras or more still see its wand.
void UpdateFrameActivity(Workspace& w) {
  for (FrameState& frame : w.frames) {
    int active = 0;
    for (int o : frame.observations) active += w.observations[o].active ? 1 : 0;
    frame.active = active >= 2;
    if (!frame.active) {
      for (int o : frame.observations) w.observations[o].active = false;
    }
  }
}

// Each active frame's wand pose from its end markers triangulated with the
// current cameras.
void InitialWandPoses(const core::CalibrationWand& wand, Workspace& w) {
  for (FrameState& frame : w.frames) {
    if (!frame.active) continue;
    const Eigen::Vector3d first = TriangulateViews(ActiveViews(w, frame, 0));
    const Eigen::Vector3d last = TriangulateViews(ActiveViews(w, frame, wand.MarkerCount() - 1));
    Eigen::Vector3d direction = last - first;
    if (!(direction.norm() > 1e-9) || !direction.allFinite()) direction = Eigen::Vector3d::UnitX();
    direction.normalize();
    const Eigen::Vector3d centre = 0.5 * (first + last);
    frame.block = {centre.x(), centre.y(), centre.z(), direction.x(), direction.y(), direction.z()};
  }
}

// The adjustment's problem over the active observations. Gauge: the rig's
// frame is the first camera's, so that camera's pose is held constant (the
// reprojections do not change under a rigid motion of the whole rig with
// the wand, so these six degrees of freedom must be fixed for a unique
// solution and a finite covariance); the wand's known marker spacing fixes
// the seventh, the scale. Wand blocks are eliminated first (Schur).
// The index of an intrinsic parameter's name in a camera's block; -1 for
// an unknown name.
int IntrinsicIndexOf(const std::string& name) {
  static const char* const kNames[kIntrinsicCount] = {"fx", "fy", "cx", "cy", "k1", "k2",
                                                      "p1", "p2", "k3", "k4", "k5", "k6"};
  for (int i = 0; i < kIntrinsicCount; ++i) {
    if (name == kNames[i]) return i;
  }
  return -1;
}

// The prior as a residual over the whole intrinsics block, A (x − b) with
// AᵀA = S ᵀ Σ⁻¹ S / scale² (S selects the prior's parameters), so that it
// weighs against reprojection errors in pixels of noise scale_px.
ceres::CostFunction* IntrinsicPriorCost(const IntrinsicPrior& prior, const std::array<double, kIntrinsicCount>& start,
                                        double scale_px) {
  const int n = static_cast<int>(prior.names.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(prior.covariance);
  const Eigen::VectorXd inverse_sqrt = eigen.eigenvalues().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd whitening = inverse_sqrt.asDiagonal() * eigen.eigenvectors().transpose();  // n × n
  ceres::Matrix a = ceres::Matrix::Zero(n, kIntrinsicCount);
  ceres::Vector b(kIntrinsicCount);
  for (int i = 0; i < kIntrinsicCount; ++i) b[i] = start[static_cast<std::size_t>(i)];
  for (int p = 0; p < n; ++p) {
    const int index = IntrinsicIndexOf(prior.names[static_cast<std::size_t>(p)]);
    b[index] = prior.mean[p];
    a.col(index) = scale_px * whitening.col(p);
  }
  return new ceres::NormalPrior(a, b);
}

std::unique_ptr<ceres::Problem> BuildAdjustment(const core::CalibrationWand& wand,
                                                const WandCalibrationOptions& options, Workspace& w,
                                                std::shared_ptr<ceres::ParameterBlockOrdering>* ordering,
                                                double prior_scale_px) {
  auto problem = std::make_unique<ceres::Problem>();
  ceres::LossFunction* loss = new ceres::HuberLoss(options.loss_scale_px);
  ceres::Manifold* camera_manifold =
      new ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>();
  ceres::Manifold* wand_manifold = new ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::SphereManifold<3>>();
  *ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  const int camera_count = static_cast<int>(w.cameras.size());
  std::vector<bool> camera_used(camera_count, false);
  for (FrameState& frame : w.frames) {
    if (!frame.active) continue;
    double* wand_block = frame.block.data();
    for (int o : frame.observations) {
      const Observation& observation = w.observations[o];
      if (!observation.active) continue;
      CameraState& camera = w.states[observation.camera];
      camera_used[observation.camera] = true;
      for (int m = 0; m < wand.MarkerCount(); ++m) {
        const double offset = wand.positions_m[m] - w.wand_mid_m;
        if (options.refine_intrinsics) {
          auto* cost = new ceres::AutoDiffCostFunction<WandMarkerReprojection<true>, 2, 7, kIntrinsicCount, 6>(
              new WandMarkerReprojection<true>{observation.pixel_px[m], offset, camera.skew, camera.intrinsics});
          problem->AddResidualBlock(cost, loss, camera.block.data(), camera.intrinsics.data(), wand_block);
        } else {
          auto* cost = new ceres::AutoDiffCostFunction<WandMarkerReprojection<false>, 2, 7, 6>(
              new WandMarkerReprojection<false>{observation.pixel_px[m], offset, camera.skew, camera.intrinsics});
          problem->AddResidualBlock(cost, loss, camera.block.data(), wand_block);
        }
      }
    }
    problem->SetManifold(wand_block, wand_manifold);
    (*ordering)->AddElementToGroup(wand_block, 0);
  }
  for (int i = 0; i < camera_count; ++i) {
    if (!camera_used[i]) {
      throw core::Error(w.cameras[i].name +
                        ": none of its wand frames survived the outlier rejection; wave the wand "
                        "where it and its neighbours see it");
    }
    problem->SetManifold(w.states[i].block.data(), camera_manifold);
    (*ordering)->AddElementToGroup(w.states[i].block.data(), 1);
    if (options.refine_intrinsics) {
      // k4..k6 stay as given (zero for the 5-coefficient model).
      problem->SetManifold(w.states[i].intrinsics.data(), new ceres::SubsetManifold(kIntrinsicCount, {kK4, kK5, kK6}));
      (*ordering)->AddElementToGroup(w.states[i].intrinsics.data(), 1);
      for (const IntrinsicPrior& prior : options.intrinsic_priors) {
        if (prior.camera != w.cameras[i].name) continue;
        problem->AddResidualBlock(IntrinsicPriorCost(prior, w.states[i].intrinsics,
                                                     prior_scale_px > 0.0 ? prior_scale_px : prior.pixel_sigma_px),
                                  nullptr, w.states[i].intrinsics.data());
      }
    }
  }
  problem->SetParameterBlockConstant(w.states[0].block.data());
  return problem;
}

// Returns the solver's iteration count.
int SolveAdjustment(const WandCalibrationOptions& options,
                    const std::shared_ptr<ceres::ParameterBlockOrdering>& ordering, ceres::Problem* problem) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.linear_solver_ordering = ordering;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = options.threads;
  // Tight tolerances: the poses must not depend on where the solver happens
  // to stop (the same input gives the same rig to well below 1e-9).
  solver_options.function_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, problem, &summary);
  if (!summary.IsSolutionUsable())
    throw core::Error("wand calibration: the bundle adjustment failed: " + summary.message);
  return static_cast<int>(summary.iterations.size());
}

// Reprojection residuals of the active observations.
struct Residuals {
  double sum_squared = 0.0;
  int count = 0;  // residual components
  std::vector<double> abs_components;
  std::vector<double> worst_px;            // per observation: its worst marker's |r|
  std::vector<double> camera_sum_squared;  // per camera
  std::vector<int> camera_count;
};

Residuals ResidualsOf(const core::CalibrationWand& wand, const Workspace& w) {
  Residuals residuals;
  residuals.worst_px.assign(w.observations.size(), 0.0);
  residuals.camera_sum_squared.assign(w.cameras.size(), 0.0);
  residuals.camera_count.assign(w.cameras.size(), 0);
  for (std::size_t o = 0; o < w.observations.size(); ++o) {
    const Observation& observation = w.observations[o];
    if (!observation.active) continue;
    const CameraState& camera = w.states[observation.camera];
    for (int m = 0; m < wand.MarkerCount(); ++m) {
      const WandMarkerReprojection<false> functor{observation.pixel_px[m], wand.positions_m[m] - w.wand_mid_m,
                                                  camera.skew, camera.intrinsics};
      double r[2] = {1e6, 1e6};
      functor(camera.block.data(), w.frames[observation.frame].block.data(), r);
      residuals.abs_components.push_back(std::abs(r[0]));
      residuals.abs_components.push_back(std::abs(r[1]));
      const double squared = r[0] * r[0] + r[1] * r[1];
      residuals.sum_squared += squared;
      residuals.count += 2;
      residuals.camera_sum_squared[observation.camera] += squared;
      residuals.camera_count[observation.camera] += 2;
      residuals.worst_px[o] = std::max(residuals.worst_px[o], std::sqrt(squared));
    }
  }
  return residuals;
}

// Free triangulation with the calibrated rig: the rays' distances to their
// markers (per camera) and the wand's length from its end markers.
void AddFreeTriangulationFigures(const core::CalibrationWand& wand, const Workspace& w, WandCalibrationReport* report) {
  const int camera_count = static_cast<int>(w.cameras.size());
  std::vector<double> camera_ray_squared(camera_count, 0.0);
  std::vector<int> camera_rays(camera_count, 0);
  double ray_squared = 0.0;
  int ray_count = 0;
  std::vector<double> length_errors_m;
  for (const FrameState& frame : w.frames) {
    if (!frame.active) continue;
    std::vector<Eigen::Vector3d> markers;
    for (int m = 0; m < wand.MarkerCount(); ++m) {
      const Eigen::Vector3d p = TriangulateViews(ActiveViews(w, frame, m));
      markers.push_back(p);
      for (int o : frame.observations) {
        const Observation& observation = w.observations[o];
        if (!observation.active) continue;
        const double distance = DistanceToRay(ViewOf(w.states[observation.camera], observation.normalized[m]), p);
        camera_ray_squared[observation.camera] += distance * distance;
        ++camera_rays[observation.camera];
        ray_squared += distance * distance;
        ++ray_count;
      }
    }
    length_errors_m.push_back((markers.back() - markers.front()).norm() - wand.Length_m());
  }
  report->world_rms_mm = ray_count > 0 ? 1e3 * std::sqrt(ray_squared / ray_count) : 0.0;
  for (int i = 0; i < camera_count; ++i) {
    report->cameras[i].world_rms_mm =
        camera_rays[i] > 0 ? 1e3 * std::sqrt(camera_ray_squared[i] / camera_rays[i]) : 0.0;
  }
  WandLengthError& length = report->length_error;
  length.frames = static_cast<int>(length_errors_m.size());
  if (length.frames == 0) return;
  double sum = 0.0;
  for (double e : length_errors_m) {
    sum += e;
    length.max_abs_mm = std::max(length.max_abs_mm, 1e3 * std::abs(e));
  }
  const double mean = sum / length.frames;
  double variance = 0.0;
  for (double e : length_errors_m) variance += (e - mean) * (e - mean);
  length.mean_mm = 1e3 * mean;
  length.sd_mm = length.frames > 1 ? 1e3 * std::sqrt(variance / (length.frames - 1)) : 0.0;
}

// Each non-gauge camera's pose covariance from Ceres (the inverse of JᵀJ in
// the tangent spaces, J of the whole problem), times the residual variance.
void AddCovariances(const WandCalibrationOptions& options, const Workspace& w, ceres::Problem* problem,
                    WandCalibrationReport* report) {
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::SPARSE_QR;
  covariance_options.num_threads = options.threads;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t i = 1; i < w.states.size(); ++i)
    blocks.push_back({w.states[i].block.data(), w.states[i].block.data()});
  if (!covariance.Compute(blocks, problem)) return;
  const double variance = report->residual_sigma_px * report->residual_sigma_px;
  for (std::size_t i = 1; i < w.states.size(); ++i) {
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> matrix;
    if (!covariance.GetCovarianceBlockInTangentSpace(w.states[i].block.data(), w.states[i].block.data(), matrix.data()))
      return;
    WandCameraCalibration& out = report->cameras[i];
    // Ceres's quaternion tangent is half the rotation vector (its Plus
    // multiplies by the quaternion (cos|δ|, sin|δ| δ/|δ|), a turn by 2|δ|):
    // rows and columns of the rotation are doubled into rotation-vector
    // units.
    Eigen::Matrix<double, 6, 6> to_rotation_vector = Eigen::Matrix<double, 6, 6>::Identity();
    to_rotation_vector.topLeftCorner<3, 3>() *= 2.0;
    out.covariance = variance * to_rotation_vector * matrix * to_rotation_vector;
    for (int axis = 0; axis < 3; ++axis) {
      out.orientation_sigma_deg[axis] = std::sqrt(out.covariance(axis, axis)) * 180.0 / std::numbers::pi;
      out.centre_sigma_mm[axis] = 1e3 * std::sqrt(out.covariance(3 + axis, 3 + axis));
    }
  }
  report->covariance_computed = true;
}

}  // namespace wand_calibration_internal

void IntrinsicPrior::Check() const {
  auto fail = [this](const std::string& what) { throw core::Error(camera + ": intrinsic prior: " + what); };
  const auto n = static_cast<Eigen::Index>(names.size());
  if (n == 0) fail("names no parameter");
  if (mean.size() != n || covariance.rows() != n || covariance.cols() != n) {
    fail("sizes of names, mean and covariance disagree");
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (wand_calibration_internal::IntrinsicIndexOf(names[i]) < 0) fail("unknown parameter '" + names[i] + "'");
    for (std::size_t j = 0; j < i; ++j) {
      if (names[j] == names[i]) fail("parameter '" + names[i] + "' repeats");
    }
  }
  if (!mean.allFinite() || !covariance.allFinite() || !covariance.isApprox(covariance.transpose(), 1e-9)) {
    fail("mean and covariance must be finite, the covariance symmetric");
  }
  if (Eigen::LLT<Eigen::MatrixXd>(covariance).info() != Eigen::Success) fail("covariance is not positive definite");
  if (!(pixel_sigma_px > 0.0)) fail("pixel_sigma_px must be positive");
}

void WandCalibrationOptions::Check() const {
  detection.Check();
  for (const IntrinsicPrior& prior : intrinsic_priors) prior.Check();
  auto fail = [](const std::string& what) { throw core::Error("wand calibration: " + what); };
  if (min_shared_frames < 8) fail("min_shared_frames must be at least 8, got " + std::to_string(min_shared_frames));
  if (!(loss_scale_px > 0.0)) fail("loss_scale_px must be positive");
  if (!(outlier_min_px > 0.0)) fail("outlier_min_px must be positive");
  if (!(outlier_sigmas > 0.0)) fail("outlier_sigmas must be positive");
  if (max_rejection_rounds < 0) fail("max_rejection_rounds must not be negative");
  if (max_iterations < 1) fail("max_iterations must be at least 1");
  if (threads < 1) fail("threads must be at least 1");
}

namespace wand_calibration_internal {

WandCalibrationReport CalibrateWandObservationsImpl(std::span<const core::Camera> cameras,
                                                    const core::CalibrationWand& wand,
                                                    std::span<const WandObservation> observations,
                                                    const WandCalibrationOptions& options) {
  wand.Check();
  options.Check();
  if (cameras.size() < 2) throw core::Error("wand calibration: needs at least two cameras");
  Workspace w = PrepareWorkspace(cameras, wand, observations);
  CheckCoverage(w, options);
  InitialCameraPoses(wand, options, w);
  UpdateFrameActivity(w);
  InitialWandPoses(wand, w);

  // Adjust, reject the camera frames whose wand reprojects badly, adjust
  // again.
  WandCalibrationReport report;
  std::unique_ptr<ceres::Problem> problem;
  Residuals residuals;
  // The priors' scale: the wand's pixel noise, from the previous round's
  // residuals (the first round takes the boards').
  double prior_scale_px = 0.0;
  for (int round = 0;; ++round) {
    std::shared_ptr<ceres::ParameterBlockOrdering> ordering;
    problem = BuildAdjustment(wand, options, w, &ordering, prior_scale_px);
    report.iterations += SolveAdjustment(options, ordering, problem.get());
    residuals = ResidualsOf(wand, w);
    const double robust_sigma_px = 1.4826 * Median(residuals.abs_components);
    const bool prior_scale_settled =
        options.intrinsic_priors.empty() || !options.refine_intrinsics ||
        (prior_scale_px > 0.0 && std::abs(robust_sigma_px / prior_scale_px - 1.0) < 0.05);
    prior_scale_px = robust_sigma_px;
    if (round >= options.max_rejection_rounds) {
      if (prior_scale_settled || round >= options.max_rejection_rounds + 2) break;
      continue;
    }
    const double threshold_px = std::max(options.outlier_min_px, options.outlier_sigmas * robust_sigma_px);
    int rejected = 0;
    for (std::size_t o = 0; o < w.observations.size(); ++o) {
      if (w.observations[o].active && residuals.worst_px[o] > threshold_px) {
        w.observations[o].active = false;
        ++rejected;
      }
    }
    if (rejected == 0 && prior_scale_settled) break;
    UpdateFrameActivity(w);
    ++report.rejection_rounds;
  }

  const int camera_count = static_cast<int>(w.cameras.size());
  report.gauge_camera = w.cameras[0].name;
  for (const FrameState& frame : w.frames) report.wand_frames_used += frame.active ? 1 : 0;
  const int free_parameters =
      6 * (camera_count - 1) + 5 * report.wand_frames_used + (options.refine_intrinsics ? 9 * camera_count : 0);
  report.residual_sigma_px =
      residuals.count > free_parameters ? std::sqrt(residuals.sum_squared / (residuals.count - free_parameters)) : 0.0;
  report.image_rms_px = residuals.count > 0 ? std::sqrt(residuals.sum_squared / residuals.count) : 0.0;
  report.cameras.resize(camera_count);
  for (int i = 0; i < camera_count; ++i) {
    WandCameraCalibration& out = report.cameras[i];
    out.name = w.cameras[i].name;
    out.id = w.cameras[i].id;
    out.camera = w.cameras[i];
    SetIntrinsics(w.states[i].intrinsics, &out.camera);
    out.cam_from_rig = w.states[i].CamFromRig();
    out.camera.cam_from_world = out.cam_from_rig;
    out.image_rms_px =
        residuals.camera_count[i] > 0 ? std::sqrt(residuals.camera_sum_squared[i] / residuals.camera_count[i]) : 0.0;
  }
  for (const Observation& observation : w.observations) {
    WandCameraCalibration& out = report.cameras[observation.camera];
    ++out.wand_frames_found;
    ++(observation.active ? out.wand_frames_used : out.wand_frames_rejected);
    report.camera_frames_rejected += observation.active ? 0 : 1;
  }
  AddFreeTriangulationFigures(wand, w, &report);
  report.cameras[0].covariance.setZero();
  report.cameras[0].centre_sigma_mm.setZero();
  report.cameras[0].orientation_sigma_deg.setZero();
  if (options.compute_covariance) AddCovariances(options, w, problem.get(), &report);
  return report;
}

}  // namespace wand_calibration_internal

WandCalibrationReport CalibrateWandObservations(std::span<const core::Camera> cameras,
                                                const core::CalibrationWand& wand,
                                                std::span<const WandObservation> observations,
                                                const WandCalibrationOptions& options) {
  return wand_calibration_internal::CalibrateWandObservationsImpl(cameras, wand, observations, options);
}

WandCalibrationReport CalibrateWithWand(std::span<const core::Camera> cameras, const core::CalibrationWand& wand,
                                        std::span<const core::CameraFrame> frames,
                                        const WandCalibrationOptions& options) {
  options.Check();
  const WandDetectionReport detection = DetectWand(cameras, wand, frames, options.detection);
  return CalibrateWandObservations(cameras, wand, detection.observations, options);
}

std::vector<core::Camera> CamerasInRig(const WandCalibrationReport& report) {
  std::vector<core::Camera> cameras;
  for (const WandCameraCalibration& camera : report.cameras) cameras.push_back(camera.camera);
  return cameras;
}

}  // namespace opticap::calib
