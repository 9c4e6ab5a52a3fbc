#pragma once
// The floor and the origin from an L-frame lying on the floor: with the rig
// calibrated in its own frame (wand_calibration.h), the L-frame's markers
// are triangulated in static frames, identified by their distances, and the
// rigid transform that maps them onto their places in the L-frame
// (CalibrationLFrame::p_in_lframe, which hold the markers' height above the
// floor) is the world's: world = L-frame, origin at the corner on the floor,
// x along the long arm, z up.
//
// Correspondence: in each frame, every pair of blobs from two cameras that
// agree on their epipolar line is triangulated and gathers the blobs of the
// other cameras that reproject near it; points seen by at least
// min_cameras cameras are kept, and those that recur at one place over most
// frames are the L-frame's candidates (a ghost that appears in some frames
// only does not). Their positions are averaged over the frames. Among the
// candidates, the assignment to the L-frame's markers whose distances best
// match the L-frame's is taken; it must be unique.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/calibration_objects.h"
#include "opticap/core/camera.h"
#include "opticap/core/observation.h"
#include "opticap/core/rig.h"
#include "opticap/core/rigid3.h"

namespace opticap::calib {

struct FloorCalibrationOptions {
  // A blob supports a point when the point reprojects this close (pixels,
  // measured on the undistorted image).
  double match_distance_px = 2.0;
  int min_cameras = 3;
  // Points of different frames closer than this are one marker.
  double cluster_radius_m = 0.01;
  // A candidate marker must be found in at least this fraction of frames.
  double min_frame_fraction = 0.5;
  // Largest difference between a measured and a known marker distance.
  double distance_tolerance_m = 0.01;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

struct FloorCalibrationReport {
  // world_from_rig: the world frame is the L-frame's.
  core::Rigid3 lframe_from_rig;
  // Per L-frame marker (its order): the averaged position in the rig frame
  // and the number of frames it was found in.
  std::vector<Eigen::Vector3d> markers_in_rig;
  std::vector<int> marker_frames;
  // RMS distance between the fitted markers and their known places (mm).
  double fit_rms_mm = 0.0;
  int frames_used = 0;
};

// `cameras_in_rig`: the calibrated cameras, cam_from_world meaning
// cam_from_rig. `frames`: each camera's centroids in static frames of the
// L-frame. Throws core::Error when the L-frame is not found (saying how
// many markers were) or is found twice.
FloorCalibrationReport CalibrateFloor(std::span<const core::Camera> cameras_in_rig,
                                      const core::CalibrationLFrame& lframe, std::span<const core::CameraFrame> frames,
                                      const FloorCalibrationOptions& options = {});

// The cameras in the world: cam_from_world = cam_from_rig · rig_from_world,
// with rig_from_world = lframe_from_rig⁻¹. Ids are renumbered 0..n-1 in the
// order given.
core::Rig RigInWorld(std::span<const core::Camera> cameras_in_rig, const core::Rigid3& lframe_from_rig,
                     double frame_rate_hz = 0.0);

// The rigid transform b_from_a (no scale) that best maps points_in_a onto
// points_in_b in the least-squares sense (Kabsch); at least three points
// not on one line.
core::Rigid3 FitRigid(std::span<const Eigen::Vector3d> points_in_a, std::span<const Eigen::Vector3d> points_in_b);

}  // namespace opticap::calib
