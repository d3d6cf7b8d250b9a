// End-to-end: scenario 2 over a real loopback channel equals the core's own solve.

#include <gtest/gtest.h>

#include <cmath>

#include "core/mission.h"
#include "core/solver.h"
#include "tests/support/server_util.h"

namespace mspddp::server::testing {
namespace {

class PlanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerConfig config;
    config.workers = 2;
    server_ = StartLoopbackServer(config);
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(server_->port(), 0);
    stub_ = pb::TrajectoryPlanner::NewStub(LoopbackChannel(server_->port()));
  }

  std::unique_ptr<PlannerServer> server_;
  std::unique_ptr<pb::TrajectoryPlanner::Stub> stub_;
};

Result<PlanarUav> DirectSolve(bool free_durations) {
  auto problem = BuildProblem(PaperScenario2(free_durations));
  EXPECT_TRUE(problem.ok()) << problem.status();
  Solver<PlanarUav> solver;
  auto result = solver.Solve(*problem, SolveOptions());
  EXPECT_TRUE(result.ok()) << result.status();
  return *result;
}

TEST_F(PlanTest, Scenario2ViaRpcEqualsCoreSolve) {
  const Result<PlanarUav> core = DirectSolve(true);
  const CallOutcome outcome = Plan(stub_.get(), Scenario2Request());
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const pb::PlanResult* result = outcome.result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->status(), pb::PLAN_STATUS_CONVERGED);
  EXPECT_EQ(result->iterations(), static_cast<uint32_t>(core.iterations));
  EXPECT_NEAR(result->cost(), core.cost, 1e-9 * std::abs(core.cost));
  ASSERT_EQ(result->segments_size(), 3);
  ASSERT_EQ(core.segments.size(), 3u);
  const double paper_durations_s[] = {15.503, 16.634, 16.659};
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(result->segments(j).duration_s(), core.segments[j].duration_s, 1e-9);
    // Unset in the request: the biarc's flight time, what the core started from.
    EXPECT_EQ(result->segments(j).initial_duration_s(), core.segments[j].initial_duration_s);
    EXPECT_GT(std::abs(result->segments(j).initial_duration_s() - 18.0), 1.0);
    EXPECT_NEAR(result->segments(j).duration_s(), paper_durations_s[j], 1e-3);
    EXPECT_NEAR(result->segments(j).end_defect().heading_rad(), core.segments[j].end_defect[2],
                1e-12);
  }
  EXPECT_EQ(result->request_id(), "scenario2");
  // The trajectory: one point per state, headings in degrees.
  ASSERT_EQ(result->trajectory_size(), static_cast<int>(core.states.size()));
  const auto& last = result->trajectory(result->trajectory_size() - 1);
  EXPECT_NEAR(last.x_m(), core.states.back()[0], 1e-9);
  EXPECT_NEAR(last.heading_deg(), core.states.back()[2] * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(last.t_s(), core.times_s.back(), 1e-9);
}

// Scenario 2 meets every waypoint and the goal: CONVERGED, each verdict met, the arrivals the
// durations summed.
TEST_F(PlanTest, Scenario2MeetsEveryWaypoint) {
  const CallOutcome outcome = Plan(stub_.get(), Scenario2Request());
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const pb::PlanResult* result = outcome.result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->status(), pb::PLAN_STATUS_CONVERGED) << result->message();
  ASSERT_EQ(result->waypoint_results_size(), 3);
  double arrival_s = 0;
  for (int j = 0; j < 3; ++j) {
    const pb::WaypointResult& w = result->waypoint_results(j);
    arrival_s += result->segments(j).duration_s();
    EXPECT_TRUE(w.met()) << j;
    EXPECT_LT(w.miss_distance_m(), 0.01) << j;  // the paper's ~1e-3 m
    EXPECT_LT(std::abs(w.heading_error_deg()), 1.0) << j;
    EXPECT_NEAR(w.arrival_time_s(), arrival_s, 1e-9) << j;
    const pb::Defect& d = result->segments(j).end_defect();
    EXPECT_NEAR(w.miss_distance_m(), std::hypot(d.x_m(), d.y_m()), 1e-12) << j;
    EXPECT_NEAR(w.heading_error_deg(), d.heading_rad() * 180.0 / M_PI, 1e-9) << j;
  }
}

// A goal 100 m away, at most 38 s at 1 m/s: the solve converges (to the nearest it can fly) but
// the plan misses the goal by over 60 m, and says so.
TEST_F(PlanTest, UnreachableGoalEndsWaypointsMissedNamingTheGoal) {
  pb::PlanRequest request;
  request.set_request_id("unreachable");
  request.mutable_goal()->set_x_m(100);
  request.mutable_start();
  request.mutable_vehicle()->set_speed_m_s(1);
  request.mutable_options()->set_max_segment_duration_s(38);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const pb::PlanResult* result = outcome.result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->status(), pb::PLAN_STATUS_WAYPOINTS_MISSED) << result->message();
  EXPECT_EQ(result->message().rfind("goal missed by 6", 0), 0u) << result->message();
  ASSERT_EQ(result->waypoint_results_size(), 1);
  EXPECT_FALSE(result->waypoint_results(0).met());
  EXPECT_GE(result->waypoint_results(0).miss_distance_m(), 62.0 - 1e-6);
  EXPECT_NEAR(result->waypoint_results(0).arrival_time_s(), 38.0, 1e-6);
}

// The request's tolerance decides: scenario 2's ~1e-3 m defects miss a 1e-4 m tolerance, the
// first at waypoint 1.
TEST_F(PlanTest, RequestToleranceNamesTheFirstMissedWaypoint) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->set_waypoint_tolerance_m(1e-4);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const pb::PlanResult* result = outcome.result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->status(), pb::PLAN_STATUS_WAYPOINTS_MISSED);
  EXPECT_EQ(result->message().rfind("waypoint 1 (waypoints[0]) missed by", 0), 0u)
      << result->message();
  ASSERT_EQ(result->waypoint_results_size(), 3);
  EXPECT_FALSE(result->waypoint_results(0).met());
}

// trajectory_stride 10 on 180-step segments: each segment's points 0, 10, ..., 170 (its first is
// its start pose or waypoint) and the final point; the full trajectory's points, unchanged.
TEST_F(PlanTest, TrajectoryStrideKeepsEveryNthPointOfEachSegment) {
  const Result<PlanarUav> core = DirectSolve(true);
  pb::PlanRequest request = Scenario2Request();
  request.set_trajectory_stride(10);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const pb::PlanResult* result = outcome.result();
  ASSERT_NE(result, nullptr);
  ASSERT_EQ(result->trajectory_size(), 3 * 18 + 1);
  for (int i = 0; i < result->trajectory_size(); ++i) {
    const int point = i + 1 < result->trajectory_size() ? 10 * i : 540;
    EXPECT_NEAR(result->trajectory(i).t_s(), core.times_s[point], 1e-9) << i;
    EXPECT_NEAR(result->trajectory(i).y_m(), core.states[point][1], 1e-9) << i;
  }
  // Segment 1 starts at waypoint 1 (8, 12, 60 deg): its first point is sent.
  EXPECT_NEAR(result->trajectory(18).x_m(), 8.0, 1e-9);
  EXPECT_NEAR(result->trajectory(18).heading_deg(), 60.0, 1e-9);
  EXPECT_EQ(result->segments_size(), 3);
}

TEST_F(PlanTest, OmitTrajectorySendsSegmentsAndCostOnly) {
  const Result<PlanarUav> core = DirectSolve(true);
  pb::PlanRequest request = Scenario2Request();
  request.set_omit_trajectory(true);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  const pb::PlanResult* result = outcome.result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->trajectory_size(), 0);
  ASSERT_EQ(result->segments_size(), 3);
  EXPECT_NEAR(result->segments(2).duration_s(), core.segments[2].duration_s, 1e-9);
  EXPECT_NEAR(result->cost(), core.cost, 1e-9 * std::abs(core.cost));
}

TEST_F(PlanTest, MsddpKeepsDurationsFixed) {
  const Result<PlanarUav> core = DirectSolve(false);
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->set_algorithm(pb::ALGORITHM_MSDDP);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  ASSERT_EQ(outcome.result()->segments_size(), 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(outcome.result()->segments(j).duration_s(), 18.0);
  }
  EXPECT_NEAR(outcome.result()->cost(), core.cost, 1e-9 * std::abs(core.cost));
}

TEST_F(PlanTest, HardWaypointsAreReachedExactly) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->set_hard_waypoints(true);
  request.set_progress_every(1);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  const pb::PlanResult& result = *outcome.result();
  EXPECT_EQ(result.status(), pb::PLAN_STATUS_CONVERGED) << result.message();
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(std::abs(result.segments(j).end_defect().x_m()), 1e-6);
    EXPECT_LT(std::abs(result.segments(j).end_defect().heading_rad()), 1e-6);
  }
  EXPECT_NEAR(result.cost(), 0.229340, 1e-5);  // REPRODUCTION.md's hard-waypoint optimum
  EXPECT_NEAR(result.segments(0).duration_s(), 15.4991, 1e-3);
  uint32_t last_iteration = 0;
  for (const pb::PlanEvent& event : outcome.events) {
    if (!event.has_progress()) continue;
    EXPECT_GT(event.progress().iteration(), last_iteration);
    last_iteration = event.progress().iteration();
  }
}

// The distance from the last point of segment 1 to the first of segment 2, and the step before.
std::pair<double, double> JumpAndStepAtWaypoint1(const pb::PlanResult& result) {
  const auto& trajectory = result.trajectory();
  if (trajectory.size() <= 181) return {NAN, NAN};
  return {std::hypot(trajectory[180].x_m() - trajectory[179].x_m(),
                     trajectory[180].y_m() - trajectory[179].y_m()),
          std::hypot(trajectory[179].x_m() - trajectory[178].x_m(),
                     trajectory[179].y_m() - trajectory[178].y_m())};
}

// The pinned mode jumps by the waypoint defect at each waypoint; the continuous one, the default
// (unset shooting), SHOOTING_CONTINUOUS and the older continuous_path, does not.
TEST_F(PlanTest, ContinuousPathHasNoGapAtTheWaypointsAndIsTheDefault) {
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE(variant);
    pb::PlanRequest request = Scenario2Request();
    request.mutable_options()->set_shooting(variant == 1 ? pb::SHOOTING_CONTINUOUS
                                                         : pb::SHOOTING_UNSPECIFIED);
    request.mutable_options()->set_continuous_path(variant == 2);
    const CallOutcome outcome = Plan(stub_.get(), request);
    ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    ASSERT_NE(outcome.result(), nullptr);
    EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_CONVERGED);
    const auto [jump_m, step_m] = JumpAndStepAtWaypoint1(*outcome.result());
    EXPECT_NEAR(jump_m, step_m, 1e-6);
    // Continuous by default means hard targets: every one met to the AL's tolerance.
    for (const pb::Segment& segment : outcome.result()->segments()) {
      EXPECT_LT(std::abs(segment.end_defect().x_m()), 1e-5);
      EXPECT_LT(std::abs(segment.end_defect().heading_rad()), 1e-5);
    }
  }
  const CallOutcome pinned = Plan(stub_.get(), Scenario2Request());
  ASSERT_NE(pinned.result(), nullptr);
  const auto [jump_m, step_m] = JumpAndStepAtWaypoint1(*pinned.result());
  EXPECT_GT(std::abs(jump_m - step_m), 1e-4);
}

TEST_F(PlanTest, ProgressIterationsIncreaseAndResultIsLast) {
  pb::PlanRequest request = Scenario2Request();
  request.set_progress_every(1);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_GE(outcome.events.size(), 2u);
  ASSERT_NE(outcome.result(), nullptr);
  uint32_t previous = 0;
  for (size_t i = 0; i + 1 < outcome.events.size(); ++i) {
    ASSERT_TRUE(outcome.events[i].has_progress()) << "event " << i << " is not progress";
    const pb::Progress& progress = outcome.events[i].progress();
    EXPECT_GT(progress.iteration(), previous);
    EXPECT_EQ(progress.segment_durations_s_size(), 3);
    previous = progress.iteration();
  }
  EXPECT_LE(previous, outcome.result()->iterations());
}

TEST_F(PlanTest, ProgressEveryThinsTheEvents) {
  pb::PlanRequest request = Scenario2Request();
  request.set_progress_every(3);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  ASSERT_GE(outcome.result()->iterations(), 3u);
  for (size_t i = 0; i + 1 < outcome.events.size(); ++i) {
    EXPECT_EQ(outcome.events[i].progress().iteration() % 3, 0u);
  }
}

TEST_F(PlanTest, NonConvergedSolveIsStillAResult) {
  pb::PlanRequest request = Scenario2Request();
  request.mutable_options()->set_max_iterations(1);
  const CallOutcome outcome = Plan(stub_.get(), request);
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_MAX_ITERATIONS);
  // The same as the core's own solve with the same cap.
  auto problem = BuildProblem(PaperScenario2(true));
  ASSERT_TRUE(problem.ok());
  SolveOptions options;  // as the server sets a request's max_iterations: the plan's too
  options.max_iterations = 1;
  options.max_plan_iterations = 1;
  auto core = Solver<PlanarUav>().Solve(*problem, options);
  ASSERT_TRUE(core.ok());
  EXPECT_EQ(core->status, SolveStatus::kMaxIterations);
  EXPECT_EQ(outcome.result()->iterations(), static_cast<uint32_t>(core->iterations));
  EXPECT_NEAR(outcome.result()->cost(), core->cost, 1e-9 * std::abs(core->cost));
}

TEST_F(PlanTest, ServerInfoReportsVersionLimitsAndWorkers) {
  grpc::ClientContext context;
  pb::ServerInfo info;
  ASSERT_TRUE(stub_->GetServerInfo(&context, pb::GetServerInfoRequest(), &info).ok());
  EXPECT_FALSE(info.version().empty());
  EXPECT_EQ(info.workers(), 2u);
  EXPECT_EQ(info.limits().max_waypoints(), 1000u);
  EXPECT_EQ(info.limits().max_steps_per_segment(), 100000u);
  EXPECT_EQ(info.limits().max_queue(), 64u);
  EXPECT_EQ(info.limits().max_total_steps(), 2000000u);
  EXPECT_EQ(info.limits().max_request_bytes(), 1u << 20);
  EXPECT_FALSE(info.instance_id().empty());
  ASSERT_EQ(info.algorithms_size(), 2);
  EXPECT_EQ(info.algorithms(0), pb::ALGORITHM_MSPDDP);
}

TEST(PlanServerTest, InProcessOnlyServerHasNoPortAndServesItsChannel) {
  ServerConfig config;
  config.listen_address = "";
  config.workers = 1;
  config.instance_id = "embedded-1";
  auto server = PlannerServer::Start(config);
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_EQ((*server)->port(), 0);
  auto stub = pb::TrajectoryPlanner::NewStub((*server)->InProcessChannel());
  const CallOutcome outcome = Plan(stub.get(), Scenario2Request());
  ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
  ASSERT_NE(outcome.result(), nullptr);
  EXPECT_EQ(outcome.result()->status(), pb::PLAN_STATUS_CONVERGED);
  grpc::ClientContext context;
  pb::ServerInfo info;
  ASSERT_TRUE(stub->GetServerInfo(&context, pb::GetServerInfoRequest(), &info).ok());
  EXPECT_EQ(info.instance_id(), "embedded-1");
}

TEST(PlanServerTest, BadConfigIsRejected) {
  ServerConfig config;
  config.listen_address = "";
  config.workers = -1;
  auto server = PlannerServer::Start(config);
  EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
  config.workers = 1;
  config.limits.max_steps_per_segment = 0;
  EXPECT_EQ(PlannerServer::Start(config).status().code(), absl::StatusCode::kInvalidArgument);
  config.limits.max_steps_per_segment = 100;
  for (double linger_s : {-1.0, 61.0, std::nan("")}) {
    config.drain_linger_s = linger_s;
    const absl::Status status = PlannerServer::Start(config).status();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << linger_s;
    EXPECT_NE(status.message().find("drain_linger_s"), absl::string_view::npos) << status;
  }
}

TEST(PlanServerTest, PortInUseIsUnavailable) {
  ServerConfig config;
  config.workers = 1;
  auto first = StartLoopbackServer(config);
  ASSERT_NE(first, nullptr);
  config.listen_address = "127.0.0.1:" + std::to_string(first->port());
  auto second = PlannerServer::Start(config);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable) << second.status();
}

}  // namespace
}  // namespace mspddp::server::testing
