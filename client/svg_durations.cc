#include "client/svg_durations.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_format.h"
#include "client/svg_primitives.h"

namespace mspddp::client::svg {
namespace {

using Line = std::vector<std::pair<double, double>>;

// Durations per iteration from the progress events; iteration 0 is where the solve started each
// segment (the result's initial durations), and the result's final durations close each line.
std::vector<Line> DurationHistory(const PlotSeries& s) {
  std::vector<Line> lines(s.result->segments_size());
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

void AppendHistoryPanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  Range ir, dr;
  std::vector<std::vector<Line>> histories;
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
      Line points;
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

// Per segment (x = its 1-based index): the final duration and the least and most it took.
struct SegmentSummary {
  Line final_s, min_s, max_s;
};

SegmentSummary Summarise(const PlotSeries& s) {
  SegmentSummary out;
  const std::vector<Line> history = DurationHistory(s);
  for (size_t j = 0; j < history.size(); ++j) {
    const double x = static_cast<double>(j + 1);
    double lo = history[j].front().second, hi = lo;
    for (const auto& [it, d] : history[j]) lo = std::min(lo, d), hi = std::max(hi, d);
    out.final_s.emplace_back(x, s.result->segments(static_cast<int>(j)).duration_s());
    out.min_s.emplace_back(x, lo);
    out.max_s.emplace_back(x, hi);
  }
  return out;
}

// More segments than this are drawn in groups of consecutive ones: a line through a thousand
// points in 360 pixels would be a solid band.
constexpr int kMaxSummaryPoints = 120;

// Groups of `group` consecutive segments: the median of their final durations, the least and the
// most any of them took.
SegmentSummary Grouped(const SegmentSummary& s, int group) {
  SegmentSummary out;
  for (size_t begin = 0; begin < s.final_s.size(); begin += group) {
    const size_t end = std::min(s.final_s.size(), begin + group);
    std::vector<double> finals;
    double lo = s.min_s[begin].second, hi = s.max_s[begin].second;
    for (size_t j = begin; j < end; ++j) {
      finals.push_back(s.final_s[j].second);
      lo = std::min(lo, s.min_s[j].second), hi = std::max(hi, s.max_s[j].second);
    }
    std::sort(finals.begin(), finals.end());
    const double x = (s.final_s[begin].first + s.final_s[end - 1].first) / 2;
    out.final_s.emplace_back(x, finals[finals.size() / 2]);
    out.min_s.emplace_back(x, lo);
    out.max_s.emplace_back(x, hi);
  }
  return out;
}

void AppendKey(const Axes& a, int group, std::string* svg) {
  const double x = a.left + 8, y = a.top + 14;
  const std::string final_label =
      group > 1 ? absl::StrFormat("final, median of each %d", group) : "final";
  absl::StrAppendFormat(svg,
                        "<rect x=\"%.1f\" y=\"%.1f\" width=\"200\" height=\"34\" fill=\"#fff\" "
                        "fill-opacity=\"0.85\" stroke=\"#ccc\"/>\n",
                        x - 4, y - 11);
  absl::StrAppendFormat(svg,
                        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#333\" "
                        "stroke-width=\"1.8\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
                        x, y - 4, x + 22, y - 4, x + 28, y, final_label);
  absl::StrAppendFormat(svg,
                        "<rect x=\"%.1f\" y=\"%.1f\" width=\"22\" height=\"9\" fill=\"#333\" "
                        "fill-opacity=\"0.18\"/><text x=\"%.1f\" y=\"%.1f\">range over the "
                        "iterations</text>\n",
                        x, y + 7, x + 28, y + 15);
}

void AppendSummaryPanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  Range xr, dr;
  int segments = 0;
  for (const PlotSeries& s : series) segments = std::max(segments, s.result->segments_size());
  const int group = (segments + kMaxSummaryPoints - 1) / kMaxSummaryPoints;
  std::vector<SegmentSummary> summaries;
  for (const PlotSeries& s : series) {
    summaries.push_back(group > 1 ? Grouped(Summarise(s), group) : Summarise(s));
    for (const auto& [x, d] : summaries.back().min_s) xr.Add(x), dr.Add(d);
    for (const auto& [x, d] : summaries.back().max_s) dr.Add(d);
  }
  Axes a{left, kMarginT, kPanelW, kPanelH, xr.Padded(0.01), dr.Padded(0.25)};
  AppendFrame(a, "(c) segment durations", "segment", "duration (s)", svg);
  for (size_t k = 0; k < summaries.size(); ++k) {
    const SegmentSummary& s = summaries[k];
    const char* color = kSeriesColors[k % 4];
    // The band: up along the most, back along the least.
    std::string band;
    for (const auto& [x, d] : s.max_s) absl::StrAppendFormat(&band, "%.1f,%.1f ", a.Px(x), a.Py(d));
    for (auto it = s.min_s.rbegin(); it != s.min_s.rend(); ++it) {
      absl::StrAppendFormat(&band, "%.1f,%.1f ", a.Px(it->first), a.Py(it->second));
    }
    absl::StrAppendFormat(svg, "<polygon points=\"%s\" fill=\"%s\" fill-opacity=\"0.18\"/>\n", band,
                          color);
    for (const Line* edge : {&s.min_s, &s.max_s}) {
      Line points;
      for (const auto& [x, d] : *edge) points.emplace_back(a.Px(x), a.Py(d));
      AppendPolyline(points, color, false, svg, 0.5);
    }
    Line points;
    for (const auto& [x, d] : s.final_s) points.emplace_back(a.Px(x), a.Py(d));
    AppendPolyline(points, color, k > 0, svg, 1.4);
  }
  AppendKey(a, group, svg);
}

}  // namespace

void AppendDurationPanel(const std::vector<PlotSeries>& series, double left, std::string* svg) {
  int segments = 0;
  for (const PlotSeries& s : series) segments = std::max(segments, s.result->segments_size());
  if (segments <= kMaxSegmentLines) {
    AppendHistoryPanel(series, left, svg);
  } else {
    AppendSummaryPanel(series, left, svg);
  }
}

}  // namespace mspddp::client::svg
