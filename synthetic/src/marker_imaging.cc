#include "opticap/synthetic/marker_imaging.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "background_noise.h"
#include "opticap/core/error.h"
#include "radiance_tile.h"
#include "ray_reach.h"
#include "undistortion_grid.h"

namespace opticap::synthetic {
namespace {

// Spacing of the exactly undistorted nodes under a marker's image.
constexpr double kGridSpacingPx = 2.0;
// A group of markers whose tile would exceed this many pixels is sampled
// once per pixel (a blob that large is a marker at the lens; its centroid
// does not need sub-pixel sampling).
constexpr long kMaxSupersampledTilePixels = 256 * 256;

void CheckRange(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high)) {
    throw core::Error("imaging options: " + std::string(name) + " = " + std::to_string(value) + " is not in [" +
                      std::to_string(low) + ", " + std::to_string(high) + "]");
  }
}

// The cone of rays from the camera centre that meet the sphere, in the
// camera frame.
struct SphereCone {
  Eigen::Vector3d direction;  // unit, towards the sphere's centre
  Eigen::Vector3d e1, e2;     // completing a right-handed orthonormal basis
  double distance_m = 0.0;
  double sin_alpha = 0.0;     // alpha: the cone's half-angle, asin(r / d)
  double cos_alpha = 1.0;
};

// Empty when the camera centre is inside the sphere or the cone reaches
// the camera's centre plane (the image is then not an ellipse).
std::optional<SphereCone> ConeOf(const core::Camera& camera, const MarkerSphere& marker) {
  const Eigen::Vector3d p_in_cam = camera.cam_from_world * marker.p_in_world;
  SphereCone cone;
  cone.distance_m = p_in_cam.norm();
  if (!(cone.distance_m > marker.radius_m) || !(marker.radius_m > 0.0)) return std::nullopt;
  cone.direction = p_in_cam / cone.distance_m;
  cone.sin_alpha = marker.radius_m / cone.distance_m;
  cone.cos_alpha = std::sqrt(1.0 - cone.sin_alpha * cone.sin_alpha);
  // The whole cone is in front (theta + alpha < 90°) iff cos(theta) > sin(alpha).
  if (!(cone.direction.z() > cone.sin_alpha * (1.0 + 1e-9))) return std::nullopt;
  const Eigen::Vector3d helper = std::abs(cone.direction.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  cone.e1 = (helper - helper.dot(cone.direction) * cone.direction).normalized();
  cone.e2 = cone.direction.cross(cone.e1);
  return cone;
}

// The sphere's image in normalised undistorted coordinates: the ellipse
// centre + axes · q for |q| <= 1. For a sphere at angle theta off the
// optical axis, with D = cos²theta - sin²alpha, the ellipse's centre lies on
// the radial line at sin(theta) cos(theta) / D (the projection of the sphere
// centre is at tan(theta)), its semi-axis along that line is
// sin(alpha) cos(alpha) / D and across it sin(alpha) / sqrt(D).
struct NormalisedEllipse {
  Eigen::Vector2d centre;
  Eigen::Matrix2d axes;  // columns: the semi-axes
};

NormalisedEllipse EllipseOf(const SphereCone& cone) {
  const double sin_theta = std::hypot(cone.direction.x(), cone.direction.y());
  const double cos_theta = cone.direction.z();
  const double d = cos_theta * cos_theta - cone.sin_alpha * cone.sin_alpha;
  const Eigen::Vector2d radial =
      sin_theta > 0.0 ? Eigen::Vector2d(cone.direction.x() / sin_theta, cone.direction.y() / sin_theta)
                      : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d across(-radial.y(), radial.x());
  NormalisedEllipse ellipse;
  ellipse.centre = radial * (sin_theta * cos_theta / d);
  ellipse.axes.col(0) = radial * (cone.sin_alpha * cone.cos_alpha / d);
  ellipse.axes.col(1) = across * (cone.sin_alpha / std::sqrt(d));
  return ellipse;
}

Eigen::Vector2d PixelFromDistorted(const core::Intrinsics& k, const Eigen::Vector2d& distorted) {
  return {k.fx_px * distorted.x() + k.skew * distorted.y() + k.cx_px, k.fy_px * distorted.y() + k.cy_px};
}

// Gauss-Legendre nodes and weights on [0, 1].
void GaussLegendre01(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.resize(n);
  weights.resize(n);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1.0);
      const double step = p1 / derivative;
      x -= step;
      if (std::abs(step) < 1e-15) break;
    }
    nodes[i] = 0.5 * (1.0 - x);
    weights[i] = 1.0 / ((1.0 - x * x) * derivative * derivative);  // 2 / (...) on [-1, 1], halved
  }
}

struct SphereImageMoments {
  double area_px2 = 0.0;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
};

// Area and area centroid in pixels of the sphere's image: the integral over
// the normalised ellipse of the pixel map (distortion, then camera matrix)
// weighted by its Jacobian determinant, by Gauss-Legendre quadrature in the
// radius and the trapezoidal rule (spectrally accurate for a periodic
// integrand) in the angle.
SphereImageMoments MomentsOf(const core::Camera& camera, const MarkerSphere& marker) {
  const std::optional<SphereCone> cone = ConeOf(camera, marker);
  if (!cone) {
    throw core::Error("sphere image: the marker at (" + std::to_string(marker.p_in_world.x()) + ", " +
                      std::to_string(marker.p_in_world.y()) + ", " + std::to_string(marker.p_in_world.z()) +
                      ") is not wholly in front of camera '" + camera.name + "'");
  }
  const NormalisedEllipse ellipse = EllipseOf(*cone);
  constexpr int kRadial = 16;
  constexpr int kAngular = 48;
  std::vector<double> nodes, weights;
  GaussLegendre01(kRadial, nodes, weights);
  Eigen::Matrix2d pixel_from_distorted;
  pixel_from_distorted << camera.intrinsics.fx_px, camera.intrinsics.skew, 0.0, camera.intrinsics.fy_px;
  double area = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int j = 0; j < kAngular; ++j) {
    const double phi = 2.0 * std::numbers::pi * j / kAngular;
    const Eigen::Vector2d unit(std::cos(phi), std::sin(phi));
    for (int i = 0; i < kRadial; ++i) {
      const Eigen::Vector2d u = ellipse.centre + ellipse.axes * (nodes[i] * unit);
      const Eigen::Vector2d pixel = PixelFromDistorted(camera.intrinsics, camera.distortion.Apply(u));
      const double jacobian =
          std::abs((pixel_from_distorted * DistortionJacobian(camera.distortion, u)).determinant());
      const double w = weights[i] * nodes[i] * jacobian;
      area += w;
      moment += w * pixel;
    }
  }
  SphereImageMoments moments;
  moments.area_px2 = area * (2.0 * std::numbers::pi / kAngular) * std::abs(ellipse.axes.determinant());
  moments.centroid_px = moment / area;
  return moments;
}

// One marker to draw: its cone, plateau level, the map from pixel offsets to
// tangent-plane offsets, and the box of pixels its coverage can reach.
struct MarkerDraw {
  SphereCone cone;
  double tan_alpha = 0.0;
  double plateau = 0.0;           // fraction of full scale, exposure included
  Eigen::Matrix2d w_from_px;      // d(w1, w2) / d(pixel) at the image centre
  double w_from_px_norm = 0.0;    // its largest singular value
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixel box [x0, x1) × [y0, y1)
};

// Tangent-plane (gnomonic) coordinates about the cone's axis: for the ray
// u = (x, y, 1), w = (u·e1, u·e2) / (u·direction). The sphere's image is
// exactly the disc |w| < tan(alpha); its edge in pixels is found from the
// linearisation of w about the image centre.
std::optional<MarkerDraw> PrepareMarker(const core::Camera& camera, const MarkerSphere& marker,
                                        const ImagingOptions& options, int psf_radius_px, double max_reach) {
  const std::optional<SphereCone> cone = ConeOf(camera, marker);
  if (!cone) return std::nullopt;
  MarkerDraw draw;
  draw.cone = *cone;
  draw.tan_alpha = cone->sin_alpha / cone->cos_alpha;
  const NormalisedEllipse ellipse = EllipseOf(*cone);
  // Far outside the field of view the distortion polynomial may fold back
  // into the image; a marker there is not in it.
  if (ellipse.centre.norm() - ellipse.axes.col(0).norm() > max_reach) return std::nullopt;

  const double falloff =
      options.distance_falloff ? std::pow(options.reference_distance_m / cone->distance_m, 2.0) : 1.0;
  draw.plateau = options.peak_level * marker.reflectivity * options.exposure * falloff;
  if (!(draw.plateau > 0.0)) return std::nullopt;

  // Box: the distorted ellipse's outline, plus a margin for the polygon's
  // chords and the half subsample the edge filter reaches.
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  constexpr int kOutline = 32;
  for (int j = 0; j < kOutline; ++j) {
    const double phi = 2.0 * std::numbers::pi * j / kOutline;
    const Eigen::Vector2d u = ellipse.centre + ellipse.axes * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    const Eigen::Vector2d pixel = PixelFromDistorted(camera.intrinsics, camera.distortion.Apply(u));
    x_min = std::min(x_min, pixel.x());
    x_max = std::max(x_max, pixel.x());
    y_min = std::min(y_min, pixel.y());
    y_max = std::max(y_max, pixel.y());
  }
  if (!std::isfinite(x_min + x_max + y_min + y_max)) return std::nullopt;
  const double margin = 0.5 + 0.01 * std::max(x_max - x_min, y_max - y_min);
  const double width = camera.image_size.width_px;
  const double height = camera.image_size.height_px;
  // Subsamples beyond the image and the PSF's reach light nothing in it.
  const double lo_x = std::max(x_min - margin, -0.5 - psf_radius_px);
  const double hi_x = std::min(x_max + margin, width - 0.5 + psf_radius_px);
  const double lo_y = std::max(y_min - margin, -0.5 - psf_radius_px);
  const double hi_y = std::min(y_max + margin, height - 0.5 + psf_radius_px);
  if (!(lo_x < hi_x && lo_y < hi_y)) return std::nullopt;
  draw.x0 = static_cast<int>(std::floor(lo_x + 0.5));
  draw.x1 = static_cast<int>(std::floor(hi_x + 0.5)) + 1;
  draw.y0 = static_cast<int>(std::floor(lo_y + 0.5));
  draw.y1 = static_cast<int>(std::floor(hi_y + 0.5)) + 1;

  // w_from_px = dw/du · du/d(distorted) · d(distorted)/d(pixel) at the centre's ray.
  const Eigen::Vector2d u_centre(cone->direction.x() / cone->direction.z(),
                                 cone->direction.y() / cone->direction.z());
  Eigen::Matrix2d w_from_u;
  w_from_u << cone->e1.x(), cone->e1.y(), cone->e2.x(), cone->e2.y();
  w_from_u *= cone->direction.z();
  Eigen::Matrix2d distorted_from_px;
  distorted_from_px << 1.0 / camera.intrinsics.fx_px,
      -camera.intrinsics.skew / (camera.intrinsics.fx_px * camera.intrinsics.fy_px), 0.0,
      1.0 / camera.intrinsics.fy_px;
  draw.w_from_px = w_from_u * DistortionJacobian(camera.distortion, u_centre).inverse() * distorted_from_px;
  const Eigen::Matrix2d gram = draw.w_from_px.transpose() * draw.w_from_px;
  const double half_trace = 0.5 * gram.trace();
  draw.w_from_px_norm =
      std::sqrt(half_trace + std::sqrt(std::max(0.0, half_trace * half_trace - gram.determinant())));
  return draw;
}

// Coverage of each subsample of `tile` inside the marker's box by the
// sphere's image, composited over what the tile holds (the marker is
// nearer than everything drawn before it).
void DrawMarker(const core::Camera& camera, const MarkerDraw& draw, UndistortionGrid& grid,
                std::vector<double>& xs, std::vector<double>& ys, RadianceTile& tile) {
  const int s = tile.Supersampling();
  const int c_begin = (draw.x0 - tile.X0Px()) * s;
  const int c_end = (draw.x1 - tile.X0Px()) * s;
  const int r_begin = (draw.y0 - tile.Y0Px()) * s;
  const int r_end = (draw.y1 - tile.Y0Px()) * s;
  const int count = c_end - c_begin;
  grid.Build(camera, tile.SubsampleX(c_begin), tile.SubsampleY(r_begin), tile.SubsampleX(c_end - 1),
             tile.SubsampleY(r_end - 1), kGridSpacingPx);
  xs.resize(count);
  ys.resize(count);

  const Eigen::Vector3d& c = draw.cone.direction;
  const Eigen::Vector3d& e1 = draw.cone.e1;
  const Eigen::Vector3d& e2 = draw.cone.e2;
  const Eigen::Matrix2d& j = draw.w_from_px;
  const double t = draw.tan_alpha;
  // Subsamples farther than half a subsample from the edge (in pixels) are
  // wholly in or out: |w| outside [t - band, t + band].
  const double band = 0.5 / s * draw.w_from_px_norm * 1.001;
  const double outside2 = (t + band) * (t + band);
  const double inside2 = t > band ? (t - band) * (t - band) : -1.0;
  const float plateau = static_cast<float>(draw.plateau);
  for (int r = r_begin; r < r_end; ++r) {
    grid.UndistortRow(tile.SubsampleY(r), tile.SubsampleX(c_begin), 1.0 / s, count, xs.data(), ys.data());
    float* row = tile.Row(r) + c_begin;
    for (int i = 0; i < count; ++i) {
      const double x = xs[i];
      const double y = ys[i];
      const double inverse_depth = 1.0 / (x * c.x() + y * c.y() + c.z());
      const double w1 = (x * e1.x() + y * e1.y() + e1.z()) * inverse_depth;
      const double w2 = (x * e2.x() + y * e2.y() + e2.z()) * inverse_depth;
      const double w_norm2 = w1 * w1 + w2 * w2;
      if (w_norm2 >= outside2) continue;
      if (w_norm2 <= inside2) {
        row[i] = plateau;
        continue;
      }
      // Signed distance to the edge in pixels, (t - |w|) / |grad_px |w||,
      // and the share of the subsample's cell inside it.
      const double w_norm = std::sqrt(w_norm2);
      const double g1 = j(0, 0) * w1 + j(1, 0) * w2;
      const double g2 = j(0, 1) * w1 + j(1, 1) * w2;
      const double distance_px = (t - w_norm) * w_norm / (std::sqrt(g1 * g1 + g2 * g2) + 1e-300);
      const double coverage = std::clamp(0.5 + distance_px * s, 0.0, 1.0);
      if (coverage <= 0.0) continue;
      row[i] = static_cast<float>(row[i] * (1.0 - coverage) + coverage * plateau);
    }
  }
}

bool BoxesOverlap(const MarkerDraw& a, const MarkerDraw& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

int FindRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

void ImagingOptions::Check() const {
  if (format != core::PixelFormat::kMono8 && format != core::PixelFormat::kMono16) {
    throw core::Error("imaging options: format must be Mono8 or Mono16");
  }
  CheckRange("psf_sigma_px", psf_sigma_px, 0.0, 20.0);
  CheckRange("peak_level", peak_level, 0.0, 1e3);
  CheckRange("reference_distance_m", reference_distance_m, 1e-3, 1e4);
  CheckRange("background_level", background_level, 0.0, 1.0);
  CheckRange("noise_sigma", noise_sigma, 0.0, 1.0);
  CheckRange("full_well_electrons", full_well_electrons, 1.0, 1e9);
  CheckRange("exposure", exposure, 0.0, 1e3);
  CheckRange("camera_threshold", camera_threshold, 0.0, 1.0);
  if (supersampling < 1 || supersampling > 16) {
    throw core::Error("imaging options: supersampling = " + std::to_string(supersampling) + " is not in [1, 16]");
  }
}

void ApplyCameraThreshold(const ImagingOptions& options, core::Image& image) {
  if (!(options.camera_threshold > 0.0) || image.Empty()) return;
  const int threshold =
      static_cast<int>(std::ceil(options.camera_threshold * core::MaxGreyLevel(image.Format()) - 1e-9));
  for (int y = 0; y < image.Height(); ++y) {
    if (image.Format() == core::PixelFormat::kMono16) {
      for (std::uint16_t& pixel : image.Row16(y)) pixel = pixel < threshold ? 0 : pixel;
    } else {
      for (std::uint8_t& pixel : image.Row8(y)) pixel = pixel < threshold ? 0 : pixel;
    }
  }
}

void RenderMarkerImage(const core::Camera& camera, std::span<const MarkerSphere> markers,
                       std::span<const bool> visible, const ImagingOptions& options, SeededRandom& random,
                       core::Image& image) {
  options.Check();
  if (!visible.empty() && visible.size() != markers.size()) {
    throw core::Error("RenderMarkerImage: " + std::to_string(visible.size()) + " visibility flags for " +
                      std::to_string(markers.size()) + " markers");
  }
  if (image.Empty() || image.Size() != camera.image_size || image.Format() != options.format) {
    image = core::Image(camera.image_size, options.format);
  }
  FillBackground(options.background_level, options.noise, options.noise_sigma, random, image);

  const PsfKernel kernel(options.psf_sigma_px, options.supersampling);
  const double max_reach = MaxRayReach(camera);
  std::vector<MarkerDraw> draws;
  draws.reserve(markers.size());
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (!visible.empty() && !visible[i]) continue;
    if (std::optional<MarkerDraw> draw = PrepareMarker(camera, markers[i], options, kernel.RadiusPx(), max_reach)) {
      draws.push_back(*draw);
    }
  }
  // Markers whose boxes overlap are drawn into one tile, far to near, so the
  // nearer one hides the farther one subsample by subsample.
  const int n = static_cast<int>(draws.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (BoxesOverlap(draws[a], draws[b])) parent[FindRoot(parent, a)] = FindRoot(parent, b);
    }
  }
  std::vector<int> group(n);
  for (int i = 0; i < n; ++i) group[i] = FindRoot(parent, i);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (group[a] != group[b]) return group[a] < group[b];
    return draws[a].cone.distance_m > draws[b].cone.distance_m;  // far first
  });

  // The sensor's well clips the signal at full scale; the dark level rides
  // on top and the converter clips the sum at full scale again.
  constexpr double kClipLevel = 1.0;
  std::optional<PsfKernel> single_sample_kernel;
  std::optional<SubsampleKernel> subsample_kernel, single_sample_subsample_kernel;
  RadianceTile tile;
  UndistortionGrid grid;
  SignalPatch patch;
  std::vector<double> scratch, xs, ys;
  std::vector<float> clip_scratch, blurred;
  for (int begin = 0; begin < n;) {
    int end = begin + 1;
    while (end < n && group[order[end]] == group[order[begin]]) ++end;
    int x0 = draws[order[begin]].x0, x1 = draws[order[begin]].x1;
    int y0 = draws[order[begin]].y0, y1 = draws[order[begin]].y1;
    for (int k = begin + 1; k < end; ++k) {
      const MarkerDraw& draw = draws[order[k]];
      x0 = std::min(x0, draw.x0);
      x1 = std::max(x1, draw.x1);
      y0 = std::min(y0, draw.y0);
      y1 = std::max(y1, draw.y1);
    }
    const bool huge = static_cast<long>(x1 - x0) * (y1 - y0) > kMaxSupersampledTilePixels;
    double brightest = 0.0;
    for (int k = begin; k < end; ++k) brightest = std::max(brightest, draws[order[k]].plateau);
    const bool clip_subsamples = !options.clip_whole_pixels && brightest > kClipLevel;
    tile.Reset(x0, y0, x1 - x0, y1 - y0, huge ? 1 : options.supersampling);
    for (int k = begin; k < end; ++k) DrawMarker(camera, draws[order[k]], grid, xs, ys, tile);
    if (clip_subsamples) {
      std::optional<SubsampleKernel>& blur = huge ? single_sample_subsample_kernel : subsample_kernel;
      if (!blur) blur.emplace(options.psf_sigma_px, tile.Supersampling());
      IntegrateOverPixelsClipped(tile, *blur, kClipLevel, clip_scratch, blurred, patch);
    } else {
      if (huge && !single_sample_kernel) single_sample_kernel.emplace(options.psf_sigma_px, 1);
      IntegrateOverPixels(tile, huge ? *single_sample_kernel : kernel, scratch, patch);
    }
    AddSignal(patch, options.full_well_electrons, options.noise ? &random : nullptr, image);
    begin = end;
  }
}

Eigen::Vector2d SphereImageCentroidPx(const core::Camera& camera, const MarkerSphere& marker) {
  return MomentsOf(camera, marker).centroid_px;
}

double SphereImageDiameterPx(const core::Camera& camera, const MarkerSphere& marker) {
  return 2.0 * std::sqrt(MomentsOf(camera, marker).area_px2 / std::numbers::pi);
}

}  // namespace opticap::synthetic
