#include "client/svg_primitives.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"

namespace mspddp::client::svg {

const char* const kSeriesColors[4] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
const char* const kSegmentColors[8] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                       "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::string Escape(const std::string& text) {
  return absl::StrReplaceAll(text,
                             {{"&", "&amp;"}, {"<", "&lt;"}, {">", "&gt;"}, {"\"", "&quot;"}});
}

void Range::Add(double v) {
  if (!std::isfinite(v)) return;
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

Range Range::Padded(double fraction) const {
  Range r = *this;
  if (!(r.lo <= r.hi)) r = {0, 1};
  if (r.hi - r.lo < 1e-9) r = {r.lo - 0.5, r.hi + 0.5};
  const double pad = (r.hi - r.lo) * fraction;
  return {r.lo - pad, r.hi + pad};
}

namespace {

double NiceStep(double span) {
  const double raw = span / 5;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10 * mag;
}

}  // namespace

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

void AppendArrow(double px, double py, double dx, double dy, double length_px,
                 const std::string& color, std::string* svg) {
  const double norm = std::hypot(dx, dy);
  if (!(norm > 0)) return;
  dx /= norm, dy /= norm;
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
                    bool dashed, std::string* svg, double stroke_width) {
  if (points.empty()) return;
  std::string coords, last;
  for (const auto& [x, y] : points) {
    std::string point = absl::StrFormat("%.1f,%.1f ", x, y);
    if (point == last) continue;
    coords += point;
    last = std::move(point);
  }
  absl::StrAppendFormat(
      svg, "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\"%s/>\n",
      coords, color, stroke_width, dashed ? " stroke-dasharray=\"6,4\"" : "");
}

}  // namespace mspddp::client::svg
