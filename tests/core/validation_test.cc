// The rules of core/validation.h one by one, each violation named by its own field, and several
// violations reported together.

#include "core/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/mission.h"

namespace mspddp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::string> Fields(const std::vector<FieldViolation>& violations) {
  std::vector<std::string> fields;
  for (const FieldViolation& v : violations) {
    EXPECT_FALSE(v.description.empty()) << v.field;
    fields.push_back(v.field);
  }
  return fields;
}

struct MissionCase {
  const char* name;
  std::function<void(Mission*)> spoil;
  const char* field;
};

void PrintTo(const MissionCase& c, std::ostream* os) { *os << c.name << " -> " << c.field; }

const MissionCase kMissionCases[] = {
    {"nan_start_x", [](Mission* m) { m->start.x_m = kNaN; }, "start.x_m"},
    {"absurd_start_y", [](Mission* m) { m->start.y_m = 2 * kMaxCoordinate_m; }, "start.y_m"},
    {"inf_goal_heading", [](Mission* m) { m->goal.heading_deg = -kInf; }, "goal.heading_deg"},
    {"absurd_waypoint_heading",
     [](Mission* m) { m->waypoints[1].heading_deg = 2 * kMaxHeading_deg; },
     "waypoints[1].heading_deg"},
    {"nan_waypoint_x", [](Mission* m) { m->waypoints[0].x_m = kNaN; }, "waypoints[0].x_m"},
    {"zero_speed", [](Mission* m) { m->speed_m_s = 0; }, "speed_m_s"},
    {"negative_speed", [](Mission* m) { m->speed_m_s = -1; }, "speed_m_s"},
    {"slow_speed", [](Mission* m) { m->speed_m_s = kMinSpeed_m_s / 2; }, "speed_m_s"},
    {"fast_speed", [](Mission* m) { m->speed_m_s = 2 * kMaxSpeed_m_s; }, "speed_m_s"},
    {"nan_speed", [](Mission* m) { m->speed_m_s = kNaN; }, "speed_m_s"},
    {"zero_accel", [](Mission* m) { m->max_lateral_accel_deg_s2 = 0; }, "max_lateral_accel_deg_s2"},
    {"absurd_accel", [](Mission* m) { m->max_lateral_accel_deg_s2 = 1e300; },
     "max_lateral_accel_deg_s2"},
    {"zero_steps", [](Mission* m) { m->steps_per_segment = 0; }, "steps_per_segment"},
    {"negative_steps", [](Mission* m) { m->steps_per_segment = -3; }, "steps_per_segment"},
    // Wrong by itself: named by itself, not as "min exceeds max".
    {"negative_max_duration", [](Mission* m) { m->max_segment_duration_s = -2; },
     "max_segment_duration_s"},
    {"inf_max_duration", [](Mission* m) { m->max_segment_duration_s = kInf; },
     "max_segment_duration_s"},
    {"absurd_max_duration", [](Mission* m) { m->max_segment_duration_s = 1e300; },
     "max_segment_duration_s"},
    {"zero_min_duration", [](Mission* m) { m->min_segment_duration_s = 0; },
     "min_segment_duration_s"},
    {"nan_min_duration", [](Mission* m) { m->min_segment_duration_s = kNaN; },
     "min_segment_duration_s"},
    {"min_above_max",
     [](Mission* m) {
       m->min_segment_duration_s = 20;
       m->max_segment_duration_s = 10;
     },
     "min_segment_duration_s"},
    {"negative_initial", [](Mission* m) { m->initial_segment_duration_s = -1; },
     "initial_segment_duration_s"},
    {"nan_initial", [](Mission* m) { m->initial_segment_duration_s = kNaN; },
     "initial_segment_duration_s"},
    {"initial_above_max", [](Mission* m) { m->initial_segment_duration_s = 50; },
     "initial_segment_duration_s"},
    {"initial_below_min", [](Mission* m) { m->initial_segment_duration_s = 4; },
     "initial_segment_duration_s"},
    {"msddp_default_initial_above_max",
     [](Mission* m) {
       m->free_durations = false;
       m->max_segment_duration_s = 10;  // below MSDDP's fixed 18 s
     },
     "initial_segment_duration_s"},
    {"negative_waypoint_weight", [](Mission* m) { m->waypoint_weight = -2; }, "waypoint_weight"},
    {"absurd_waypoint_weight", [](Mission* m) { m->waypoint_weight = 1e300; }, "waypoint_weight"},
    {"nan_waypoint_weight", [](Mission* m) { m->waypoint_weight = kNaN; }, "waypoint_weight"},
    {"zero_control_weight", [](Mission* m) { m->control_weight = 0; }, "control_weight"},
    {"tiny_control_weight", [](Mission* m) { m->control_weight = 1e-300; }, "control_weight"},
    {"absurd_control_weight", [](Mission* m) { m->control_weight = 1e300; }, "control_weight"},
    {"zero_waypoint_tolerance", [](Mission* m) { m->waypoint_tolerance_m = 0; },
     "waypoint_tolerance_m"},
    {"nan_waypoint_tolerance", [](Mission* m) { m->waypoint_tolerance_m = kNaN; },
     "waypoint_tolerance_m"},
    {"inf_waypoint_tolerance", [](Mission* m) { m->waypoint_tolerance_m = kInf; },
     "waypoint_tolerance_m"},
    {"negative_heading_tolerance", [](Mission* m) { m->heading_tolerance_deg = -5; },
     "heading_tolerance_deg"},
    {"nan_heading_tolerance", [](Mission* m) { m->heading_tolerance_deg = kNaN; },
     "heading_tolerance_deg"},
};

class MissionRuleTest : public ::testing::TestWithParam<MissionCase> {};

TEST_P(MissionRuleTest, NamesOnlyTheBadField) {
  Mission mission = PaperScenario2(true);
  GetParam().spoil(&mission);
  EXPECT_EQ(Fields(MissionViolations(mission)), std::vector<std::string>{GetParam().field});
  const absl::Status status = BuildProblem(mission).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find(GetParam().field), std::string::npos) << status;
}

INSTANTIATE_TEST_SUITE_P(Table, MissionRuleTest, ::testing::ValuesIn(kMissionCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(MissionViolationsTest, PaperMissionsAndTheLargestAcceptedValuesAreValid) {
  EXPECT_TRUE(MissionViolations(PaperScenario2(true)).empty());
  EXPECT_TRUE(MissionViolations(PaperScenario2(false)).empty());
  for (int i = 1; i <= 6; ++i) EXPECT_TRUE(MissionViolations(PaperScenario1(i)).empty()) << i;
  Mission mission = PaperScenario2(true);
  mission.start = {kMaxCoordinate_m, -kMaxCoordinate_m, kMaxHeading_deg};
  mission.speed_m_s = kMaxSpeed_m_s;
  mission.max_lateral_accel_deg_s2 = kMaxLateralAccel_deg_s2;
  mission.max_segment_duration_s = kMaxSegmentDuration_s;
  mission.min_segment_duration_s = kMaxSegmentDuration_s;  // equal bounds are allowed
  mission.waypoint_weight = 0;
  mission.control_weight = kMinControlWeight;
  mission.steps_per_segment = 1;
  EXPECT_TRUE(MissionViolations(mission).empty());
  mission.speed_m_s = kMinSpeed_m_s;
  mission.control_weight = kMaxWeight;
  mission.waypoint_weight = kMaxWeight;
  EXPECT_TRUE(MissionViolations(mission).empty());
}

// MSPDDP without an initial duration starts each segment within the bounds, whatever they are.
TEST(MissionViolationsTest, UnsetInitialDurationFitsAnyBoundsForMspddp) {
  Mission mission = PaperScenario2(true);
  mission.max_segment_duration_s = 10;
  EXPECT_TRUE(MissionViolations(mission).empty());
}

TEST(MissionViolationsTest, EveryViolationComesBackInFieldOrder) {
  Mission mission = PaperScenario2(true);
  mission.start.heading_deg = kNaN;
  mission.waypoints[1].y_m = kInf;
  mission.goal.x_m = -1e300;
  mission.speed_m_s = 0;
  mission.max_lateral_accel_deg_s2 = -30;
  mission.steps_per_segment = 0;
  mission.initial_segment_duration_s = kNaN;
  mission.min_segment_duration_s = -1;
  mission.max_segment_duration_s = -2;
  mission.waypoint_weight = -1;
  mission.control_weight = 0;
  EXPECT_EQ(
      Fields(MissionViolations(mission)),
      (std::vector<std::string>{"start.heading_deg", "waypoints[1].y_m", "goal.x_m", "speed_m_s",
                                "max_lateral_accel_deg_s2", "steps_per_segment",
                                "initial_segment_duration_s", "min_segment_duration_s",
                                "max_segment_duration_s", "waypoint_weight", "control_weight"}));
  const absl::Status status = BuildProblem(mission).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  for (const char* field : {"start.heading_deg", "waypoints[1].y_m", "control_weight"}) {
    EXPECT_NE(status.message().find(field), std::string::npos) << status;
  }
}

// Pairs are compared only between valid members: a bad bound is not also reported as "min
// exceeds max", nor the initial duration as outside the bounds.
TEST(MissionViolationsTest, PairsAreComparedOnlyWhenBothMembersAreValid) {
  Mission mission = PaperScenario2(true);
  mission.max_segment_duration_s = -2;
  mission.initial_segment_duration_s = 12;
  EXPECT_EQ(Fields(MissionViolations(mission)), std::vector<std::string>{"max_segment_duration_s"});
  mission.max_segment_duration_s = 10;
  mission.min_segment_duration_s = 20;
  EXPECT_EQ(Fields(MissionViolations(mission)), std::vector<std::string>{"min_segment_duration_s"});
  const std::vector<FieldViolation> v = MissionViolations(mission);
  EXPECT_NE(v[0].description.find("max_segment_duration_s"), std::string::npos) << v[0].description;
}

TEST(MissionViolationsTest, SolveMissionRefusesWithTheSameViolations) {
  Mission mission = PaperScenario2(true);
  mission.max_segment_duration_s = -2;
  mission.waypoints[0].x_m = kNaN;
  Solver<PlanarUav> solver;
  Result<PlanarUav> result;
  const absl::Status status = SolveMission(mission, SolveOptions{}, &solver, &result);
  EXPECT_EQ(status, ViolationsStatus("mission", MissionViolations(mission)));
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
}

TEST(ViolationsStatusTest, ListsEveryFieldWithItsDescription) {
  EXPECT_TRUE(ViolationsStatus("mission", {}).ok());
  const absl::Status status =
      ViolationsStatus("problem", {{"a.b", "must be > 0, got 0"}, {"c", "is empty"}});
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(), "invalid problem: a.b must be > 0, got 0; c is empty");
}

Problem<PlanarUav> ValidProblem() { return BuildProblem(PaperScenario2(true)).value(); }

struct ProblemCase {
  const char* name;
  std::function<void(Problem<PlanarUav>*)> spoil;
  const char* field;
};

void PrintTo(const ProblemCase& c, std::ostream* os) { *os << c.name << " -> " << c.field; }

const ProblemCase kProblemCases[] = {
    {"zero_speed", [](Problem<PlanarUav>* p) { p->model.speed_m_s = 0; }, "model.speed_m_s"},
    {"nan_speed", [](Problem<PlanarUav>* p) { p->model.speed_m_s = kNaN; }, "model.speed_m_s"},
    {"nan_start", [](Problem<PlanarUav>* p) { p->start[2] = kNaN; }, "start"},
    // The solver refuses it (a zero R makes the control Hessian singular): so must the peer.
    {"zero_control_weight", [](Problem<PlanarUav>* p) { p->control_weight[0] = 0; },
     "control_weight"},
    {"negative_state_weight", [](Problem<PlanarUav>* p) { p->state_weight[1] = -1; },
     "state_weight"},
    {"inverted_limits", [](Problem<PlanarUav>* p) { p->control_min[0] = 1e301; }, "control_min"},
    {"nan_limit", [](Problem<PlanarUav>* p) { p->control_max[0] = kNaN; }, "control_min"},
    {"no_segments", [](Problem<PlanarUav>* p) { p->segments.clear(); }, "segments"},
    {"zero_steps", [](Problem<PlanarUav>* p) { p->segments[1].steps = 0; }, "segments[1].steps"},
    {"inf_target", [](Problem<PlanarUav>* p) { p->segments[2].target[0] = kInf; },
     "segments[2].target"},
    {"negative_endpoint_weight",
     [](Problem<PlanarUav>* p) { p->segments[0].endpoint_weight[2] = -1; },
     "segments[0].endpoint_weight"},
    {"zero_min_duration", [](Problem<PlanarUav>* p) { p->segments[0].min_duration_s = 0; },
     "segments[0].min_duration_s"},
    {"min_above_max", [](Problem<PlanarUav>* p) { p->segments[0].min_duration_s = 40; },
     "segments[0].max_duration_s"},
    {"initial_outside", [](Problem<PlanarUav>* p) { p->segments[1].initial_duration_s = 50; },
     "segments[1].initial_duration_s"},
    {"fixed_initial_outside",
     [](Problem<PlanarUav>* p) {
       p->segments[1].duration_free = false;
       p->segments[1].initial_duration_s = 2;
     },
     "segments[1].initial_duration_s"},
    {"initial_controls_count", [](Problem<PlanarUav>* p) { p->initial_controls.resize(3); },
     "initial_controls"},
};

class ProblemRuleTest : public ::testing::TestWithParam<ProblemCase> {};

TEST_P(ProblemRuleTest, NamesOnlyTheBadField) {
  Problem<PlanarUav> problem = ValidProblem();
  GetParam().spoil(&problem);
  EXPECT_EQ(Fields(ProblemViolations(problem)), std::vector<std::string>{GetParam().field});
}

INSTANTIATE_TEST_SUITE_P(Table, ProblemRuleTest, ::testing::ValuesIn(kProblemCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(ProblemViolationsTest, BuiltProblemsAreValidAndEveryViolationComesBack) {
  EXPECT_TRUE(ProblemViolations(ValidProblem()).empty());
  EXPECT_TRUE(ProblemViolations(BuildProblem(PaperScenario2(false)).value()).empty());
  Problem<PlanarUav> problem = ValidProblem();
  problem.model.speed_m_s = -1;
  problem.control_weight[0] = kNaN;
  problem.segments[0].steps = 0;
  problem.segments[2].max_duration_s = kNaN;
  EXPECT_EQ(Fields(ProblemViolations(problem)),
            (std::vector<std::string>{"model.speed_m_s", "control_weight", "segments[0].steps",
                                      "segments[2].max_duration_s"}));
}

}  // namespace
}  // namespace mspddp
