#pragma once
// A small RGB raster for the calibration report's pictures: anti-aliased
// lines and discs, rectangles, and text in a built-in 5 x 9 bitmap font.
// Coordinates are in pixels with (0, 0) the centre of the top-left pixel,
// as for camera images. Drawing outside the canvas (or its clip rectangle)
// is cut off, never an error. Everything is computed in a fixed order with
// plain arithmetic: the same calls give the same pixels.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace opticap::calib::raster {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;

  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// A rectangle of whole pixels: columns x_px .. x_px + width_px - 1, rows
// y_px .. y_px + height_px - 1.
struct PixelRect {
  int x_px = 0;
  int y_px = 0;
  int width_px = 0;
  int height_px = 0;

  bool Overlaps(const PixelRect& other) const;
  bool Contains(const PixelRect& other) const;
};

class RasterCanvas {
 public:
  // Throws core::Error for sides not positive or above 16384.
  RasterCanvas(int width_px, int height_px, Rgb background);

  int Width() const { return width_; }
  int Height() const { return height_; }
  Rgb Pixel(int x, int y) const;
  // R, G, B per pixel, rows top first.
  std::span<const std::uint8_t> Bytes() const { return bytes_; }

  // Limits all drawing to `clip` (cut to the canvas); ResetClip: the whole canvas.
  void SetClip(const PixelRect& clip);
  void ResetClip();

  // Blends `colour` over pixel (x, y) with weight `alpha` in 0..1.
  void Blend(int x, int y, Rgb colour, double alpha);

  // A segment of `width_px` with round ends; edges anti-aliased over a pixel.
  void DrawLine(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double width_px, Rgb colour,
                double opacity = 1.0);
  // The same in dashes of `dash_px` with gaps as long.
  void DrawDashedLine(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double width_px, double dash_px,
                      Rgb colour, double opacity = 1.0);
  void FillCircle(const Eigen::Vector2d& centre, double radius_px, Rgb colour, double opacity = 1.0);
  void StrokeCircle(const Eigen::Vector2d& centre, double radius_px, double width_px, Rgb colour);
  void FillRect(const PixelRect& rect, Rgb colour, double opacity = 1.0);
  // The rectangle's outline, `thickness_px` wide inside it.
  void StrokeRect(const PixelRect& rect, Rgb colour, int thickness_px = 1);

  // Text with its top-left corner at (x, y), each font pixel drawn as a
  // scale x scale square. ASCII 32..126 and the UTF-8 '°', '×' and 'σ';
  // any other character is drawn as '?'. '\n' starts a new line.
  void DrawText(int x, int y, std::string_view text, Rgb colour, int scale);

  // The box DrawText covers for `text` at (x, y).
  static PixelRect TextBox(int x, int y, std::string_view text, int scale);
  static constexpr int kGlyphWidth = 5;
  static constexpr int kGlyphHeight = 9;  // 7 above the baseline, 2 for descenders
  static constexpr int kAdvance = 6;      // glyph and a column of space
  static constexpr int kLineHeight = 11;

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> bytes_;
  PixelRect clip_;
};

}  // namespace opticap::calib::raster
