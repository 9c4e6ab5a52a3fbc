#pragma once
// A whole calibration session, as `opticap calibrate --from DIR` runs it:
// the board images give each camera's intrinsics, the wand wave the rig's
// extrinsics and metric scale, the L-frame the world's origin and axes. The
// session's layout is in session_layout.h and docs/formats.md
// ("Calibration session").
//
// Which parts are needed:
// - intrinsics: from the board part, or given (`intrinsics`, e.g. an
//   earlier rig file); with `intrinsics_only` the board images of each
//   camera are used on their own and the rig has no extrinsics (every
//   cam_from_world the identity);
// - extrinsics: from the wand part (wand/ and wand.toml), or without one
//   from the boards that several cameras saw at once;
// - the world frame: from a board lying on the floor (floorboard/, the
//   board of board.toml; floor_board_calibration.h), else from the L-frame
//   part (lframe/ and lframe.toml); with both the board is used and the
//   report warns that the L-frame was not; with neither the world is the
//   first camera's frame, and the report warns.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/calib/board_extrinsics.h"
#include "opticap/calib/calibration_pictures.h"
#include "opticap/calib/floor_board_calibration.h"
#include "opticap/calib/floor_calibration.h"
#include "opticap/calib/intrinsic_calibration.h"
#include "opticap/calib/wand_calibration.h"
#include "opticap/core/rig.h"
#include "opticap/detect/blob_detector.h"
#include "opticap/detect/board_detector.h"

namespace opticap::calib {

struct SessionCalibrationOptions {
  std::filesystem::path from;  // the session folder
  // Calibrate each camera's intrinsics from its board images alone; no
  // extrinsics.
  bool intrinsics_only = false;
  // Intrinsics to use instead of calibrating them (cameras matched by
  // name); their poses are ignored.
  std::optional<core::Rig> intrinsics;
  // Intrinsics calibrated from the boards are refined in the wand's bundle
  // adjustment under the boards' estimate and covariance as a prior (the
  // wand's frames sharpen the focal lengths, and the cameras' pose sigmas
  // then carry the intrinsics' uncertainty); false keeps them as the boards
  // gave them. Given intrinsics (`intrinsics`) stay fixed: their
  // uncertainty is not known.
  bool refine_intrinsics_with_wand = true;

  detect::BoardDetectorOptions board_detection;
  detect::BlobDetectorOptions blob_detection;
  IntrinsicCalibrationOptions intrinsic;
  WandCalibrationOptions wand;
  BoardExtrinsicsOptions board_extrinsics;
  FloorCalibrationOptions floor;
  FloorBoardCalibrationOptions floor_board;
  int threads = 0;  // image reading and detection; 0: one per core. The result does not depend on it.
  // Called with the stage running ("board", "intrinsics", "wand" or
  // "extrinsics", "floor")
  // and the fraction of it done (may be empty).
  std::function<void(std::string_view stage, double fraction)> progress;

  // Throws core::Error for an empty `from`, intrinsics_only together with
  // given intrinsics, a negative thread count or options out of range.
  void Check() const;
};

struct SessionCameraReport {
  std::string name;
  core::ImageSize image_size;
  int board_images = 0;   // board images read
  int board_views = 0;    // of those, images in which board corners were found
  int board_corners = 0;  // corners found over all of them
  // When the intrinsics were calibrated from the board.
  std::optional<IntrinsicCalibrationReport> intrinsics;
  // The image each of the intrinsics' views came from, and its frame, in
  // the order of intrinsics->views.
  std::vector<std::string> view_sources;
  std::vector<std::int64_t> view_frames;
};

struct SessionCalibrationReport {
  core::Rig rig;  // the calibrated rig, world frame, with each camera's calibration quality
  std::vector<SessionCameraReport> cameras;  // in the rig's order
  std::optional<WandCalibrationReport> wand;
  // When the extrinsics came from boards (a session without a wand).
  std::optional<BoardExtrinsicsReport> board_extrinsics;
  std::optional<FloorCalibrationReport> floor;  // the world from the L-frame
  std::optional<FloorBoardCalibrationReport> floor_board;  // the world from a board on the floor
  // Each camera's board corners against the board calibration's
  // reprojection of them (its intrinsics and view poses; outliers left
  // out), for the residual picture. Empty for given intrinsics.
  std::vector<CameraResiduals> board_residuals;
  std::vector<std::string> warnings;
};

// Errors: core::FileError naming the file at fault (a missing or malformed
// board, wand or L-frame file, an unreadable image or recording, images of
// different sizes for one camera); core::Error naming the camera and saying
// what to do when a camera cannot be calibrated (too few board views, never
// sees the wand, ...). Never returns a rig in which a camera is not
// calibrated.
SessionCalibrationReport CalibrateSession(const SessionCalibrationOptions& options);

}  // namespace opticap::calib
