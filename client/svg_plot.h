#pragma once

// A hand-written SVG plot in the style of the paper's Fig. 2/3: (a) the path with waypoints and
// headings, (b) heading over time, (c) each segment's duration over the iterations.

#include <string>
#include <vector>

#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

struct PlotSeries {
  std::string label;                                   // e.g. "MSPDDP"
  const planner::v1::PlanResult* result;               // trajectory and final durations
  const std::vector<planner::v1::Progress>* progress;  // durations per iteration
};

std::string RenderSvg(const planner::v1::PlanRequest& request,
                      const std::vector<PlotSeries>& series);

}  // namespace mspddp::client
