#include "opticap/triangulate/triangulation_options.h"

#include <string>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

void CheckRange(const char* name, double value, double min_exclusive, double max_inclusive) {
  if (!(value > min_exclusive && value <= max_inclusive)) {
    throw core::Error("triangulation options: " + std::string(name) + " = " + std::to_string(value) + " is not in (" +
                      std::to_string(min_exclusive) + ", " + std::to_string(max_inclusive) + "]");
  }
}

}  // namespace

void TriangulationOptions::Check() const {
  CheckRange("max_ray_distance_m", max_ray_distance_m, 0.0, 1.0);
  CheckRange("max_reprojection_px", max_reprojection_px, 0.0, 100.0);
  CheckRange("epipolar_gate_px", epipolar_gate_px, 0.0, 100.0);
  CheckRange("prediction_radius_px", prediction_radius_px, 0.0, 200.0);
  if (!(min_ray_angle_deg >= 0.0 && min_ray_angle_deg <= 45.0)) {
    throw core::Error("triangulation options: min_ray_angle_deg = " + std::to_string(min_ray_angle_deg) +
                      " is not in [0, 45]");
  }
  if (min_rays_continue < 2 || min_rays_new < min_rays_continue || min_rays_new > 64) {
    throw core::Error("triangulation options: need 2 <= min_rays_continue <= min_rays_new <= 64, got " +
                      std::to_string(min_rays_continue) + " and " + std::to_string(min_rays_new));
  }
  if (max_refinement_iterations < 0 || max_refinement_iterations > 100) {
    throw core::Error("triangulation options: max_refinement_iterations = " +
                      std::to_string(max_refinement_iterations) + " is not in [0, 100]");
  }
}

}  // namespace opticap::triangulate
