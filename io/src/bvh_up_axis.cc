#include "opticap/io/bvh_up_axis.h"

namespace opticap::io {

std::string_view ToString(BvhUpAxis axis) { return axis == BvhUpAxis::kY ? "y" : "z"; }

std::optional<BvhUpAxis> ParseBvhUpAxis(std::string_view text) {
  if (text == "y" || text == "Y") return BvhUpAxis::kY;
  if (text == "z" || text == "Z") return BvhUpAxis::kZ;
  return std::nullopt;
}

Eigen::Matrix3d FileFromWorld(BvhUpAxis axis) {
  if (axis == BvhUpAxis::kZ) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3d file_from_world;
  file_from_world << 1, 0, 0,  //
      0, 0, 1,                 //
      0, -1, 0;
  return file_from_world;
}

}  // namespace opticap::io
