#include "core/verdict.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/angles.h"

namespace mspddp {
namespace {

bool Met(const EndVerdict& v, const EndTolerance& t) {
  if (!(v.miss_distance_m <= t.position_m)) return false;  // also false for NaN
  if (!(std::abs(v.altitude_error_m) <= t.altitude_m)) return false;
  return !t.heading_deg || std::abs(v.heading_error_deg) <= *t.heading_deg;
}

std::string EndName(size_t index, size_t ends) {
  if (index + 1 == ends) return "goal";
  return absl::StrCat("waypoint ", index + 1, " (waypoints[", index, "])");
}

}  // namespace

std::vector<EndTolerance> EndTolerances(const Mission& mission) {
  std::vector<EndTolerance> tolerances(mission.waypoints.size() + 1);
  for (size_t i = 0; i < tolerances.size(); ++i) {
    const TargetSpec& spec = SpecOf(mission, i);
    EndTolerance& t = tolerances[i];
    t.position_m = spec.acceptance_radius_m > 0.0 ? spec.acceptance_radius_m + kRadiusSlack_m
                                                  : mission.waypoint_tolerance_m;
    t.heading_deg =
        spec.heading_free ? std::nullopt : std::optional<double>(mission.heading_tolerance_deg);
    t.altitude_m = mission.waypoint_tolerance_m;
  }
  return tolerances;
}

std::vector<EndVerdict> JudgeEnds(const Result<PlanarUav>& result,
                                  const std::vector<EndTolerance>& tolerances,
                                  const std::vector<double>& end_z_defects_m) {
  std::vector<EndVerdict> verdicts;
  if (result.segments.size() != tolerances.size()) return verdicts;
  verdicts.reserve(tolerances.size());
  double time_s = 0.0;
  for (size_t i = 0; i < tolerances.size(); ++i) {
    // The end defect is the end state of the segment flown to this waypoint minus the waypoint,
    // in either shooting mode (a continuous path's start gaps are not misses of a waypoint).
    const PlanarUav::State& defect = result.segments[i].end_defect;
    time_s += result.segments[i].duration_s;
    EndVerdict v;
    v.miss_distance_m = std::hypot(defect[0], defect[1]);
    // A free heading has nothing to be off from.
    v.heading_error_deg = tolerances[i].heading_deg ? RadToDeg(WrapAngle(defect[2])) : 0.0;
    v.arrival_time_s = time_s;
    if (i < end_z_defects_m.size()) v.altitude_error_m = end_z_defects_m[i];
    v.met = Met(v, tolerances[i]);
    verdicts.push_back(v);
  }
  return verdicts;
}

std::vector<EndVerdict> JudgeMission(const Mission& mission, const Result<PlanarUav>& result) {
  return JudgeEnds(result, EndTolerances(mission));
}

bool AllMet(const std::vector<EndVerdict>& verdicts) {
  for (const EndVerdict& v : verdicts) {
    if (!v.met) return false;
  }
  return true;
}

std::optional<std::string> FirstMiss(const std::vector<EndVerdict>& verdicts,
                                     const std::vector<EndTolerance>& tolerances) {
  size_t missed = 0;
  size_t first = verdicts.size();
  for (size_t i = 0; i < verdicts.size(); ++i) {
    if (verdicts[i].met) continue;
    if (missed++ == 0) first = i;
  }
  if (missed == 0) return std::nullopt;
  const EndVerdict& v = verdicts[first];
  const EndTolerance t = first < tolerances.size() ? tolerances[first] : EndTolerance{};
  std::string text = EndName(first, verdicts.size());
  const bool position_missed = !(v.miss_distance_m <= t.position_m);
  if (position_missed) {
    absl::StrAppendFormat(&text, " missed by %.4g m (tolerance %g m)", v.miss_distance_m,
                          t.position_m);
  }
  const bool heading_missed = t.heading_deg && !(std::abs(v.heading_error_deg) <= *t.heading_deg);
  if (heading_missed) {
    absl::StrAppendFormat(&text, "%s heading off by %.4g deg (tolerance %g deg)",
                          position_missed ? "," : " missed:", v.heading_error_deg, *t.heading_deg);
  }
  if (!(std::abs(v.altitude_error_m) <= t.altitude_m)) {
    absl::StrAppendFormat(&text, "%s altitude off by %.4g m (tolerance %g m)",
                          position_missed || heading_missed ? "," : " missed:", v.altitude_error_m,
                          t.altitude_m);
  }
  if (missed > 1) absl::StrAppend(&text, "; ", missed - 1, " more missed");
  return text;
}

}  // namespace mspddp
