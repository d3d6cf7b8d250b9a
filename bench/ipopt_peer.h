#pragma once

// The peer solver: the same problem as core's MSPDDP solver, transcribed as one sparse NLP and
// solved by Ipopt (exact first and second derivatives). Both take the identical Problem, so their
// optima must agree; a mismatch is a bug in one of them.
//
// What it transcribes:
// - Two models: the paper's planar UAV and the Dubins airplane (its altitude z and climb rate w,
//   z' = w, the climb rate boxed by the control bounds' second row), each in a constant wind.
// - Both shooting modes, fixed or free durations, the state and control weights, the endpoint
//   penalties and their multipliers (Segment::endpoint_multiplier, a linear lambda^T e), and
//   Problem::time_weight (time_weight * theta_j per segment: a gradient entry, no Hessian).
// - The constraints core enforces by augmented Lagrangian (core/augmented_lagrangian.h), given as
//   the same EndConstraints: each equality-masked end-defect component becomes a constraint
//   e_i = 0 (its penalty weight then 0, as in core's reported cost), each end inequality a
//   constraint c(x_{j,N}) <= 0 with its exact gradient and Hessian (Inequality::Evaluate). The
//   result carries Ipopt's multipliers for them in core's sign convention (EndMultipliers: >= 0 on
//   an active inequality), to compare with core's: Ipopt's lambda for g <= 0 is already >= 0 when
//   active, no negation (tests/peer/constrained_agreement_test.cc). Ipopt relaxes bounds by its
//   bound_relax_factor (1e-8), so an active inequality may end up to ~1e-8 past 0.
// - The path inequalities (EndConstraints::along: the zones), each a constraint c(x_{j,k}) <= 0 at
//   every node k = 1..N_j of its segment, the end node included, with its exact gradient and
//   Hessian (piecewise where c is only piecewise smooth, as a polygon's signed distance on its
//   medial axis); their multipliers in the same convention and in core's layout
//   (EndMultipliers::along).
// - Two first points: core's first iterate (the default: both solvers start alike), or a straight
//   line through the waypoints timed at the speed (PeerStart::kStraightLine: Ipopt's own start,
//   independent of core's guesses).
// Segment::end_cost and Segment::path_cost are refused (their Hessians are only positive
// semidefinite models): give the inequalities through EndConstraints instead.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/augmented_lagrangian.h"
#include "core/dubins_airplane.h"
#include "core/inequality.h"
#include "core/planar_uav.h"
#include "core/problem.h"

namespace mspddp::peer {

// Row and column indices (0-based) of the non-zeros of a sparse matrix.
struct SparsityPattern {
  std::vector<int> rows;
  std::vector<int> cols;
};

// Full (direct) transcription of a Problem<Model>, Model PlanarUav (3 states: x, y, heading; 1
// control: a_y) or DubinsAirplane (4 states: z last; 2 controls: a_y, the climb rate w with
// z' = w). The dynamics and their derivatives are written out in bench/ipopt_peer.cc, not taken
// from the model, so that the peer checks core independently. Variables per segment j, in this
// order: states x_{j,0..N} (kStates each), controls u_{j,0..N-1} (kControls each), duration
// theta_j. The duration comes last in its block so that every Hessian entry coupling it lies in
// the lower triangle.
// Constraints: the forward-Euler defects x_{j,k+1} - x_{j,k} - F(x_{j,k}, u_{j,k}) theta_j / N_j
// = 0, segment by segment (F with the model's constant wind); in the continuous mode then the
// links x_{j,0} - x_{j-1,N} = 0 for j >= 1 (plain differences: equal headings, not equal modulo
// 2 pi). x_{0,0} is fixed by its bounds to the start, and in the pinned (paper) mode every x_{j,0}
// to waypoint j-1; a fixed duration (MSDDP) likewise has equal bounds.
// Then the end constraints, segment by segment: the masked end-defect components e_i (i
// ascending; = 0), then the segment's inequalities c(x_{j,N}) (<= 0).
// Then the path inequalities, segment by segment, node by node (k = 1..N_j), inequality by
// inequality (as listed in EndConstraints::along[j]): c_i(x_{j,k}) <= 0 at row
// PathRow(j, k) + i = PathRow(j, 1) + (k - 1) * PathInequalityCount(j) + i. Each row's Jacobian
// has the node's kStates state entries; the Hessian of the Lagrangian gets the multiplier-weighted
// sum of the node's inequality Hessians on that node's state block (lower triangle), added to the
// end inequalities' at k = N_j.
// Cost: sum_k (1/2 u^T R u + 1/2 e_k^T Q_s e_k) theta_j / N_j over k < N, plus 1/2 e_N^T W e_N
// + lambda^T e_N + time_weight theta_j, with e_k = x_{j,k} - target_j (heading wrapped to
// (-pi, pi]) and W zero on the equality-masked components.
template <class Model>
class Transcription {
 public:
  using State = typename Model::State;
  static constexpr int kStates = Model::kStateDim;
  static constexpr int kControls = Model::kControlDim;

  // InvalidArgument naming the field when the problem (or the constraints: none or one entry per
  // segment in each of equal, within and along, masks of 0 and 1, no null inequality) cannot be
  // transcribed. The inequalities are not owned: they must outlive the transcription.
  static absl::StatusOr<Transcription> Create(const Problem<Model>& problem,
                                              const EndConstraints<Model>& constraints = {});

  int num_variables() const { return num_variables_; }
  int num_constraints() const { return num_constraints_; }
  int num_segments() const { return static_cast<int>(problem_.segments.size()); }

  int StateIndex(int segment, int step) const { return offsets_[segment] + kStates * step; }
  // The step's first control (a_y); its control c is at ControlIndex + c.
  int ControlIndex(int segment, int step) const {
    return offsets_[segment] + kStates * (Steps(segment) + 1) + kControls * step;
  }
  int DurationIndex(int segment) const { return ControlIndex(segment, Steps(segment)); }

  // The first end-constraint row of a segment, and how many equality and inequality rows it has.
  int EndRow(int segment) const { return end_offsets_[segment]; }
  int EqualityCount(int segment) const;
  int InequalityCount(int segment) const;
  // The path rows: the first one of node `step` (1..N) of a segment, and how many inequalities
  // each of the segment's nodes has (its rows at that node are PathRow(segment, step) + i).
  int PathRow(int segment, int step) const {
    return path_offsets_[segment] + (step - 1) * PathInequalityCount(segment);
  }
  int PathInequalityCount(int segment) const { return static_cast<int>(along_[segment].size()); }

  // Variable bounds.
  void VariableBounds(double* lower, double* upper) const;
  // Constraint bounds: 0 on every equality, [-1e19 (none), 0] on the inequalities (end and path).
  void ConstraintBounds(double* lower, double* upper) const;
  // Core's first iterate: u from problem.initial_controls, else by problem.initial_guess (a
  // path guess, a steady turn or zero), clamped to the limits; theta = initial_duration_s; states
  // rolled out (by the peer's own dynamics).
  void InitialPoint(double* x) const;
  // A straight line through the waypoints: each segment's positions (and altitudes) evenly along
  // the chord from its start position to its target's (in the pinned mode from the previous
  // waypoint, in the continuous mode from the previous target too), headings along the chord
  // (unwrapped to within pi of the previous segment's), a_y 0, duration the horizontal chord's
  // length / speed within the bounds, a climb rate the altitude change over that duration within
  // its bounds. The start state x_{0,0} (and in the pinned mode each x_{j,0}) is its bound's.
  void StraightLinePoint(double* x) const;

  double Objective(const double* x) const;
  void ObjectiveGradient(const double* x, double* gradient) const;
  void Constraints(const double* x, double* defects) const;

  const SparsityPattern& JacobianPattern() const { return jacobian_pattern_; }
  void JacobianValues(const double* x, double* values) const;
  // Lower triangle of obj_factor * Hessian(cost) + sum_i lambda_i * Hessian(defect_i).
  const SparsityPattern& HessianPattern() const { return hessian_pattern_; }
  void HessianValues(const double* x, double obj_factor, const double* lambda,
                     double* values) const;

  // The end and path multipliers in core's convention and layout from Ipopt's constraint
  // multipliers (all rows): along[j][(k - 1) * PathInequalityCount(j) + i] for inequality i at
  // node k, i.e. the path rows of segment j in order (empty for a segment without path
  // inequalities).
  EndMultipliers<Model> Multipliers(const double* lambda) const;

  // The end defect x_{j,N} - target_j (heading wrapped) and the duration at the point x.
  State EndDefect(const double* x, int segment) const;
  double Duration(const double* x, int segment) const { return x[DurationIndex(segment)]; }

 private:
  Transcription(const Problem<Model>& problem, const EndConstraints<Model>& constraints);
  int Steps(int segment) const { return problem_.segments[segment].steps; }
  bool Continuous() const { return problem_.shooting == ShootingMode::kContinuous; }
  int LinkRow(int segment) const { return link_offset_ + kStates * (segment - 1); }
  void BuildPatterns();

  Problem<Model> problem_;
  std::vector<State> end_weights_;  // W with the equality-masked components 0
  std::vector<State> equal_;        // per segment, the equality mask (0 or 1)
  std::vector<std::vector<const Inequality<Model>*>> within_;  // per segment
  std::vector<std::vector<const Inequality<Model>*>> along_;   // per segment
  std::vector<int> end_offsets_;                               // first end row per segment
  std::vector<int> path_offsets_;                              // first path row per segment
  std::vector<int> offsets_;                                   // first variable of each segment
  std::vector<int> constraint_offsets_;                        // first defect row of each segment
  int link_offset_ = 0;                                        // first link row (continuous mode)
  int num_variables_ = 0;
  int num_constraints_ = 0;
  SparsityPattern jacobian_pattern_;
  SparsityPattern hessian_pattern_;
};

// The paper's model's, as the tests and tools have always named it.
using PlanarUavTranscription = Transcription<PlanarUav>;
using AirplaneTranscription = Transcription<DubinsAirplane>;
extern template class Transcription<PlanarUav>;
extern template class Transcription<DubinsAirplane>;

// Where Ipopt starts.
enum class PeerStart {
  kCoreFirstIterate,  // Transcription::InitialPoint: core's first iterate
  kStraightLine,      // Transcription::StraightLinePoint
};

struct IpoptPeerOptions {
  double tolerance = 1e-8;  // Ipopt's "tol"
  // Ipopt's "bound_relax_factor": it solves with every bound moved out by this (relative, its
  // default), then puts the point back within the original bounds; its reported cost is the
  // relaxed problem's. 0: on the bounds themselves (a duration at its bound then costs what
  // core's does, not ~1e-8 less relative).
  double bound_relax_factor = 1e-8;
  int max_iterations = 3000;
  int print_level = 0;
  // "none", "first-order" or "second-order": Ipopt's own finite-difference check at the start.
  std::string derivative_test = "none";
  std::string output_file;  // Ipopt's journal at print_level 5 (or derivative check output)
  PeerStart start = PeerStart::kCoreFirstIterate;
};

template <class Model>
struct IpoptPeerResultOf {
  bool solved = false;  // Ipopt reported Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;   // Ipopt's ApplicationReturnStatus, as a name
  int iterations = 0;
  double cost = 0.0;
  // Largest violation of any constraint (Euler defect, link, end or path constraint) at the
  // returned point.
  double max_constraint_violation = 0.0;
  std::vector<double> durations_s;
  std::vector<typename Model::State> end_defects;
  // Ipopt's multipliers of the end constraints and the path inequalities, in core's convention
  // and layout (core/augmented_lagrangian.h: lambda^T e for an equality, mu >= 0 with mu c for an
  // active inequality, zero where inactive up to Ipopt's barrier; along[j][(k - 1) * n + i] for
  // inequality i of n at node k): sizes as the constraints'.
  EndMultipliers<Model> end_multipliers;
  std::vector<double> solution;  // every variable, in the transcription's order
  double solve_time_ms = 0.0;    // wall time of the whole call, including Ipopt's setup
};
using IpoptPeerResult = IpoptPeerResultOf<PlanarUav>;
using AirplanePeerResult = IpoptPeerResultOf<DubinsAirplane>;

// Transcribes the problem and solves it with Ipopt (MUMPS). InvalidArgument for a bad problem;
// the outcome of the optimisation itself is in the result's status.
absl::StatusOr<IpoptPeerResult> SolveWithIpopt(const Problem<PlanarUav>& problem,
                                               const IpoptPeerOptions& options);
// The same under end constraints and path inequalities (not owned; they must outlive the call):
// what core's SolveWithEndConstraints solves (its path inequalities, the zones, as SolveMission
// gives them).
absl::StatusOr<IpoptPeerResult> SolveWithIpopt(const Problem<PlanarUav>& problem,
                                               const EndConstraints<PlanarUav>& constraints,
                                               const IpoptPeerOptions& options);
// The same for the Dubins airplane.
absl::StatusOr<AirplanePeerResult> SolveWithIpopt(const Problem<DubinsAirplane>& problem,
                                                  const IpoptPeerOptions& options);
absl::StatusOr<AirplanePeerResult> SolveWithIpopt(const Problem<DubinsAirplane>& problem,
                                                  const EndConstraints<DubinsAirplane>& constraints,
                                                  const IpoptPeerOptions& options);

}  // namespace mspddp::peer
