#pragma once

// Panel (c) of the plot: the segment durations. Up to kMaxSegmentLines segments, each segment's
// duration over the iterations (the paper's Fig. 2c/3c); beyond, the final duration of every
// segment over the segment's index, in the band of the durations it took over the iterations.

#include <string>
#include <vector>

#include "client/svg_plot.h"

namespace mspddp::client::svg {

constexpr int kMaxSegmentLines = 12;

void AppendDurationPanel(const std::vector<PlotSeries>& series, double left, std::string* svg);

}  // namespace mspddp::client::svg
