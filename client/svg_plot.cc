#include "client/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/geo_frame.h"
#include "client/svg_durations.h"
#include "client/svg_primitives.h"

namespace mspddp::client {
namespace {

using planner::v1::PlanRequest;
using planner::v1::Pose2D;
using svg::AppendArrow;
using svg::AppendFrame;
using svg::AppendPolyline;
using svg::Axes;
using svg::Escape;
using svg::kHeight;
using svg::kMarginL;
using svg::kMarginT;
using svg::kPanelH;
using svg::kPanelW;
using svg::kSeriesColors;
using svg::Range;

// At most this many target labels (start and goal included), spread evenly over the waypoints.
constexpr int kMaxTargetLabels = 20;
// A path's box more elongated than this (in the panel's proportions) is drawn with each axis at
// its own scale, the stretch said in the title, rather than as a strip a few pixels high.
constexpr double kMaxEqualScaleStretch = 4.0;
// More waypoints than this: only the labelled ones get a marker (the others would be a smear).
constexpr int kMaxUnlabelledMarkers = 150;
constexpr char kHalo[] = " stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\"";
constexpr double kCharWidth_px = 8.0, kTextHeight_px = 12;  // 12 px sans-serif, generously

// Zones: exclusion filled translucent red with a solid outline, inclusion (fences) a dashed green
// outline, each one's margin a thin dotted outline offset by it (outwards from an exclusion zone,
// inwards in a fence), the name as a label.
constexpr char kExclusionColor[] = "#d62728", kInclusionColor[] = "#2ca02c";
constexpr char kExclusionStyle[] =
    "fill=\"#d62728\" fill-opacity=\"0.18\" stroke=\"#d62728\" "
    "stroke-width=\"1.5\"";
constexpr char kInclusionStyle[] =
    "fill=\"none\" stroke=\"#2ca02c\" stroke-width=\"1.8\" "
    "stroke-dasharray=\"8,4\"";
constexpr char kMarginDash[] = "stroke-width=\"0.8\" stroke-dasharray=\"1.5,2.5\"";
constexpr int kZoneRingVertices = 64;

// A zone as the plot draws it, in the path panel's plane.
struct PlotZone {
  const planner::v1::Zone* zone = nullptr;
  bool is_circle = false;
  svg::Range x, y;               // the zone's extent with its margin
  PlanePoint center;             // a circle's
  double radius_m = 0;           // a circle's
  std::vector<PlanePoint> ring;  // a polygon's vertices
};

std::vector<PlotZone> PlotZones(const PlanRequest& request) {
  std::unique_ptr<GeoFrame> frame;
  if (request.has_home()) frame = std::make_unique<GeoFrame>(request.home());
  std::vector<PlotZone> zones;
  for (const auto& zone : request.zones()) {
    PlotZone z;
    z.zone = &zone;
    z.is_circle = ZoneCircleInPlane(zone, frame.get(), &z.center, &z.radius_m);
    const double grow_m = zone.inclusion() ? 0.0 : std::max(zone.margin_m(), 0.0);
    if (z.is_circle) {
      z.x.Add(z.center.x_m - z.radius_m - grow_m), z.x.Add(z.center.x_m + z.radius_m + grow_m);
      z.y.Add(z.center.y_m - z.radius_m - grow_m), z.y.Add(z.center.y_m + z.radius_m + grow_m);
    } else {
      z.ring = ZoneRingInPlane(zone, frame.get(), kZoneRingVertices);
      for (const PlanePoint& p : OffsetRing(z.ring, grow_m)) z.x.Add(p.x_m), z.y.Add(p.y_m);
    }
    if (z.x.lo <= z.x.hi) zones.push_back(std::move(z));
  }
  return zones;
}

std::string PathData(const Axes& a, const std::vector<PlanePoint>& ring) {
  std::string d;
  for (size_t i = 0; i < ring.size(); ++i) {
    absl::StrAppendFormat(&d, "%s%.1f,%.1f ", i == 0 ? "M" : "L", a.Px(ring[i].x_m),
                          a.Py(ring[i].y_m));
  }
  return d + "Z";
}

void AppendZones(const Axes& a, const std::vector<PlotZone>& zones, std::string* svg) {
  for (const PlotZone& z : zones) {
    const bool inclusion = z.zone->inclusion();
    const char* color = inclusion ? kInclusionColor : kExclusionColor;
    const double margin_m = std::max(z.zone->margin_m(), 0.0);
    const double offset_m = inclusion ? -margin_m : margin_m;
    const std::string id = absl::StrFormat(" data-zone=\"%s\"", Escape(z.zone->name()));
    if (z.is_circle) {
      const double px = a.Px(z.center.x_m), py = a.Py(z.center.y_m);
      absl::StrAppendFormat(svg,
                            "<ellipse class=\"zone\"%s cx=\"%.1f\" cy=\"%.1f\" rx=\"%.1f\" "
                            "ry=\"%.1f\" %s/>\n",
                            id, px, py, z.radius_m * a.PixelsPerX(), z.radius_m * a.PixelsPerY(),
                            inclusion ? kInclusionStyle : kExclusionStyle);
      if (margin_m > 0 && z.radius_m + offset_m > 0) {
        absl::StrAppendFormat(svg,
                              "<ellipse class=\"zone-margin\" cx=\"%.1f\" cy=\"%.1f\" "
                              "rx=\"%.1f\" ry=\"%.1f\" fill=\"none\" stroke=\"%s\" %s/>\n",
                              px, py, (z.radius_m + offset_m) * a.PixelsPerX(),
                              (z.radius_m + offset_m) * a.PixelsPerY(), color, kMarginDash);
      }
    } else {
      absl::StrAppendFormat(svg, "<path class=\"zone\"%s d=\"%s\" %s/>\n", id, PathData(a, z.ring),
                            inclusion ? kInclusionStyle : kExclusionStyle);
      if (margin_m > 0) {
        absl::StrAppendFormat(svg,
                              "<path class=\"zone-margin\" d=\"%s\" fill=\"none\" "
                              "stroke=\"%s\" %s/>\n",
                              PathData(a, OffsetRing(z.ring, offset_m)), color, kMarginDash);
      }
    }
  }
}

// Names after the path is drawn, over it: an exclusion zone's at its centre, a fence's inside its
// top.
void AppendZoneLabels(const Axes& a, const std::vector<PlotZone>& zones, std::string* svg) {
  for (const PlotZone& z : zones) {
    if (z.zone->name().empty()) continue;
    double x_m = z.center.x_m, y_m = z.center.y_m;
    if (!z.is_circle) {
      x_m = y_m = 0;
      for (const PlanePoint& p : z.ring) x_m += p.x_m / z.ring.size(), y_m += p.y_m / z.ring.size();
    }
    double px = a.Px(x_m), py = a.Py(y_m) + 4;
    if (z.zone->inclusion()) py = a.Py(z.y.hi) + 16;
    const double half_width_px = kCharWidth_px * z.zone->name().size() / 2;
    px = std::clamp(px, a.left + half_width_px + 2, a.left + a.width - half_width_px - 2);
    absl::StrAppendFormat(svg,
                          "<text class=\"zone-label\" x=\"%.1f\" y=\"%.1f\" "
                          "text-anchor=\"middle\" fill=\"%s\"%s>%s</text>\n",
                          px, py, z.zone->inclusion() ? "#1a6b1a" : "#8b1a1a", kHalo,
                          Escape(z.zone->name()));
  }
}

// A heading (degrees counter-clockwise from +x) as a direction on screen.
std::pair<double, double> ScreenDirection(const Axes& a, double heading_deg) {
  const double h = heading_deg * std::numbers::pi / 180.0;
  return {std::cos(h) * a.PixelsPerX(), -std::sin(h) * a.PixelsPerY()};
}

// The path panel's axes: equal scales unless that leaves the path a thin strip; the title says so.
Axes PathAxes(Range xr, Range yr, double left, std::string* title) {
  xr = xr.Padded(0.08), yr = yr.Padded(0.08);
  const double m_per_px_x = (xr.hi - xr.lo) / kPanelW, m_per_px_y = (yr.hi - yr.lo) / kPanelH;
  const double stretch = std::max(m_per_px_x / m_per_px_y, m_per_px_y / m_per_px_x);
  if (stretch > kMaxEqualScaleStretch) {
    absl::StrAppendFormat(title, ", %s stretched \u00d7%.*f", m_per_px_x > m_per_px_y ? "y" : "x",
                          stretch < 10 ? 1 : 0, stretch);
    return Axes{left, kMarginT, kPanelW, kPanelH, xr, yr};
  }
  // Equal scale on both axes so headings look right.
  const double span = std::max(m_per_px_x, m_per_px_y);
  const double cx = (xr.lo + xr.hi) / 2, cy = (yr.lo + yr.hi) / 2;
  return Axes{left,
              kMarginT,
              kPanelW,
              kPanelH,
              {cx - span * kPanelW / 2, cx + span * kPanelW / 2},
              {cy - span * kPanelH / 2, cy + span * kPanelH / 2}};
}

struct Box {
  double x0, y0, x1, y1;
  bool Overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// Which targets get a label: all of a short mission's; of a long one's, start, goal, and every
// stride-th waypoint whose label does not overlap one placed before (start and goal first).
std::vector<bool> LabelledTargets(const Axes& a, const std::vector<Pose2D>& targets,
                                  const std::vector<std::string>& names) {
  if (static_cast<int>(targets.size()) <= kMaxTargetLabels) {
    return std::vector<bool>(targets.size(), true);
  }
  const int waypoints = static_cast<int>(targets.size()) - 2;
  const int stride = std::max(1, (waypoints + kMaxTargetLabels - 3) / (kMaxTargetLabels - 2));
  std::vector<int> order = {0, static_cast<int>(targets.size()) - 1};
  for (int i = stride; i <= waypoints; i += stride) order.push_back(i);
  std::vector<bool> labelled(targets.size(), false);
  std::vector<Box> placed;
  for (int i : order) {
    const double x = a.Px(targets[i].x_m()) + 6, y = a.Py(targets[i].y_m()) + 14;
    const Box box{x, y - kTextHeight_px, x + kCharWidth_px * names[i].size(), y + 2};
    if (std::any_of(placed.begin(), placed.end(), [&](const Box& b) { return b.Overlaps(box); }))
      continue;
    placed.push_back(box);
    labelled[i] = true;
  }
  return labelled;
}

void AppendTrajectories(const Axes& a, const std::vector<PlotSeries>& series, std::string* svg) {
  for (size_t k = 0; k < series.size(); ++k) {
    const std::string color = kSeriesColors[k % 4];
    std::vector<std::pair<double, double>> points;
    for (const auto& p : series[k].result->trajectory())
      points.emplace_back(a.Px(p.x_m()), a.Py(p.y_m()));
    // Thinner over many segments, so that the turns stay apart.
    AppendPolyline(points, color, k > 0, svg, series[k].result->segments_size() > 12 ? 1.0 : 1.8);
    const int n = series[k].result->trajectory_size();
    for (int i = n / 16; n > 0 && i < n; i += std::max(1, n / 8)) {
      const auto& p = series[k].result->trajectory(i);
      const auto [dx, dy] = ScreenDirection(a, p.heading_deg());
      AppendArrow(a.Px(p.x_m()), a.Py(p.y_m()), dx, dy, 14, color, svg);
    }
  }
}

void AppendPathPanel(const PlanRequest& request, const std::vector<PlotSeries>& series, double left,
                     std::string* svg) {
  Range xr, yr;
  const std::vector<Pose2D> targets = TargetsInPlane(request);
  for (const Pose2D& t : targets) xr.Add(t.x_m()), yr.Add(t.y_m());
  const std::vector<PlotZone> zones = PlotZones(request);
  for (const PlotZone& z : zones) {
    xr.Add(z.x.lo), xr.Add(z.x.hi), yr.Add(z.y.lo), yr.Add(z.y.hi);
  }
  for (const PlotSeries& s : series) {
    for (const auto& p : s.result->trajectory()) xr.Add(p.x_m()), yr.Add(p.y_m());
  }
  const int waypoints = request.waypoints_size();
  const bool many = waypoints + 2 > kMaxTargetLabels;
  std::string title = "(a) flight path";
  if (many) absl::StrAppend(&title, ": ", waypoints, " waypoints");
  const Axes a = PathAxes(xr, yr, left, &title);
  AppendFrame(a, title, "x (m)", "y (m)", svg);
  AppendZones(a, zones, svg);
  AppendTrajectories(a, series, svg);
  AppendZoneLabels(a, zones, svg);
  std::vector<std::string> names(targets.size());
  for (size_t i = 0; i < targets.size(); ++i) {
    names[i] = i == 0 ? "start" : i + 1 == targets.size() ? "goal" : absl::StrCat("WP", i);
  }
  const std::vector<bool> labelled = LabelledTargets(a, targets, names);
  for (size_t i = 0; i < targets.size(); ++i) {
    const Pose2D& t = targets[i];
    const double px = a.Px(t.x_m()), py = a.Py(t.y_m());
    // A waypoint's (or the goal's) acceptance circle, and its heading unless free; with many
    // waypoints, only the labelled ones' (the markers alone show the others).
    const bool is_waypoint = i > 0 && i + 1 < targets.size();
    const bool is_goal = i > 0 && i + 1 == targets.size();
    const bool detailed = !many || labelled[i];
    const double radius_m = is_waypoint ? request.waypoints(i - 1).acceptance_radius_m()
                            : is_goal   ? request.goal_acceptance_radius_m()
                                        : 0.0;
    const bool heading_free = is_waypoint ? request.waypoints(i - 1).heading_free()
                                          : is_goal && request.goal_heading_free();
    if (radius_m > 0.0 && detailed) {
      absl::StrAppendFormat(
          svg,
          "<ellipse cx=\"%.1f\" cy=\"%.1f\" rx=\"%.1f\" ry=\"%.1f\" fill=\"none\" "
          "stroke=\"#888\" stroke-dasharray=\"3,3\"/>\n",
          px, py, radius_m * a.PixelsPerX(), radius_m * a.PixelsPerY());
    }
    if (!many || labelled[i] || waypoints <= kMaxUnlabelledMarkers) {
      absl::StrAppendFormat(svg, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%s\" fill=\"#000\"/>\n", px,
                            py,
                            !many         ? "4"
                            : labelled[i] ? "3"
                                          : "1.5");
    }
    // Many waypoints: the path shows their headings; arrows would hide it.
    if (!heading_free && !many) {
      const auto [dx, dy] = ScreenDirection(a, t.heading_deg());
      AppendArrow(px, py, dx, dy, 22, "#000", svg);
    }
    if (labelled[i]) {
      // Over a dense path, a white halo keeps the label legible.
      absl::StrAppendFormat(svg, "<text x=\"%.1f\" y=\"%.1f\"%s>%s</text>\n", px + 6, py + 14,
                            many ? kHalo : "", names[i]);
    }
  }
}

// Headings unwrapped along the trajectory (a turn through 180 deg would otherwise jump by 360).
std::vector<double> UnwrappedHeadings(const planner::v1::PlanResult& result) {
  std::vector<double> out;
  out.reserve(result.trajectory_size());
  for (const auto& p : result.trajectory()) {
    double h = p.heading_deg();
    if (!out.empty()) h = out.back() + std::remainder(h - out.back(), 360.0);
    out.push_back(h);
  }
  return out;
}

void AppendHeadingPanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  Range tr, hr;
  for (const PlotSeries& s : series) {
    for (const auto& p : s.result->trajectory()) tr.Add(p.t_s());
    for (double h : UnwrappedHeadings(*s.result)) hr.Add(h);
  }
  Axes a{left, kMarginT, kPanelW, kPanelH, tr.Padded(0.02), hr.Padded(0.08)};
  AppendFrame(a, "(b) heading", "t (s)", "heading (deg)", svg);
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<std::pair<double, double>> points;
    const std::vector<double> headings = UnwrappedHeadings(*series[k].result);
    for (int i = 0; i < series[k].result->trajectory_size(); ++i)
      points.emplace_back(a.Px(series[k].result->trajectory(i).t_s()), a.Py(headings[i]));
    AppendPolyline(points, kSeriesColors[k % 4], k > 0, svg,
                   series[k].result->segments_size() > 12 ? 1.0 : 1.8);
  }
}

// Whether any series flies a 3D plan off the ground plane (a planar plan reports z 0 throughout).
bool HasAltitudes(const std::vector<PlotSeries>& series) {
  for (const PlotSeries& s : series) {
    for (const auto& p : s.result->trajectory()) {
      if (p.z_m() != 0 || p.climb_rate_m_s() != 0) return true;
    }
  }
  return false;
}

// A 3D plan's altitude over time (metres up from the local plane; a geographic plan's: above
// home).
void AppendAltitudePanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  Range tr, zr;
  for (const PlotSeries& s : series) {
    for (const auto& p : s.result->trajectory()) tr.Add(p.t_s()), zr.Add(p.z_m());
  }
  Axes a{left, kMarginT, kPanelW, kPanelH, tr.Padded(0.02), zr.Padded(0.08)};
  AppendFrame(a, "(d) altitude", "t (s)", "z (m)", svg);
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<std::pair<double, double>> points;
    for (const auto& p : series[k].result->trajectory())
      points.emplace_back(a.Px(p.t_s()), a.Py(p.z_m()));
    AppendPolyline(points, kSeriesColors[k % 4], k > 0, svg,
                   series[k].result->segments_size() > 12 ? 1.0 : 1.8);
  }
}

void AppendLegend(const PlanRequest& request, const std::vector<PlotSeries>& series,
                  std::string* svg) {
  // The zones' key after the series': each kind of zone present, and the margin if any.
  bool exclusion = false, inclusion = false, margin = false;
  for (const auto& zone : request.zones()) {
    (zone.inclusion() ? inclusion : exclusion) = true;
    margin = margin || zone.margin_m() > 0;
  }
  double x = kMarginL + 160 * series.size();
  const double y = kHeight - 18;
  if (exclusion) {
    absl::StrAppendFormat(svg,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"30\" height=\"10\" %s/>"
                          "<text x=\"%.1f\" y=\"%.1f\">exclusion zone</text>\n",
                          x, y - 9, kExclusionStyle, x + 36, y);
    x += 150;
  }
  if (inclusion) {
    absl::StrAppendFormat(svg,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" %s/>"
                          "<text x=\"%.1f\" y=\"%.1f\">inclusion zone (fence)</text>\n",
                          x, y - 4, x + 30, y - 4, kInclusionStyle, x + 36, y);
    x += 210;
  }
  if (margin) {
    absl::StrAppendFormat(svg,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
                          "stroke=\"#555\" %s/><text x=\"%.1f\" y=\"%.1f\">zone margin</text>\n",
                          x, y - 4, x + 30, y - 4, kMarginDash, x + 36, y);
    x += 130;
  }
  const double east_m_s = request.vehicle().wind().east_m_s();
  const double north_m_s = request.vehicle().wind().north_m_s();
  if (east_m_s != 0 || north_m_s != 0) {
    // Where the wind blows to, in the path panel's axes (x east, y north).
    const double towards_deg =
        std::fmod(450.0 - std::atan2(north_m_s, east_m_s) * 180.0 / std::numbers::pi, 360.0);
    absl::StrAppendFormat(
        svg, "<text x=\"%.1f\" y=\"%.1f\">wind %.3g m/s towards %.0f deg (compass)</text>\n", x, y,
        std::hypot(east_m_s, north_m_s), towards_deg);
  }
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
  const bool altitudes = HasAltitudes(series);
  const double width = svg::kWidth + (altitudes ? kPanelW + svg::kGap : 0.0);
  std::string svg = absl::StrFormat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
      "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"#fff\"/>\n",
      width, kHeight, width, kHeight);
  absl::StrAppendFormat(
      &svg, "<title>%s</title>\n",
      Escape(request.request_id().empty() ? "mspddp plan" : request.request_id()));
  AppendPathPanel(request, series, kMarginL, &svg);
  AppendHeadingPanel(series, kMarginL + kPanelW + svg::kGap, &svg);
  svg::AppendDurationPanel(series, kMarginL + 2 * (kPanelW + svg::kGap), &svg);
  if (altitudes) AppendAltitudePanel(series, kMarginL + 3 * (kPanelW + svg::kGap), &svg);
  AppendLegend(request, series, &svg);
  svg += "</svg>\n";
  return svg;
}

}  // namespace mspddp::client
