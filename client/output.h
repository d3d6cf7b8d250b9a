#pragma once

// Reading missions and writing what the client shows or saves: progress lines, the result as
// protobuf JSON, the trajectory as CSV, a summary, and the comparison with the paper's Table 4.

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::client {

// A mission file: a PlanRequest in protobuf JSON (snake_case or lowerCamel names), a
// QGroundControl .plan or a Mission Planner .waypoints file (see ReadMissionFile); errors name the
// file, warnings go to stderr.
absl::StatusOr<planner::v1::PlanRequest> LoadMission(const std::string& path);

// Protobuf JSON with the proto field names; one line unless pretty.
std::string ToJson(const google::protobuf::Message& message, bool pretty);

// The file's folder exists (created if missing) and the file can be opened for writing; errors
// name the path and why.
absl::Status CheckWritable(const std::string& path);

// Writes text to path (after CheckWritable); errors name the path and why.
absl::Status WriteTextFile(const std::string& path, const std::string& text);

// One line for a terminal: iteration, cost, max defect, segment durations (summarised beyond 6
// segments), elapsed time.
std::string ProgressLine(const planner::v1::Progress& progress);

// t_s,x_m,y_m,heading_deg,lateral_accel,z_m,climb_rate_m_s,ground_speed_m_s,course_deg with a
// header row (the last four 0 for a planar plan, but for the ground speed and course).
std::string TrajectoryCsv(const planner::v1::PlanResult& result);

// Status, iterations, cost, times, each segment's duration and end defect, and whether each
// waypoint and the goal is met.
std::string ResultSummary(const planner::v1::PlanResult& result);

struct LabeledResult {
  planner::v1::Algorithm algorithm;
  const planner::v1::PlanResult* result;
};

// This run's scenario 2 durations and defects next to the paper's (Table 4 and section 5.3).
std::string PaperComparison(const std::vector<LabeledResult>& runs);

}  // namespace mspddp::client
