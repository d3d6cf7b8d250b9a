#include "client/output.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/mission_file.h"
#include "google/protobuf/util/json_util.h"

namespace mspddp::client {
namespace {

using planner::v1::PlanResult;
using planner::v1::Progress;

// The paper's scenario 2 values, exactly as printed (section 5.3 and Table 4).
constexpr std::array<double, 3> kPaperMspddpDurations_s = {15.5034, 16.6343, 16.6591};
constexpr std::array<double, 3> kPaperMsddpDurations_s = {18.0, 18.0, 18.0};
const std::array<const char*, 3> kPaperMspddpDefects = {
    "(1.2e-3, -3.4e-4, 5.6e-3)", "(-2.0e-4, 8.6e-4, -5.7e-3)", "(4.6e-4, -1.5e-5, 5.9e-4)"};
const std::array<const char*, 3> kPaperMsddpDefects = {
    "(0.0026, 0.0029, 0.0114)", "(0.0039, 0.0019, -0.0092)", "(0.0012, 0.0028, 0.0061)"};
// More segments than this: the progress line summarises their durations.
constexpr int kMaxDurationsListed = 6;
const std::array<const char*, 3> kSegmentEnds = {"waypoint 1", "waypoint 2", "goal"};

// Two significant digits, as the paper prints them.
std::string DefectText(const planner::v1::Defect& d) {
  return absl::StrFormat("(%.1e, %.1e, %.1e)", d.x_m(), d.y_m(), d.heading_rad());
}

std::string DefectTextPrecise(const planner::v1::Defect& d) {
  return absl::StrFormat("(%.3e, %.3e, %.3e)", d.x_m(), d.y_m(), d.heading_rad());
}

std::string DurationsText(const google::protobuf::RepeatedField<double>& durations_s) {
  return absl::StrJoin(durations_s, " ",
                       [](std::string* out, double d) { absl::StrAppendFormat(out, "%.4f", d); });
}

// Every duration for a few segments; for many (a line must fit a terminal), their count, range
// and median.
std::string DurationsSummary(const google::protobuf::RepeatedField<double>& durations_s) {
  if (durations_s.size() <= kMaxDurationsListed) {
    return absl::StrCat("durations [", DurationsText(durations_s), "] s");
  }
  std::vector<double> sorted(durations_s.begin(), durations_s.end());
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  const double median = n % 2 == 1 ? sorted[n / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2;
  return absl::StrFormat("%d durations %.1f..%.1f s, median %.1f", n, sorted.front(), sorted.back(),
                         median);
}

void AppendAlgorithmRows(const LabeledResult& run, std::string* out) {
  const bool mspddp = run.algorithm != planner::v1::ALGORITHM_MSDDP;
  const char* name = mspddp ? "MSPDDP" : "MSDDP";
  const auto& paper_durations = mspddp ? kPaperMspddpDurations_s : kPaperMsddpDurations_s;
  const auto& paper_defects = mspddp ? kPaperMspddpDefects : kPaperMsddpDefects;
  const PlanResult& r = *run.result;
  absl::StrAppendFormat(out, "%s: %s after %u iterations, cost %.6f, solve %.1f ms\n", name,
                        planner::v1::PlanStatus_Name(r.status()), r.iterations(), r.cost(),
                        r.solve_time_ms());
  absl::StrAppendFormat(out, "  %-22s %-32s %-32s %s\n", "", "this run", "paper", "difference");
  for (int i = 0; i < r.segments_size() && i < 3; ++i) {
    const double d = r.segments(i).duration_s();
    absl::StrAppendFormat(out, "  %-22s %-32.4f %-32.4f %+.4f\n",
                          absl::StrCat("duration ", i + 1, " (s)"), d, paper_durations[i],
                          d - paper_durations[i]);
  }
  for (int i = 0; i < r.segments_size() && i < 3; ++i) {
    absl::StrAppendFormat(out, "  %-22s %-32s %s\n", absl::StrCat("defect at ", kSegmentEnds[i]),
                          DefectText(r.segments(i).end_defect()), paper_defects[i]);
  }
  std::vector<std::string> verdicts;
  for (int i = 0; i < r.waypoint_results_size() && i < 3; ++i) {
    verdicts.push_back(
        absl::StrCat(kSegmentEnds[i], r.waypoint_results(i).met() ? " met" : " MISSED"));
  }
  if (!verdicts.empty()) {
    absl::StrAppendFormat(out, "  %-22s %s\n", "verdict", absl::StrJoin(verdicts, ", "));
  }
}

}  // namespace

absl::StatusOr<planner::v1::PlanRequest> LoadMission(const std::string& path) {
  // Any kind of mission file, told apart by content (client/mission_file.h).
  std::vector<std::string> warnings;
  absl::StatusOr<planner::v1::PlanRequest> request = ReadMissionFile(path, &warnings);
  for (const std::string& warning : warnings) {
    std::cerr << "mspddp-client: warning: mission " << path << ": " << warning << "\n";
  }
  return request;
}

std::string ToJson(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = pretty;
  std::string json;
  // Printing a generated message to JSON cannot fail (no Any with unknown types here).
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

absl::Status CheckWritable(const std::string& path) {
  // Create missing parent folders so `--svg out/plot.svg` works in a fresh checkout.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code error;
  if (!parent.empty() && !std::filesystem::is_directory(parent, error)) {
    std::filesystem::create_directories(parent, error);
    if (error) {
      return absl::UnavailableError(absl::StrCat(path, ": cannot write the file (cannot create ",
                                                 parent.string(), ": ", error.message(), ")"));
    }
  }
  if (std::filesystem::is_directory(path, error)) {
    return absl::UnavailableError(absl::StrCat(path, ": cannot write the file (a directory)"));
  }
  // Opened for appending, so that an existing file keeps its content until the result is written;
  // a new one is removed again, so that a plan that fails leaves no empty file behind.
  const bool existed = std::filesystem::exists(path, error);
  errno = 0;
  std::ofstream probe(path, std::ios::binary | std::ios::app);
  if (!probe) {
    return absl::UnavailableError(
        absl::StrCat(path, ": cannot write the file (", std::strerror(errno), ")"));
  }
  probe.close();
  if (!existed) std::filesystem::remove(path, error);
  return absl::OkStatus();
}

absl::Status WriteTextFile(const std::string& path, const std::string& text) {
  if (absl::Status s = CheckWritable(path); !s.ok()) return s;
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();  // flushes: a full disk shows here
  if (!out) {
    return absl::UnavailableError(absl::StrCat(path, ": cannot write the file (",
                                               errno != 0 ? std::strerror(errno) : "write failed",
                                               ")"));
  }
  return absl::OkStatus();
}

// Six significant digits for the cost: a large one (a missed target's penalty) in %f would push a
// many-segment line past 100 columns.
std::string ProgressLine(const Progress& p) {
  return absl::StrFormat("iter %4u  cost %.6g  max defect %.2e  %s  %.0f ms", p.iteration(),
                         p.cost(), p.max_defect(), DurationsSummary(p.segment_durations_s()),
                         p.elapsed_ms());
}

std::string TrajectoryCsv(const PlanResult& result) {
  std::string csv =
      "t_s,x_m,y_m,heading_deg,lateral_accel,z_m,climb_rate_m_s,ground_speed_m_s,course_deg\n";
  for (const auto& p : result.trajectory()) {
    absl::StrAppendFormat(&csv, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", p.t_s(), p.x_m(),
                          p.y_m(), p.heading_deg(), p.lateral_accel(), p.z_m(), p.climb_rate_m_s(),
                          p.ground_speed_m_s(), p.course_deg());
  }
  return csv;
}

std::string ResultSummary(const PlanResult& r) {
  std::string out = absl::StrFormat(
      "%s after %u iterations: cost %.6f, solve %.1f ms, queue %.1f ms%s\n",
      planner::v1::PlanStatus_Name(r.status()), r.iterations(), r.cost(), r.solve_time_ms(),
      r.queue_time_ms(), r.message().empty() ? "" : absl::StrCat(" (", r.message(), ")"));
  int kept = 0;
  for (int i = 0; i < r.segments_size(); ++i) {
    absl::StrAppendFormat(
        &out, "  segment %d: duration %.4f s, end defect (x_m, y_m, heading_rad) %s%s\n", i + 1,
        r.segments(i).duration_s(), DefectTextPrecise(r.segments(i).end_defect()),
        r.segments(i).kept() ? ", kept from the warm start" : "");
    kept += r.segments(i).kept();
  }
  if (kept > 0) {
    absl::StrAppendFormat(&out, "  %d of %d segments kept from the warm start unchanged\n", kept,
                          r.segments_size());
  }
  for (int i = 0; i < r.waypoint_results_size(); ++i) {
    const planner::v1::WaypointResult& w = r.waypoint_results(i);
    const std::string end =
        i + 1 == r.waypoint_results_size() ? "goal" : absl::StrCat("waypoint ", i + 1);
    absl::StrAppendFormat(&out, "  %-11s %-6s miss %.3g m, heading error %+.3g deg, at %.2f s%s\n",
                          end + ":", w.met() ? "met" : "MISSED", w.miss_distance_m(),
                          w.heading_error_deg(), w.arrival_time_s(),
                          w.altitude_error_m() != 0
                              ? absl::StrFormat(", altitude error %+.3g m", w.altitude_error_m())
                              : "");
  }
  return out;
}

std::string PaperComparison(const std::vector<LabeledResult>& runs) {
  std::string out =
      "Scenario 2 next to the paper (section 5.3, Table 4; defects are (x m, y m, heading rad)):\n";
  for (const LabeledResult& run : runs) {
    if (run.result->segments_size() != 3) {
      absl::StrAppend(&out, "  this mission has ", run.result->segments_size(),
                      " segments; the paper's values are for scenario 2 (3 segments)\n");
      continue;
    }
    AppendAlgorithmRows(run, &out);
  }
  return out;
}

}  // namespace mspddp::client
