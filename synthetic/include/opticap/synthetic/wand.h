#pragma once
// A calibration wand: markers on one straight rod at known distances, and a
// seeded wave of it through the capture volume as a person would sweep it.
// The known distances give a calibration its scale; the wave's many
// positions and directions tie the cameras together.

#include <string>
#include <vector>

#include "opticap/core/calibration_objects.h"
#include "opticap/core/trajectories.h"
#include "opticap/synthetic/capture_volume.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {

// The wand as a calibration describes it (markers, their places along the
// rod, the tolerances for finding it in an image).
using Wand = core::CalibrationWand;

// Three markers at 0, 0.12 and 0.50 m ("wand1", "wand2", "wand3"): the two
// gaps, 0.12 and 0.38 m, differ, so the middle marker tells the ends apart.
Wand MakeWand3();
// Five markers at 0, 0.08, 0.20, 0.34 and 0.50 m ("wand1" … "wand5"), a
// Golomb ruler: all ten distances between two markers differ (0.08 to
// 0.50 m), so any three markers seen identify themselves. (Vicon's and
// OptiTrack's 5-marker wands are T-shaped; this one is straight, as a
// Wand is.)
Wand MakeWand5();

struct WandWaveOptions {
  int frame_count = 1200;
  double rate_hz = 120.0;
  CaptureVolume volume;
  // Every marker stays this far inside the volume's sides and top, and this
  // far above the floor.
  double inset_m = 0.05;

  // Throws core::Error naming the first option out of range, or when the
  // volume is too small for the wand plus the inset on some side (checked
  // against the longest wand, 0.5 m).
  void Check() const;
};

// A seeded, smooth wave: the wand's centre (midway between its end markers)
// walks a Lissajous path over the floor plan of the volume while it sweeps up
// and down, and the wand turns so that its axis takes every direction. All
// three are sums of a few sinusoids with seeded frequencies and phases, so
// position and orientation are smooth (bounded speed and acceleration at
// every rate). Markers are in world metres, every sample kMeasured with
// residual 0 and no camera mask. Throws core::Error for bad options or an
// empty wand.
core::MarkerTrajectories WaveWand(const Wand& wand, const WandWaveOptions& options, SeededRandom& random);

}  // namespace opticap::synthetic
