#pragma once
// Where a calibration board is held for a rig's calibration, and which
// cameras see it whole.
//
// Two kinds of views (docs/synthetic.md):
// - intrinsics views, views_per_camera for each camera: the board held up
//   in front of that camera, filling a good part of its image, at varied
//   distances, tilted up to max_tilt_deg and turned up to max_roll_deg, its
//   centre aimed in turn at each cell of a 3 x 3 grid over the image (the
//   outer cells pushed against the image border, and views aimed at the
//   four corner cells rolled by 10° at most) so that the corners reach
//   every region, the image corners included. These
//   are wherever the camera can see them filled, which may be outside the
//   capture volume (close to a camera on its mount) but never below the
//   floor.
// - shared views, shared_views of them: the board held inside the capture
//   volume facing between two cameras, seen whole by at least two (for the
//   extrinsics).

#include <vector>

#include "opticap/core/calibration_board.h"
#include "opticap/core/camera.h"
#include "opticap/core/ids.h"
#include "opticap/core/rig.h"
#include "opticap/core/rigid3.h"
#include "opticap/synthetic/capture_volume.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {

struct BoardView {
  core::Rigid3 world_from_board;
  std::vector<core::CameraId> camera_ids;  // every camera that sees the whole board, in id order
};

struct BoardPoseOptions {
  int views_per_camera = 20;
  int shared_views = 20;
  CaptureVolume volume;  // shared views keep the board's centre inside it

  // Intrinsics views: the board's printed width (Extent_m().x()) spans
  // between min_fill and max_fill of the image width before any tilt.
  double min_fill = 0.3;
  double max_fill = 0.8;
  // Angle between the board's normal and the line of sight from the board
  // to the camera it is held for (intrinsics views: uniform in [0, max]; for
  // shared views, what max_view_angle_deg leaves), and roll about the normal
  // from upright in the image (uniform in [-max, max]).
  double max_tilt_deg = 50.0;
  double max_roll_deg = 45.0;

  // When a camera counts as seeing a view: the printed side towards it, at
  // most max_view_angle_deg between the board's normal and the line of sight,
  // the whole sheet inside the image, and every tag edge (chessboard square
  // edge) at least min_tag_px long in the image, enough for a detector
  // (on these renders libapriltag finds every tag36h11 tag down to about
  // 11 px per edge, 1.4 px per module, and misses some below).
  double max_view_angle_deg = 60.0;
  double min_tag_px = 12.0;
  // Every corner of the sheet at least this high above the floor.
  double floor_clearance_m = 0.05;

  int max_attempts = 4000;  // per view, before GenerateBoardViews gives up

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

// Whether `camera` sees the whole board at world_from_board, by the options'
// criteria above.
bool CameraSeesBoard(const core::Camera& camera, const core::CalibrationBoard& board,
                     const core::Rigid3& world_from_board, const BoardPoseOptions& options);

// The intrinsics views of camera 0, then of camera 1, …, then the shared
// views. Each view's camera_ids holds its own camera (intrinsics) or at least
// two cameras (shared), plus any other camera that happens to see the board
// whole. Throws core::Error for bad options, board or rig, or when no pose is
// found for a view within max_attempts (the message names the camera, or
// says that no two cameras see a board that size from the volume).
std::vector<BoardView> GenerateBoardViews(const core::Rig& rig, const core::CalibrationBoard& board,
                                          const BoardPoseOptions& options, SeededRandom& random);

}  // namespace opticap::synthetic
