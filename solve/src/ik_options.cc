#include "opticap/solve/ik_options.h"

#include <cmath>
#include <string>

#include "opticap/core/error.h"

namespace opticap::solve {
namespace {

void CheckPositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw core::Error(std::string("IK options: ") + name + " must be finite and positive");
  }
}

void CheckNonNegative(double value, const char* name) {
  if (!std::isfinite(value) || value < 0.0) {
    throw core::Error(std::string("IK options: ") + name + " must be finite and not negative");
  }
}

void CheckAtLeast(int value, int least, const char* name) {
  if (value < least) throw core::Error(std::string("IK options: ") + name + " must be at least " + std::to_string(least));
}

}  // namespace

void IkOptions::Check() const {
  CheckPositive(loss_scale_m, "loss_scale_m");
  CheckNonNegative(smoothness_m_per_rad, "smoothness_m_per_rad");
  CheckNonNegative(smoothness_m_per_m, "smoothness_m_per_m");
  CheckNonNegative(smoothing_m_per_rad, "smoothing_m_per_rad");
  CheckAtLeast(smoothing_sweeps, 1, "smoothing_sweeps");
  CheckNonNegative(rest_m_per_rad, "rest_m_per_rad");
  CheckNonNegative(limit_m_per_rad, "limit_m_per_rad");
  CheckAtLeast(max_iterations, 1, "max_iterations");
  CheckAtLeast(max_cold_iterations, 1, "max_cold_iterations");
  CheckPositive(function_tolerance, "function_tolerance");
  CheckAtLeast(min_markers, 1, "min_markers");
  if (!(min_marker_fraction >= 0.0 && min_marker_fraction <= 1.0)) {
    throw core::Error("IK options: min_marker_fraction must be within 0 to 1");
  }
  CheckAtLeast(chunk_frames, 1, "chunk_frames");
  CheckAtLeast(warmup_frames, 0, "warmup_frames");
  CheckAtLeast(threads, 0, "threads");
  CheckPositive(poor_cold_start_rms_m, "poor_cold_start_rms_m");
  CheckAtLeast(cold_start_search_frames, 0, "cold_start_search_frames");
  CheckAtLeast(max_warm_gap_frames, 1, "max_warm_gap_frames");
}

}  // namespace opticap::solve
