#pragma once

// The peer solver: the same problem as core's MSPDDP solver, transcribed as one sparse NLP and
// solved by Ipopt (exact first and second derivatives). Both take the identical Problem, so their
// optima must agree; a mismatch is a bug in one of them.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planar_uav.h"
#include "core/problem.h"

namespace mspddp::peer {

// Row and column indices (0-based) of the non-zeros of a sparse matrix.
struct SparsityPattern {
  std::vector<int> rows;
  std::vector<int> cols;
};

// Full (direct) transcription of a Problem<PlanarUav>. Variables per segment j, in this order:
// states x_{j,0..N} (3 each), controls u_{j,0..N-1}, duration theta_j. The duration comes last in
// its block so that every Hessian entry coupling it lies in the lower triangle.
// Constraints: the forward-Euler defects x_{j,k+1} - x_{j,k} - F(x_{j,k}, u_{j,k}) theta_j / N_j
// = 0, segment by segment; in the continuous mode then the links x_{j,0} - x_{j-1,N} = 0 for
// j >= 1 (plain differences: equal headings, not equal modulo 2 pi). x_{0,0} is fixed by its
// bounds to the start, and in the pinned (paper) mode every x_{j,0} to waypoint j-1; a fixed
// duration (MSDDP) likewise has equal bounds.
// Cost: sum_k (1/2 R u^2 + 1/2 e_k^T Q_s e_k) theta_j / N_j over k < N, plus 1/2 e_N^T W e_N,
// with e_k = x_{j,k} - target_j (heading wrapped to (-pi, pi]).
class PlanarUavTranscription {
 public:
  // InvalidArgument naming the field when the problem cannot be transcribed.
  static absl::StatusOr<PlanarUavTranscription> Create(const Problem<PlanarUav>& problem);

  int num_variables() const { return num_variables_; }
  int num_constraints() const { return num_constraints_; }
  int num_segments() const { return static_cast<int>(problem_.segments.size()); }

  int StateIndex(int segment, int step) const { return offsets_[segment] + 3 * step; }
  int ControlIndex(int segment, int step) const {
    return offsets_[segment] + 3 * (Steps(segment) + 1) + step;
  }
  int DurationIndex(int segment) const { return ControlIndex(segment, Steps(segment)); }

  // Variable bounds; every constraint is an equality to zero.
  void VariableBounds(double* lower, double* upper) const;
  // Core's first iterate: u from problem.initial_controls, else by problem.initial_guess (a
  // path guess, a steady turn or zero), clamped to the limits; theta = initial_duration_s; states
  // rolled out.
  void InitialPoint(double* x) const;

  double Objective(const double* x) const;
  void ObjectiveGradient(const double* x, double* gradient) const;
  void Constraints(const double* x, double* defects) const;

  const SparsityPattern& JacobianPattern() const { return jacobian_pattern_; }
  void JacobianValues(const double* x, double* values) const;
  // Lower triangle of obj_factor * Hessian(cost) + sum_i lambda_i * Hessian(defect_i).
  const SparsityPattern& HessianPattern() const { return hessian_pattern_; }
  void HessianValues(const double* x, double obj_factor, const double* lambda,
                     double* values) const;

  // The end defect x_{j,N} - target_j (heading wrapped) and the duration at the point x.
  PlanarUav::State EndDefect(const double* x, int segment) const;
  double Duration(const double* x, int segment) const { return x[DurationIndex(segment)]; }

 private:
  explicit PlanarUavTranscription(const Problem<PlanarUav>& problem);
  int Steps(int segment) const { return problem_.segments[segment].steps; }
  bool Continuous() const { return problem_.shooting == ShootingMode::kContinuous; }
  int LinkRow(int segment) const { return link_offset_ + 3 * (segment - 1); }
  void BuildPatterns();

  Problem<PlanarUav> problem_;
  std::vector<int> offsets_;             // first variable of each segment
  std::vector<int> constraint_offsets_;  // first defect row of each segment
  int link_offset_ = 0;                  // first link row (continuous mode)
  int num_variables_ = 0;
  int num_constraints_ = 0;
  SparsityPattern jacobian_pattern_;
  SparsityPattern hessian_pattern_;
};

struct IpoptPeerOptions {
  double tolerance = 1e-8;  // Ipopt's "tol"
  int max_iterations = 3000;
  int print_level = 0;
  // "none", "first-order" or "second-order": Ipopt's own finite-difference check at the start.
  std::string derivative_test = "none";
  std::string output_file;  // Ipopt's journal at print_level 5 (or derivative check output)
};

struct IpoptPeerResult {
  bool solved = false;  // Ipopt reported Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;   // Ipopt's ApplicationReturnStatus, as a name
  int iterations = 0;
  double cost = 0.0;
  double max_constraint_violation = 0.0;  // largest |Euler defect| at the returned point
  std::vector<double> durations_s;
  std::vector<PlanarUav::State> end_defects;
  std::vector<double> solution;  // every variable, in the transcription's order
  double solve_time_ms = 0.0;    // wall time of the whole call, including Ipopt's setup
};

// Transcribes the problem and solves it with Ipopt (MUMPS). InvalidArgument for a bad problem;
// the outcome of the optimisation itself is in the result's status.
absl::StatusOr<IpoptPeerResult> SolveWithIpopt(const Problem<PlanarUav>& problem,
                                               const IpoptPeerOptions& options);

}  // namespace mspddp::peer
