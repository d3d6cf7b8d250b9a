#include "client/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"

namespace mspddp::client {
namespace {

using planner::v1::PlanRequest;
using planner::v1::Pose2D;

constexpr double kPanelW = 360, kPanelH = 300, kMarginL = 60, kMarginT = 50, kGap = 90;
constexpr double kWidth = kMarginL + 3 * kPanelW + 2 * kGap + 30;
constexpr double kHeight = kMarginT + kPanelH + 90;
const char* const kSeriesColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
const char* const kSegmentColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                      "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::string Escape(const std::string& text) {
  return absl::StrReplaceAll(text,
                             {{"&", "&amp;"}, {"<", "&lt;"}, {">", "&gt;"}, {"\"", "&quot;"}});
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // Empty or flat ranges still get a usable width; a margin keeps markers inside the frame.
  Range Padded(double fraction) const {
    Range r = *this;
    if (!(r.lo <= r.hi)) r = {0, 1};
    if (r.hi - r.lo < 1e-9) r = {r.lo - 0.5, r.hi + 0.5};
    const double pad = (r.hi - r.lo) * fraction;
    return {r.lo - pad, r.hi + pad};
  }
};

// Maps data coordinates into one panel's pixel box (y up in data, down on screen).
struct Axes {
  double left, top, width, height;
  Range x, y;
  double Px(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * width; }
  double Py(double v) const { return top + height - (v - y.lo) / (y.hi - y.lo) * height; }
};

double NiceStep(double span) {
  const double raw = span / 5;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10 * mag;
}

void AppendFrame(const Axes& a, const std::string& title, const std::string& x_label,
                 const std::string& y_label, std::string* svg) {
  absl::StrAppendFormat(svg,
                        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
                        "stroke=\"#333\"/>\n",
                        a.left, a.top, a.width, a.height);
  for (int axis = 0; axis < 2; ++axis) {
    const Range& r = axis == 0 ? a.x : a.y;
    const double step = NiceStep(r.hi - r.lo);
    for (double v = std::ceil(r.lo / step) * step; v <= r.hi + 1e-9 * step; v += step) {
      const std::string label = absl::StrFormat("%g", std::abs(v) < 1e-9 * step ? 0.0 : v);
      if (axis == 0) {
        absl::StrAppendFormat(
            svg,
            "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
            "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
            a.Px(v), a.top, a.Px(v), a.top + a.height, a.Px(v), a.top + a.height + 16, label);
      } else {
        absl::StrAppendFormat(
            svg,
            "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
            "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%s</text>\n",
            a.left, a.Py(v), a.left + a.width, a.Py(v), a.left - 6, a.Py(v) + 4, label);
      }
    }
  }
  absl::StrAppendFormat(svg,
                        "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" "
                        "font-weight=\"bold\">%s</text>\n",
                        a.left + a.width / 2, a.top - 12, Escape(title));
  absl::StrAppendFormat(svg, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
                        a.left + a.width / 2, a.top + a.height + 36, Escape(x_label));
  absl::StrAppendFormat(svg,
                        "<text transform=\"translate(%.1f,%.1f) rotate(-90)\" "
                        "text-anchor=\"middle\">%s</text>\n",
                        a.left - 42, a.top + a.height / 2, Escape(y_label));
}

// Arrow of fixed pixel length pointing along heading_deg (counter-clockwise from +x).
void AppendArrow(double px, double py, double heading_deg, double length_px,
                 const std::string& color, std::string* svg) {
  const double h = heading_deg * std::numbers::pi / 180.0;
  const double dx = std::cos(h), dy = -std::sin(h);
  const double tx = px + length_px * dx, ty = py + length_px * dy;
  const double head = 0.35 * length_px;
  const double lx = tx - head * (dx * 0.866 - dy * 0.5), ly = ty - head * (dy * 0.866 + dx * 0.5);
  const double rx = tx - head * (dx * 0.866 + dy * 0.5), ry = ty - head * (dy * 0.866 - dx * 0.5);
  absl::StrAppendFormat(svg,
                        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                        "stroke-width=\"1.5\"/><polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\" "
                        "fill=\"%s\"/>\n",
                        px, py, tx, ty, color, tx, ty, lx, ly, rx, ry, color);
}

void AppendPolyline(const std::vector<std::pair<double, double>>& points, const std::string& color,
                    bool dashed, std::string* svg) {
  if (points.empty()) return;
  std::string coords;
  for (const auto& [x, y] : points) absl::StrAppendFormat(&coords, "%.1f,%.1f ", x, y);
  absl::StrAppendFormat(
      svg, "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.8\"%s/>\n", coords,
      color, dashed ? " stroke-dasharray=\"6,4\"" : "");
}

std::vector<Pose2D> Targets(const PlanRequest& request) {
  std::vector<Pose2D> targets = {request.start()};
  for (const auto& w : request.waypoints()) targets.push_back(w.pose());
  targets.push_back(request.goal());
  return targets;
}

void AppendPathPanel(const PlanRequest& request, const std::vector<PlotSeries>& series, double left,
                     std::string* svg) {
  Range xr, yr;
  const std::vector<Pose2D> targets = Targets(request);
  for (const Pose2D& t : targets) xr.Add(t.x_m()), yr.Add(t.y_m());
  for (const PlotSeries& s : series) {
    for (const auto& p : s.result->trajectory()) xr.Add(p.x_m()), yr.Add(p.y_m());
  }
  // Equal scale on both axes so headings look right.
  xr = xr.Padded(0.08), yr = yr.Padded(0.08);
  const double span = std::max((xr.hi - xr.lo) / kPanelW, (yr.hi - yr.lo) / kPanelH);
  const double cx = (xr.lo + xr.hi) / 2, cy = (yr.lo + yr.hi) / 2;
  Axes a{left,
         kMarginT,
         kPanelW,
         kPanelH,
         {cx - span * kPanelW / 2, cx + span * kPanelW / 2},
         {cy - span * kPanelH / 2, cy + span * kPanelH / 2}};
  AppendFrame(a, "(a) flight path", "x (m)", "y (m)", svg);
  for (size_t k = 0; k < series.size(); ++k) {
    const std::string color = kSeriesColors[k % 4];
    std::vector<std::pair<double, double>> points;
    for (const auto& p : series[k].result->trajectory())
      points.emplace_back(a.Px(p.x_m()), a.Py(p.y_m()));
    AppendPolyline(points, color, k > 0, svg);
    const int n = series[k].result->trajectory_size();
    for (int i = n / 16; n > 0 && i < n; i += std::max(1, n / 8)) {
      const auto& p = series[k].result->trajectory(i);
      AppendArrow(a.Px(p.x_m()), a.Py(p.y_m()), p.heading_deg(), 14, color, svg);
    }
  }
  for (size_t i = 0; i < targets.size(); ++i) {
    const Pose2D& t = targets[i];
    // A waypoint's (or the goal's) acceptance circle, and its heading unless free.
    const bool is_waypoint = i > 0 && i + 1 < targets.size();
    const bool is_goal = i > 0 && i + 1 == targets.size();
    const double radius_m = is_waypoint ? request.waypoints(i - 1).acceptance_radius_m()
                            : is_goal   ? request.goal_acceptance_radius_m()
                                        : 0.0;
    const bool heading_free = is_waypoint ? request.waypoints(i - 1).heading_free()
                                          : is_goal && request.goal_heading_free();
    if (radius_m > 0.0) {
      absl::StrAppendFormat(svg,
                            "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"none\" "
                            "stroke=\"#888\" stroke-dasharray=\"3,3\"/>\n",
                            a.Px(t.x_m()), a.Py(t.y_m()), radius_m / span);
    }
    absl::StrAppendFormat(svg, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"#000\"/>\n",
                          a.Px(t.x_m()), a.Py(t.y_m()));
    if (!heading_free) AppendArrow(a.Px(t.x_m()), a.Py(t.y_m()), t.heading_deg(), 22, "#000", svg);
    const std::string name = i == 0                    ? "start"
                             : i + 1 == targets.size() ? "goal"
                                                       : absl::StrCat("WP", i);
    absl::StrAppendFormat(svg, "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", a.Px(t.x_m()) + 6,
                          a.Py(t.y_m()) + 14, name);
  }
}

void AppendHeadingPanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  Range tr, hr;
  for (const PlotSeries& s : series) {
    for (const auto& p : s.result->trajectory()) tr.Add(p.t_s()), hr.Add(p.heading_deg());
  }
  Axes a{left, kMarginT, kPanelW, kPanelH, tr.Padded(0.02), hr.Padded(0.08)};
  AppendFrame(a, "(b) heading", "t (s)", "heading (deg)", svg);
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<std::pair<double, double>> points;
    for (const auto& p : series[k].result->trajectory())
      points.emplace_back(a.Px(p.t_s()), a.Py(p.heading_deg()));
    AppendPolyline(points, kSeriesColors[k % 4], k > 0, svg);
  }
}

// Durations per iteration from the progress events; iteration 0 is where the solve started each
// segment (the result's initial durations), and the result's final durations close each line.
std::vector<std::vector<std::pair<double, double>>> DurationHistory(const PlotSeries& s) {
  std::vector<std::vector<std::pair<double, double>>> lines(s.result->segments_size());
  for (int j = 0; j < s.result->segments_size(); ++j) {
    lines[j].emplace_back(0.0, s.result->segments(j).initial_duration_s());
  }
  for (const auto& p : *s.progress) {
    for (int j = 0; j < p.segment_durations_s_size() && j < static_cast<int>(lines.size()); ++j) {
      lines[j].emplace_back(p.iteration(), p.segment_durations_s(j));
    }
  }
  for (size_t j = 0; j < lines.size(); ++j) {
    const double it = s.result->iterations();
    if (lines[j].empty() || lines[j].back().first < it) {
      lines[j].emplace_back(it, s.result->segments(static_cast<int>(j)).duration_s());
    }
  }
  return lines;
}

void AppendDurationPanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  Range ir, dr;
  std::vector<std::vector<std::vector<std::pair<double, double>>>> histories;
  for (const PlotSeries& s : series) {
    histories.push_back(DurationHistory(s));
    for (const auto& line : histories.back()) {
      for (const auto& [it, d] : line) ir.Add(it), dr.Add(d);
    }
  }
  ir.Add(0);
  Axes a{left, kMarginT, kPanelW, kPanelH, ir.Padded(0.02), dr.Padded(0.1)};
  AppendFrame(a, "(c) segment durations", "iteration", "duration (s)", svg);
  for (size_t k = 0; k < histories.size(); ++k) {
    for (size_t j = 0; j < histories[k].size(); ++j) {
      std::vector<std::pair<double, double>> points;
      for (const auto& [it, d] : histories[k][j]) points.emplace_back(a.Px(it), a.Py(d));
      AppendPolyline(points, kSegmentColors[j % 8], k > 0, svg);
      if (k == 0) {
        absl::StrAppendFormat(svg, "<text x=\"%.1f\" y=\"%.1f\" fill=\"%s\">TS%d</text>\n",
                              a.left + a.width - 34, a.top + 16 + 14 * j, kSegmentColors[j % 8],
                              j + 1);
      }
    }
  }
}

void AppendLegend(const std::vector<PlotSeries>& series, std::string* svg) {
  for (size_t k = 0; k < series.size(); ++k) {
    const double x = kMarginL + 160 * k, y = kHeight - 18;
    absl::StrAppendFormat(svg,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                          "stroke-width=\"2\"%s/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
                          x, y - 4, x + 30, y - 4, kSeriesColors[k % 4],
                          k > 0 ? " stroke-dasharray=\"6,4\"" : "", x + 36, y,
                          Escape(series[k].label));
  }
}

}  // namespace

std::string RenderSvg(const PlanRequest& request, const std::vector<PlotSeries>& series) {
  std::string svg = absl::StrFormat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
      "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"#fff\"/>\n",
      kWidth, kHeight, kWidth, kHeight);
  absl::StrAppendFormat(
      &svg, "<title>%s</title>\n",
      Escape(request.request_id().empty() ? "mspddp plan" : request.request_id()));
  AppendPathPanel(request, series, kMarginL, &svg);
  AppendHeadingPanel(series, kMarginL + kPanelW + kGap, &svg);
  AppendDurationPanel(series, kMarginL + 2 * (kPanelW + kGap), &svg);
  AppendLegend(series, &svg);
  svg += "</svg>\n";
  return svg;
}

}  // namespace mspddp::client
