// libFuzzer: raw bytes -> PlanRequest (binary protobuf, as on the wire) -> validation -> core
// problem -> solve (a few iterations) -> PlanResult. Properties: no crash or sanitizer report; a
// validated request builds a problem; every number of the result is finite.

#include <cstddef>
#include <cstdint>

#include "core/airplane_mission.h"
#include "core/solver.h"
#include "google/protobuf/stubs/logging.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

namespace pb = ::mspddp::planner::v1;

bool AllFinite(const pb::PlanResult& r) {
  bool ok = std::isfinite(r.cost()) && std::isfinite(r.merit()) && std::isfinite(r.max_defect()) &&
            std::isfinite(r.solve_time_ms());
  for (const pb::Segment& s : r.segments()) {
    ok &= std::isfinite(s.duration_s()) && std::isfinite(s.end_defect().x_m()) &&
          std::isfinite(s.end_defect().y_m()) && std::isfinite(s.end_defect().heading_rad());
  }
  for (const pb::TrajectoryPoint& p : r.trajectory()) {
    ok &= std::isfinite(p.t_s()) && std::isfinite(p.x_m()) && std::isfinite(p.y_m()) &&
          std::isfinite(p.heading_deg()) && std::isfinite(p.lateral_accel());
  }
  return ok;
}

}  // namespace

// Protobuf logs every string field with invalid UTF-8; at thousands of inputs a second that is
// most of the run's time.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pb::PlanRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  if (!mspddp::fuzz::Validate(request)) return 0;
  request = mspddp::fuzz::Capped(request);
  const mspddp::Mission mission = mspddp::server::ToMission(request);
  mspddp::SolveOptions options = mspddp::server::ToSolveOptions(request.options());
  options.max_iterations = std::min(options.max_iterations, 6);
  // One solver of each model reused across inputs, as a worker reuses its own.
  static auto* solvers = new mspddp::MissionSolvers();
  static auto* result = new mspddp::Result<mspddp::PlanarUav>();
  static auto* altitude = new mspddp::AltitudeTrack();
  *altitude = mspddp::AltitudeTrack{};
  absl::Status solved;
  if (mspddp::HasAltitudes(mission)) {
    absl::StatusOr<mspddp::Problem<mspddp::DubinsAirplane>> problem =
        mspddp::BuildAirplaneProblem(mission);
    mspddp::fuzz::Require(problem.ok(), "a validated request builds a problem");
    solved = solvers->airplane.Solve(*problem, options, &solvers->airplane_result);
    mspddp::SplitAltitude(solvers->airplane_result, result, altitude);
  } else {
    absl::StatusOr<mspddp::Problem<mspddp::PlanarUav>> problem = mspddp::BuildProblem(mission);
    mspddp::fuzz::Require(problem.ok(), "a validated request builds a problem");
    solved = solvers->planar.Solve(*problem, options, result);
  }
  mspddp::fuzz::Require(solved.ok(), "a built problem solves");
  pb::PlanResult out;
  mspddp::server::ToPlanResult(mission, *result, *altitude,
                               mspddp::server::ToTrajectoryOutput(request), &out);
  mspddp::fuzz::Require(out.status() != pb::PLAN_STATUS_UNSPECIFIED, "the result has a status");
  mspddp::fuzz::Require(AllFinite(out), "every number of the result is finite");
  return 0;
}
