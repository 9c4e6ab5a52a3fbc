#pragma once
// Synthetic camera rigs: cameras on a ring around and above the capture
// volume, each aimed at the volume centre, with per-camera intrinsics,
// distortion and time offsets drawn from a seed. The drawn values are the
// exact ground truth a calibration is later measured against.

#include <cstdint>

#include "opticap/core/camera.h"
#include "opticap/core/rig.h"
#include "opticap/synthetic/capture_volume.h"

namespace opticap::synthetic {

struct RigOptions {
  int camera_count = 8;
  CaptureVolume volume;  // 4 x 4 x 2.5 m, floor z = 0, centred at x = y = 0
  core::ImageSize image_size{1280, 1024};

  // Horizontal field of view of the undistorted pinhole, fx = (w/2) / tan(fov/2).
  // 56° across 1280 px (fx ≈ 1204 px) is the standard lens of 1.3-megapixel
  // mocap cameras. From the default mount (4.5 m out, 3 m up) a camera sees
  // the volume's centre and far half, not the corners nearest to it, as in
  // a real rig: every point of the default volume is seen by at least 3 of
  // the 8 cameras (14 of 32), and a 14 mm marker is 2–9.5 px across
  // (3.5 px at the centre).
  double horizontal_fov_deg = 56.0;
  // Horizontal distance of each camera's mount point from the volume centre.
  double mount_distance_m = 4.5;
  // Height of the mount points above the floor (cameras look down at the
  // volume centre, 1.25 m up for the default volume).
  double mount_height_m = 3.0;

  double principal_point_offset_px = 12.0;  // max |cx - w/2|, |cy - h/2|, drawn per camera
  // fx = f (1 + u), u uniform in [-focal_jitter, focal_jitter], where f
  // follows from the field of view; fy = fx (1 + u / 10) with a fresh u, so
  // fy / fx stays within a tenth of that spread of 1.
  double focal_jitter = 0.01;

  // OpenCV 5-coefficient distortion per camera, each drawn uniformly in its
  // range (for p1, p2 the magnitude, with a random sign): mild barrel
  // distortion as 4–8 mm machine-vision lenses have. k1..k3 are drawn again
  // while the radial map r (1 + k1 r² + k2 r⁴ + k3 r⁶) would fold (its slope
  // fall below 0.4) before 1.2 times the radius of the image corners, so
  // that every pixel has one ray. false: no distortion.
  bool distortion = true;
  double k1_min = -0.12, k1_max = -0.02;
  double k2_min = 0.0, k2_max = 0.04;
  double k3_min = -0.005, k3_max = 0.005;
  double tangential_min = 1e-4, tangential_max = 1e-3;

  double frame_rate_hz = 120.0;
  // Each camera's time offset is drawn uniformly in [-max, max]; 0 gives a
  // synchronised rig (every offset exactly 0).
  double max_time_offset_s = 0.0;
  // Mount points move from their place on the ring by a uniform offset in
  // [-placement_jitter_m, placement_jitter_m] along each world axis.
  double placement_jitter_m = 0.15;
  // Roll about the optical axis, uniform in [-roll_jitter_deg, roll_jitter_deg];
  // without it the image x axis is horizontal.
  double roll_jitter_deg = 0.5;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

// A rig of options.camera_count cameras named "cam00", "cam01", … (at
// least two digits) with ids 0..n-1, evenly spread in azimuth (camera i at
// 2π i / n from the +x axis, counter-clockwise seen from above), each with its
// optical axis through the volume centre. Camera i draws its values from
// SeededRandom(seed).Fork(i), so the same seed gives the same rig bit for
// bit. Throws core::Error when the options are invalid or a camera cannot see
// the volume (CheckRigSeesVolume).
core::Rig GenerateRig(const RigOptions& options, std::uint64_t seed);

// Throws core::Error naming the camera when a camera has a zero, negative or
// non-finite focal length, a non-positive image size, non-finite parameters
// or a rotation that is not a unit quaternion, or when the volume centre is
// behind it or projects outside its image.
void CheckRigSeesVolume(const core::Rig& rig, const CaptureVolume& volume);

}  // namespace opticap::synthetic
