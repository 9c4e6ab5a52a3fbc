#pragma once
// Bright blobs in a camera image — the images of reflective markers and
// ghost reflections — as sub-pixel centroids. docs/detect.md describes the
// algorithm and its measured accuracy on the synthetic capture.
//
// A pixel belongs to a blob when its grey level reaches the threshold (a
// fixed level, or a level above a local background estimate); blobs are
// 8-connected components of such pixels. Each blob's centroid is the
// intensity-weighted mean of its pixels' centres, the weights being the grey
// level minus the background (the dark level), over the blob and a ring of
// `ring_px` pixels around it, which holds the point-spread function's skirt
// below the threshold.

#include <vector>

#include "opticap/core/image.h"
#include "opticap/core/observation.h"

namespace opticap::detect {

enum class ThresholdMode {
  kFixed,            // one level for the whole image
  kLocalBackground,  // a level above each tile's background estimate
};

struct BlobDetectorOptions {
  ThresholdMode threshold_mode = ThresholdMode::kFixed;
  // Fraction of full scale: the level itself (kFixed), or the height above
  // the local background (kLocalBackground). A pixel at or above it is part
  // of a blob.
  double threshold = 0.1;
  // kLocalBackground: side of the square tiles over which the background is
  // estimated (the median of the tile's pixels, robust to the blobs in it).
  int background_tile_px = 32;
  // kFixed: the dark level subtracted from every pixel's grey level to weigh
  // the centroid, as a fraction of full scale; negative: estimated as the
  // median of the image (0 on a camera-thresholded frame, whose background is
  // sent as 0 — give the camera's dark level here for the least bias).
  double background_level = -1.0;
  // Width of the ring of pixels below the threshold around each blob that is
  // weighed into its centroid and intensity (Chebyshev distance; 0: the
  // blob's own pixels only).
  int ring_px = 1;
  // Equivalent diameter 2·sqrt(area / π) of the blob's pixels above the
  // threshold; blobs outside [min, max] are rejected.
  double min_diameter_px = 1.5;
  double max_diameter_px = 50.0;
  // Minor / major axis ratio from the intensity-weighted second moments;
  // below it a blob is rejected unless it looks like two touching markers
  // (two intensity peaks along its major axis).
  double min_roundness = 0.5;
  // Two touching markers are split into two centroids (pixels assigned to
  // the nearer of the two peaks along the major axis); false: reported as
  // one centroid flagged `merged`.
  bool split_merged = true;

  // Throws core::Error when an option is out of range.
  void Check() const;
};

// What happened to the connected components of one image.
struct BlobDetectionStats {
  int components = 0;  // connected components above the threshold
  int too_small = 0;   // rejected: equivalent diameter below min_diameter_px
  int too_large = 0;   // rejected: above max_diameter_px
  int not_round = 0;   // rejected: roundness below min_roundness, one peak
  int merged = 0;      // two touching markers reported as one centroid
  int split = 0;       // two touching markers split into two centroids
};

// The blobs of a Mono8 or Mono16 image, in the raster order of each blob's
// first pixel (the two halves of a split blob: the one holding that pixel
// first). position_px follows the OpenCV pixel convention (pixel (0,0)'s
// centre is (0,0)); diameter_px is the equivalent diameter of the pixels
// above the threshold; intensity is the sum of grey level − background over
// the pixels weighed (blob and ring, each pixel's weight clamped at 0);
// roundness is the minor / major axis ratio; merged is set on both halves
// of a split blob and on a merged blob that was not split. An empty image
// gives no blobs. Throws core::Error when the options are out of range.
std::vector<core::Centroid> DetectBlobs(const core::Image& image, const BlobDetectorOptions& options,
                                        BlobDetectionStats* stats = nullptr);

}  // namespace opticap::detect
