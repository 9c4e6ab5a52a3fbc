#pragma once
// The L-frame: a right-angled frame laid on the floor whose markers define
// the world's origin and axes (a calibration turns the rig's arbitrary frame
// into this one). Two arms of different lengths meet at the corner, so the
// markers name themselves by their distances:
//
//   "lframe_y"      (0, 0.30)      end of the short arm, on +y
//   "lframe_origin" (0, 0)         the corner: the world origin
//   "lframe_x_mid"  (0.15, 0)      on the long arm (4-marker frame only)
//   "lframe_x"      (0.40, 0)      end of the long arm, on +x
//
// Marker centres sit kLFrameMarkerRadius_m above the floor (z = 0), as
// spheres resting on it do. World z is x × y, up.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace opticap::synthetic {

inline constexpr double kLFrameMarkerRadius_m = 0.007;  // 14 mm markers
inline constexpr double kLFrameLongArm_m = 0.40;
inline constexpr double kLFrameShortArm_m = 0.30;
inline constexpr double kLFrameMiddleMarker_m = 0.15;  // along the long arm; away from its middle

struct LFrame {
  std::vector<std::string> marker_names;
  std::vector<Eigen::Vector3d> p_in_world;  // marker centres
};

// marker_count 3: origin, x and y; 4: origin, x_mid, x and y (in that
// order). Throws core::Error for any other count.
LFrame MakeLFrame(int marker_count = 4);

}  // namespace opticap::synthetic
