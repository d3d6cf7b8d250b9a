#pragma once

// The pieces the SVG plot is drawn with: value ranges, a panel's axes (data to pixels), its frame
// with ticks and titles, arrows, polylines, and text escaping.

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace mspddp::client::svg {

// Canvas: three panels side by side, a legend row below.
constexpr double kPanelW = 360, kPanelH = 300, kMarginL = 60, kMarginT = 50, kGap = 90;
constexpr double kWidth = kMarginL + 3 * kPanelW + 2 * kGap + 30;
constexpr double kHeight = kMarginT + kPanelH + 90;
extern const char* const kSeriesColors[4];
extern const char* const kSegmentColors[8];

std::string Escape(const std::string& text);

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v);
  // Empty or flat ranges still get a usable width; a margin keeps markers inside the frame.
  Range Padded(double fraction) const;
};

// Maps data coordinates into one panel's pixel box (y up in data, down on screen).
struct Axes {
  double left, top, width, height;
  Range x, y;
  double Px(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * width; }
  double Py(double v) const { return top + height - (v - y.lo) / (y.hi - y.lo) * height; }
  double PixelsPerX() const { return width / (x.hi - x.lo); }
  double PixelsPerY() const { return height / (y.hi - y.lo); }
};

// The panel's border, grid lines with tick labels, title above, axis labels.
void AppendFrame(const Axes& a, const std::string& title, const std::string& x_label,
                 const std::string& y_label, std::string* svg);

// An arrow of length_px from (px, py) along the screen direction (dx, dy) (normalised here).
void AppendArrow(double px, double py, double dx, double dy, double length_px,
                 const std::string& color, std::string* svg);

// Points in pixels; a point that prints the same as the one before is left out.
void AppendPolyline(const std::vector<std::pair<double, double>>& points, const std::string& color,
                    bool dashed, std::string* svg, double stroke_width = 1.8);

}  // namespace mspddp::client::svg
