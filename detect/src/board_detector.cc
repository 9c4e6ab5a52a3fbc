#include "opticap/detect/board_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aruco_board_detector.h"
#include "opticap/core/error.h"

namespace opticap::detect {

void BoardDetectorOptions::Check() const {
  if (chessboard_half_window_px < 0 || chessboard_half_window_px > 30) {
    throw core::Error("BoardDetectorOptions.chessboard_half_window_px " + std::to_string(chessboard_half_window_px) +
                      " is not in 0..30");
  }
  if (refine_half_window_px < 0 || refine_half_window_px > 30) {
    throw core::Error("BoardDetectorOptions.refine_half_window_px " + std::to_string(refine_half_window_px) +
                      " is not in 0..30");
  }
  if (!std::isfinite(apriltag_decimate) || apriltag_decimate < 1.0 || apriltag_decimate > 8.0) {
    throw core::Error("BoardDetectorOptions.apriltag_decimate " + std::to_string(apriltag_decimate) +
                      " is not in [1, 8]");
  }
}

// Helpers in a named namespace: the library builds in batches (unity build),
// where anonymous namespaces of several sources meet.
namespace board_detector_internal {

// ---- images ------------------------------------------------------------------

// An 8-bit copy of the image. Mono16 is scaled so that its brightest pixel
// becomes 255: a 10- or 12-bit camera's counts fill the detectors' range
// rather than its lowest sixteenth.
cv::Mat Grey8(const core::Image& image) {
  cv::Mat grey(image.Height(), image.Width(), CV_8UC1);
  if (image.Format() == core::PixelFormat::kMono8) {
    std::copy(image.Bytes().begin(), image.Bytes().end(), grey.data);
    return grey;
  }
  int brightest = 1;
  for (int y = 0; y < image.Height(); ++y) {
    for (const std::uint16_t value : image.Row16(y)) brightest = std::max<int>(brightest, value);
  }
  for (int y = 0; y < image.Height(); ++y) {
    const std::span<const std::uint16_t> row = image.Row16(y);
    std::uint8_t* out = grey.ptr<std::uint8_t>(y);
    for (std::size_t x = 0; x < row.size(); ++x) {
      out[x] = static_cast<std::uint8_t>((static_cast<int>(row[x]) * 255 + brightest / 2) / brightest);
    }
  }
  return grey;
}

// Bilinear interpolation at (x, y), OpenCV's pixel convention; the caller
// keeps (x, y) at least one pixel inside the image.
double Sample(const cv::Mat& grey, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0;
  const double fy = y - y0;
  const std::uint8_t* row0 = grey.ptr<std::uint8_t>(y0);
  const std::uint8_t* row1 = grey.ptr<std::uint8_t>(y0 + 1);
  return (1 - fy) * ((1 - fx) * row0[x0] + fx * row0[x0 + 1]) + fy * ((1 - fx) * row1[x0] + fx * row1[x0 + 1]);
}

bool Inside(const cv::Mat& grey, const Eigen::Vector2d& p, double margin) {
  return p.x() >= margin && p.y() >= margin && p.x() <= grey.cols - 1 - margin && p.y() <= grey.rows - 1 - margin;
}

// ---- AprilGrid (libapriltag) ---------------------------------------------------

struct FamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* family) const {
    if (family != nullptr && destroy != nullptr) destroy(family);
  }
};
using FamilyPtr = std::unique_ptr<apriltag_family_t, FamilyDeleter>;

FamilyPtr CreateFamily(std::string_view name) {
  struct Entry {
    std::string_view name;
    apriltag_family_t* (*create)();
    void (*destroy)(apriltag_family_t*);
  };
  static const Entry kEntries[] = {
      {"tag36h11", tag36h11_create, tag36h11_destroy},
      {"tag36h10", tag36h10_create, tag36h10_destroy},
      {"tag25h9", tag25h9_create, tag25h9_destroy},
      {"tag16h5", tag16h5_create, tag16h5_destroy},
      {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
      {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
      {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
      {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
      {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
  };
  for (const Entry& entry : kEntries) {
    if (entry.name == name) return FamilyPtr(entry.create(), FamilyDeleter{entry.destroy});
  }
  throw core::Error("no libapriltag family '" + std::string(name) + "'");
}

struct DetectorDeleter {
  void operator()(apriltag_detector_t* detector) const { apriltag_detector_destroy(detector); }
};
struct DetectionsDeleter {
  void operator()(zarray_t* detections) const { apriltag_detections_destroy(detections); }
};

struct TagDetection {
  int id = -1;
  double decision_margin = 0.0;
  std::array<Eigen::Vector2d, 4> corners_px;  // OpenCV's pixel convention
};

// Every tag of the board's family and id range libapriltag finds, each id
// once (the detection with the larger decision margin where it finds one
// twice).
std::vector<TagDetection> DetectTags(const cv::Mat& grey, const core::CalibrationBoard& board,
                                     const BoardDetectorOptions& options) {
  const FamilyPtr family = CreateFamily(board.tag_family);
  const std::unique_ptr<apriltag_detector_t, DetectorDeleter> detector(apriltag_detector_create());
  apriltag_detector_add_family(detector.get(), family.get());
  detector->quad_decimate = static_cast<float>(options.apriltag_decimate);
  detector->quad_sigma = 0.0f;
  detector->nthreads = 1;
  detector->refine_edges = true;
  image_u8_t frame{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), const_cast<std::uint8_t*>(grey.data)};
  const std::unique_ptr<zarray_t, DetectionsDeleter> found(apriltag_detector_detect(detector.get(), &frame));
  const int first_id = board.first_tag_id;
  const int last_id = board.first_tag_id + board.rows * board.cols - 1;
  std::map<int, TagDetection> by_id;
  for (int i = 0; i < zarray_size(found.get()); ++i) {
    apriltag_detection_t* detection = nullptr;
    zarray_get(found.get(), i, &detection);
    if (detection->id < first_id || detection->id > last_id) continue;  // not this board's
    TagDetection tag;
    tag.id = detection->id;
    tag.decision_margin = detection->decision_margin;
    // libapriltag puts pixel centres at +0.5.
    for (int c = 0; c < 4; ++c) tag.corners_px[c] = {detection->p[c][0] - 0.5, detection->p[c][1] - 0.5};
    const auto [at, inserted] = by_id.emplace(tag.id, tag);
    if (!inserted && tag.decision_margin > at->second.decision_margin) at->second = tag;
  }
  std::vector<TagDetection> tags;
  for (const auto& [id, tag] : by_id) tags.push_back(tag);
  return tags;
}

// The part of each edge, from the corner, fitted by the line through the
// corner.
constexpr double kCornerEdgeFraction = 0.6;

// How far inside the image a tag's corners must all be for the tag to count.
constexpr double kTagImageMargin_px = 3.0;

// Half-length of the window across a tag edge over which the paper is
// integrated (FitTagEdge).
constexpr double kEdgeWindow_px = 2.0;

// A straight line n . p = d (|n| = 1).
struct Line {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double offset = 0.0;
};

std::optional<Eigen::Vector2d> Intersect(const Line& a, const Line& b) {
  Eigen::Matrix2d m;
  m << a.normal.transpose(), b.normal.transpose();
  if (std::abs(m.determinant()) < 1e-6) return std::nullopt;
  return m.inverse() * Eigen::Vector2d(a.offset, b.offset);
}

// The edge of a tag's quad between corners `from` and `to`, with the tag's
// inside towards `inside` (one of the tag's other points), located to a
// fraction of a pixel: along normals spaced about a pixel apart (leaving
// 1.5 px at each end, where the neighbouring edge blurs in), how much of the
// outside's level there is within a short window across the current line
// gives where the step lies (the integral of the outside fraction across a
// straight blurred edge is the distance from the edge to the window's
// outer end, whatever the blur, if the blur is symmetric). The levels come
// from between the window and inner_px inside, outer_px outside. Returns
// the edge points in order from `from` to `to`.
std::optional<std::vector<Eigen::Vector2d>> FindTagEdge(const cv::Mat& grey, const Eigen::Vector2d& from,
                                                        const Eigen::Vector2d& to, const Eigen::Vector2d& inside,
                                                        double inner_px, double outer_px) {
  const Eigen::Vector2d along = to - from;
  const double length = along.norm();
  if (length < 6.0) return std::nullopt;
  const Eigen::Vector2d direction = along / length;
  Eigen::Vector2d normal(-direction.y(), direction.x());
  if (normal.dot(inside - from) > 0.0) normal = -normal;  // outward
  const double step = 0.25;
  const int steps_in = static_cast<int>(std::floor(inner_px / step));
  const int steps_out = static_cast<int>(std::floor(outer_px / step));
  const double margin = std::max(inner_px, outer_px) + 2.0;
  std::vector<Eigen::Vector2d> bases;
  std::vector<std::vector<double>> profiles;
  const int count = static_cast<int>(std::floor((length - 3.0) / 1.0)) + 1;
  for (int k = 0; k < count; ++k) {
    const double s = 1.5 + (count == 1 ? 0.5 * (length - 3.0) : k * (length - 3.0) / (count - 1));
    const Eigen::Vector2d base = from + s * direction;
    if (!Inside(grey, base, margin)) continue;
    std::vector<double> profile;
    for (int r = -steps_in; r <= steps_out; ++r) {
      const Eigen::Vector2d p = base + (r * step) * normal;
      profile.push_back(Sample(grey, p.x(), p.y()));
    }
    bases.push_back(base);
    profiles.push_back(std::move(profile));
  }
  if (bases.size() < 4) return std::nullopt;
  // Ink and paper levels: medians over the profiles' parts beyond the
  // integration window (the window's ends where the profile is that short).
  // An error in a level shifts the edge by the window's half-length times
  // the error over the step's height, so the window is kept short: wide
  // enough for the blur and a pixel's box.
  const int window_in = std::min(steps_in, static_cast<int>(std::lround(kEdgeWindow_px / step)));
  const int window_out = std::min(steps_out, static_cast<int>(std::lround(kEdgeWindow_px / step)));
  std::vector<double> insides, outsides;
  for (const std::vector<double>& profile : profiles) {
    for (int r = -steps_in; r <= -window_in; ++r) insides.push_back(profile[static_cast<std::size_t>(r + steps_in)]);
    for (int r = window_out; r <= steps_out; ++r) outsides.push_back(profile[static_cast<std::size_t>(r + steps_in)]);
  }
  const auto median = [](std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  // Ink inside and paper outside, or for a reversed border the other way
  // round: the fraction integrated is that of the outside's level.
  const double ink = median(insides);
  const double paper = median(outsides);
  if (std::abs(paper - ink) < 10.0) return std::nullopt;
  std::vector<Eigen::Vector2d> points;
  for (std::size_t k = 0; k < bases.size(); ++k) {
    const std::vector<double>& profile = profiles[k];
    double white = 0.0;  // trapezoid integral of the white fraction over the window, px
    for (int r = -window_in; r < window_out; ++r) {
      const std::size_t at = static_cast<std::size_t>(r + steps_in);
      white += 0.5 * step * ((profile[at] - ink) + (profile[at + 1] - ink)) / (paper - ink);
    }
    const double edge = window_out * step - white;  // outward from the base
    if (edge < -window_in * step || edge > window_out * step) continue;
    points.push_back(bases[k] + edge * normal);
  }
  if (points.size() < 8) return std::nullopt;
  return points;
}

// The total-least-squares line through points [first, last).
Line FitLine(const std::vector<Eigen::Vector2d>& points, std::size_t first, std::size_t last) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t k = first; k < last; ++k) mean += points[k];
  mean /= static_cast<double>(last - first);
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (std::size_t k = first; k < last; ++k) scatter += (points[k] - mean) * (points[k] - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  Line line;
  line.normal = solver.eigenvectors().col(0);  // smallest spread: across the edge
  line.offset = line.normal.dot(mean);
  return line;
}

// A tag's corners moved to the intersections of its four fitted border
// edges; unchanged where an edge cannot be fitted or a corner would move by
// more than half a module (then the fit saw something other than the edge).
void RefineByEdgeLines(const cv::Mat& grey, const core::CalibrationBoard& board, TagDetection& tag) {
  const core::AprilTagFamilyLayout* layout = core::FindAprilTagFamily(board.tag_family);
  const int modules = layout->width_at_border;
  const double spacing_modules = board.tag_spacing * modules;
  for (int iteration = 0; iteration < 2; ++iteration) {
    const std::array<Eigen::Vector2d, 4>& c = tag.corners_px;
    double edge_px = 0.0;
    for (int k = 0; k < 4; ++k) edge_px += 0.25 * (c[(k + 1) % 4] - c[k]).norm();
    const Eigen::Vector2d centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
    std::array<double, 4> inner_px, outer_px;
    for (int k = 0; k < 4; ++k) {
      // One module across edge k: the tag's depth along the edge's normal,
      // from the two neighbouring edges, over the modules.
      const Eigen::Vector2d along = (c[(k + 1) % 4] - c[k]).normalized();
      const Eigen::Vector2d normal(-along.y(), along.x());
      const double depth_px = 0.5 * (std::abs(normal.dot(c[(k + 2) % 4] - c[(k + 1) % 4])) +
                                     std::abs(normal.dot(c[(k + 3) % 4] - c[k])));
      const double module_px = depth_px / modules;
      // Inside: stay clear of the data bits one module in (less the blur).
      // Outside: of the next tag (the gap) and at most two modules out; for
      // a reversed border, of the data bits beyond its one-module black ring.
      inner_px[k] = module_px - 1.2;
      outer_px[k] = layout->reversed_border ? module_px - 1.2
                                            : std::min({2.0 * module_px, spacing_modules * module_px - 1.2, 6.0});
      if (inner_px[k] < 0.75 || outer_px[k] < 0.75) return;
    }
    const double module_px = edge_px / modules;
    std::array<std::vector<Eigen::Vector2d>, 4> edges;
    for (int k = 0; k < 4; ++k) {
      std::optional<std::vector<Eigen::Vector2d>> edge =
          FindTagEdge(grey, c[k], c[(k + 1) % 4], centre, inner_px[k], outer_px[k]);
      if (!edge) return;
      edges[k] = std::move(*edge);
    }
    std::array<Eigen::Vector2d, 4> refined;
    for (int k = 0; k < 4; ++k) {
      // Corner k ends edge k - 1 and starts edge k. Lens distortion bends
      // the edges a little: the lines are fitted to the part of each edge
      // nearer the corner.
      const std::vector<Eigen::Vector2d>& before = edges[(k + 3) % 4];
      const std::vector<Eigen::Vector2d>& after = edges[k];
      const std::size_t before_count = static_cast<std::size_t>(std::ceil(kCornerEdgeFraction * before.size()));
      const std::size_t after_count = static_cast<std::size_t>(std::ceil(kCornerEdgeFraction * after.size()));
      const std::optional<Eigen::Vector2d> corner =
          Intersect(FitLine(before, before.size() - before_count, before.size()), FitLine(after, 0, after_count));
      if (!corner || (*corner - c[k]).norm() > 0.5 * module_px) return;
      refined[k] = *corner;
    }
    tag.corners_px = refined;
  }
}

std::vector<DetectedCorner> DetectAprilGridCorners(const cv::Mat& grey, const core::CalibrationBoard& board,
                                                   const BoardDetectorOptions& options) {
  std::vector<TagDetection> tags = DetectTags(grey, board, options);
  // No tag of the family at all: perhaps a grid printed as Kalibr prints it,
  // whose 2-module borders libapriltag does not decode.
  if (tags.empty()) return internal::DetectKalibrAprilGridCorners(grey, board, options);
  std::map<std::pair<int, int>, int> index_of;  // (tag id, corner) -> index into board.Corners()
  const std::vector<core::BoardCorner> corners = board.Corners();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    index_of[{corners[i].tag_id, corners[i].corner}] = static_cast<int>(i);
  }
  std::vector<DetectedCorner> detected;
  for (TagDetection& tag : tags) {
    // A tag cut by the image's border can still decode, with the corners
    // beyond the border made up from the edges' directions: such tags are
    // left out.
    bool inside = true;
    for (const Eigen::Vector2d& corner : tag.corners_px) inside = inside && Inside(grey, corner, kTagImageMargin_px);
    if (!inside) continue;
    if (options.refine_tag_edges) RefineByEdgeLines(grey, board, tag);
    for (int k = 0; k < 4; ++k) detected.push_back({index_of.at({tag.id, k}), tag.corners_px[k]});
  }
  return detected;
}

// ---- chessboard (OpenCV) -------------------------------------------------------

// One way to number OpenCV's grid of found corners (w along its rows, h
// rows): grid point (a, b) is the board's inner corner (i, j).
struct GridNumbering {
  bool swap = false;  // i from b, j from a (square patterns only)
  bool flip_i = false;
  bool flip_j = false;
};

std::pair<int, int> BoardCell(const GridNumbering& numbering, int a, int b, int w, int h) {
  int i = numbering.swap ? b : a;
  int j = numbering.swap ? a : b;
  const int ni = numbering.swap ? h : w;
  const int nj = numbering.swap ? w : h;
  if (numbering.flip_i) i = ni - 1 - i;
  if (numbering.flip_j) j = nj - 1 - j;
  return {i, j};
}

// The board's inner corners in index order from OpenCV's grid (w x h,
// row-major), or none when no numbering fits: of the grid's symmetries,
// those that show the printed side (x to the right of y as the camera sees
// the board's face; the back would show it mirrored) and put black squares
// where the board has them (square (c, r) from the lower left is black when
// c + r is even), by the mean grey level sampled at every square's centre.
// When two numberings fit equally (the pattern looks the same turned by
// 180°, as when rows + cols is even), the one whose +y points more upwards
// in the image wins.
std::vector<DetectedCorner> NumberChessboardGrid(const cv::Mat& grey, const core::CalibrationBoard& board,
                                                 const std::vector<cv::Point2f>& found, int w, int h) {
  const int inner_cols = board.cols - 1;
  const int inner_rows = board.rows - 1;
  const auto grid = [&](int a, int b) { return Eigen::Vector2d(found[b * w + a].x, found[b * w + a].y); };
  struct Candidate {
    GridNumbering numbering;
    double score = 0.0;
    double up = 0.0;
  };
  std::vector<Candidate> candidates;
  for (const bool swap : {false, true}) {
    // OpenCV's rows run along the board's rows (w = inner_cols), or for a
    // square pattern perhaps along its columns.
    if (!swap && !(w == inner_cols && h == inner_rows)) continue;
    if (swap && !(w == inner_rows && h == inner_cols)) continue;
    for (const bool flip_i : {false, true}) {
      for (const bool flip_j : {false, true}) {
        Candidate candidate;
        candidate.numbering = {swap, flip_i, flip_j};
        // The image positions of the board's inner corners under this
        // numbering.
        std::vector<Eigen::Vector2d> at(static_cast<std::size_t>(inner_cols * inner_rows));
        for (int b = 0; b < h; ++b) {
          for (int a = 0; a < w; ++a) {
            const auto [i, j] = BoardCell(candidate.numbering, a, b, w, h);
            at[static_cast<std::size_t>(j * inner_cols + i)] = grid(a, b);
          }
        }
        const auto corner = [&](int i, int j) { return at[static_cast<std::size_t>(j * inner_cols + i)]; };
        // Handedness: +x then +y turn as the image's u then -v do.
        const Eigen::Vector2d dx = corner(inner_cols - 1, 0) - corner(0, 0);
        const Eigen::Vector2d dy = corner(0, inner_rows - 1) - corner(0, 0);
        if (dx.x() * dy.y() - dx.y() * dy.x() >= 0.0) continue;
        candidate.up = -dy.normalized().y();
        // Square (c, r) has inner corners (c - 1 .. c, r - 1 .. r); outer
        // squares are extrapolated from the nearest inner cell.
        double score = 0.0;
        for (int r = 0; r < board.rows; ++r) {
          for (int c = 0; c < board.cols; ++c) {
            const int i0 = std::clamp(c - 1, 0, inner_cols - 2);
            const int j0 = std::clamp(r - 1, 0, inner_rows - 2);
            const Eigen::Vector2d p00 = corner(i0, j0), p10 = corner(i0 + 1, j0), p01 = corner(i0, j0 + 1),
                                  p11 = corner(i0 + 1, j0 + 1);
            // Bilinear in the cell's coordinates: the square's centre is at
            // (c - 0.5 - i0, r - 0.5 - j0) in units of the cell.
            const double u = c - 0.5 - i0;
            const double v = r - 0.5 - j0;
            const Eigen::Vector2d centre =
                (1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + (1 - u) * v * p01 + u * v * p11;
            if (!Inside(grey, centre, 1.0)) continue;
            const double level = Sample(grey, centre.x(), centre.y());
            score += ((c + r) % 2 == 0 ? -1.0 : 1.0) * level;
          }
        }
        candidate.score = score;
        candidates.push_back(candidate);
      }
    }
  }
  if (candidates.empty()) return {};
  const Candidate* best = &candidates.front();
  for (const Candidate& candidate : candidates) {
    const double tolerance = 1e-6 * (std::abs(candidate.score) + std::abs(best->score)) + 1e-9;
    if (candidate.score > best->score + tolerance ||
        (std::abs(candidate.score - best->score) <= tolerance && candidate.up > best->up)) {
      best = &candidate;
    }
  }
  if (best->score <= 0.0) return {};  // no numbering puts dark squares where the board has black ones
  std::vector<DetectedCorner> detected;
  for (int b = 0; b < h; ++b) {
    for (int a = 0; a < w; ++a) {
      const auto [i, j] = BoardCell(best->numbering, a, b, w, h);
      detected.push_back({j * inner_cols + i, grid(a, b)});
    }
  }
  return detected;
}

std::vector<DetectedCorner> DetectChessboardCorners(const cv::Mat& grey, const core::CalibrationBoard& board,
                                                    const BoardDetectorOptions& options) {
  const cv::Size pattern(board.cols - 1, board.rows - 1);
  std::vector<cv::Point2f> found;
  // (findChessboardCornersSB, with CALIB_CB_EXHAUSTIVE | CALIB_CB_ACCURACY,
  // was less accurate on rendered boards and farther from OpenCV's
  // reference corners on real ones: docs/detect.md.)
  // CALIB_CB_FAST_CHECK: without it an image showing no board takes
  // seconds (at 640 x 512) before OpenCV gives up.
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(grey, pattern, found, flags)) {
    return {};
  }
  if (static_cast<int>(found.size()) != pattern.area()) return {};
  if (options.chessboard_half_window_px > 0) {
    // The window stays inside the squares around every corner: at most 0.45
    // of the shortest distance between neighbouring corners. (A window per
    // corner, up to 0.45 of its own neighbours' distance, made the board's
    // rows on the real views less straight: docs/detect.md.)
    double square_px = 1e9;
    for (int b = 0; b < pattern.height; ++b) {
      for (int a = 0; a < pattern.width; ++a) {
        const cv::Point2f& p = found[static_cast<std::size_t>(b * pattern.width + a)];
        if (a + 1 < pattern.width) {
          square_px =
              std::min<double>(square_px, cv::norm(found[static_cast<std::size_t>(b * pattern.width + a + 1)] - p));
        }
        if (b + 1 < pattern.height) {
          square_px =
              std::min<double>(square_px, cv::norm(found[static_cast<std::size_t>((b + 1) * pattern.width + a)] - p));
        }
      }
    }
    const int half = std::min(options.chessboard_half_window_px, static_cast<int>(std::floor(0.45 * square_px)));
    if (half >= 2) {
      cv::cornerSubPix(grey, found, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    }
  }
  return NumberChessboardGrid(grey, board, found, pattern.width, pattern.height);
}

}  // namespace board_detector_internal

std::vector<DetectedCorner> DetectBoardCorners(const core::Image& image, const core::CalibrationBoard& board,
                                               const BoardDetectorOptions& options) {
  options.Check();
  board.Check();
  if (image.Empty()) throw core::Error("DetectBoardCorners: the image is empty");
  if (board.kind == core::BoardKind::kChessboard && (board.rows < 4 || board.cols < 4)) {
    throw core::Error("DetectBoardCorners: a chessboard of " + std::to_string(board.rows) + " x " +
                      std::to_string(board.cols) + " squares; OpenCV's detector needs at least 4 a side");
  }
  const cv::Mat grey = board_detector_internal::Grey8(image);
  std::vector<DetectedCorner> corners;
  try {
    switch (board.kind) {
      case core::BoardKind::kAprilGrid:
        corners = board.corner_squares ? internal::DetectKalibrAprilGridCorners(grey, board, options)
                                       : board_detector_internal::DetectAprilGridCorners(grey, board, options);
        break;
      case core::BoardKind::kChessboard:
        corners = board_detector_internal::DetectChessboardCorners(grey, board, options);
        break;
      case core::BoardKind::kCharuco:
        corners = internal::DetectCharucoCorners(grey, board, options);
        break;
    }
  } catch (const cv::Exception& error) {
    throw core::Error(std::string("DetectBoardCorners: OpenCV failed: ") + error.what());
  }
  std::sort(corners.begin(), corners.end(),
            [](const DetectedCorner& a, const DetectedCorner& b) { return a.index < b.index; });
  return corners;
}

}  // namespace opticap::detect
