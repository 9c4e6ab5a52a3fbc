#include "board_pose.h"

#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace opticap::calib::internal {

std::optional<std::array<double, kBoardPoseParameterCount>> BoardPoseByIppe(
    const core::Camera& camera, std::span<const Eigen::Vector3d> p_in_board,
    std::span<const Eigen::Vector2d> position_px) {
  std::vector<cv::Point3d> board;
  std::vector<cv::Point2d> image;
  for (std::size_t i = 0; i < p_in_board.size() && i < position_px.size(); ++i) {
    const Eigen::Vector3d ray = camera.RayInCamera(position_px[i]);
    board.emplace_back(p_in_board[i].x(), p_in_board[i].y(), 0.0);
    image.emplace_back(ray.x(), ray.y());
  }
  cv::Vec3d rvec, tvec;
  try {
    if (!cv::solvePnP(board, image, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
      return std::nullopt;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;  // e.g. every corner on one line
  }
  if (!(tvec[2] > 0.0)) return std::nullopt;
  return std::array<double, kBoardPoseParameterCount>{rvec[0], rvec[1], rvec[2], tvec[0], tvec[1], tvec[2]};
}

}  // namespace opticap::calib::internal
