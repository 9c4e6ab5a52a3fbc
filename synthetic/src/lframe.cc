#include "opticap/synthetic/lframe.h"

#include <string>

#include "opticap/core/error.h"

namespace opticap::synthetic {

LFrame MakeLFrame(int marker_count) {
  if (marker_count != 3 && marker_count != 4) {
    throw core::Error("L-frame: " + std::to_string(marker_count) + " markers asked for; it has 3 or 4");
  }
  const double z = kLFrameMarkerRadius_m;
  LFrame lframe;
  lframe.marker_names.push_back("lframe_origin");
  lframe.p_in_world.emplace_back(0.0, 0.0, z);
  if (marker_count == 4) {
    lframe.marker_names.push_back("lframe_x_mid");
    lframe.p_in_world.emplace_back(kLFrameMiddleMarker_m, 0.0, z);
  }
  lframe.marker_names.push_back("lframe_x");
  lframe.p_in_world.emplace_back(kLFrameLongArm_m, 0.0, z);
  lframe.marker_names.push_back("lframe_y");
  lframe.p_in_world.emplace_back(0.0, kLFrameShortArm_m, z);
  return lframe;
}

}  // namespace opticap::synthetic
