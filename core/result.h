#pragma once

#include <string>
#include <vector>

namespace mspddp {

enum class SolveStatus {
  kConverged,      // the step and every defect fell below the tolerance
  kMaxIterations,  // the iteration limit came first
  kStopped,        // cancelled or past its deadline (see message)
  kFailed,         // the solve broke down (see message); the best iterate is returned
  // No path keeps the zones (see message: the leg a zone cuts off); nothing was solved and the
  // result carries no segments or trajectory.
  kInfeasible,
};

const char* SolveStatusName(SolveStatus status);

template <class Model>
struct SegmentResult {
  double duration_s = 0.0;
  double initial_duration_s = 0.0;  // where the kept attempt started it
  // The segment's last state (its end, before any gap to the next segment's start).
  typename Model::State end_state = Model::State::Zero();
  typename Model::State end_defect;  // segment end state minus its target (heading wrapped)
  // Gap between this segment's start (its shooting state) and the previous segment's end; zero in
  // the pinned (paper) mode, where the end defect is the only mismatch.
  typename Model::State start_gap;
  // dJ/d(duration): the value function's g at the segment start (0 for a kept segment).
  double cost_gradient_per_s = 0.0;
  bool kept = false;  // kept from the first iterate unchanged (Segment::keep)
  // The segment's share of the solved problem's cost (its running cost, time and end terms).
  double cost = 0.0;
};

template <class Model>
struct Result {
  SolveStatus status = SolveStatus::kFailed;
  std::string message;
  int iterations = 0;
  double cost = 0.0;
  double merit = 0.0;
  double max_defect = 0.0;  // max over segments of |end defect| (infinity norm) and |start gap|
  double solve_time_ms = 0.0;
  std::vector<SegmentResult<Model>> segments;
  // The flown trajectory: for every segment its steps' states (start of step) and controls, and
  // the final state of the last segment (whose control repeats the last one).
  std::vector<double> times_s;
  std::vector<typename Model::State> states;
  std::vector<typename Model::Control> controls;
  std::vector<int> segment_of_point;  // which segment each trajectory point belongs to
};

}  // namespace mspddp
