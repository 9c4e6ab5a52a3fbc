#pragma once
// One camera's pose of a planar board from its corners alone (internal to
// calib): the start of the board extrinsics' and the floor board's solves.

#include <array>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "opticap/core/camera.h"
#include "reprojection_cost.h"

namespace opticap::calib::internal {

// cam_from_board by IPPE (OpenCV's closed-form pose of a plane) on the
// corners undistorted with the camera's lens, as reprojection_cost.h's
// angle-axis + translation block; std::nullopt when OpenCV finds no pose
// (every corner on one line, too few corners) or puts the board behind the
// camera.
std::optional<std::array<double, kBoardPoseParameterCount>> BoardPoseByIppe(
    const core::Camera& camera, std::span<const Eigen::Vector3d> p_in_board,
    std::span<const Eigen::Vector2d> position_px);

}  // namespace opticap::calib::internal
