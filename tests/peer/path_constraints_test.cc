// The Ipopt peer under path inequalities (EndConstraints::along, the zones' form): a leg whose
// unconstrained optimum flies straight through a disc, flown with "keep out of the disc" at every
// node. Every node ends outside (to Ipopt's bound relaxation), the cost rises, and the multipliers
// are >= 0 and non-zero only where the constraint is active (complementarity). A disc the path
// never nears changes nothing. Issue 15's closed form around a circle.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench/ipopt_peer.h"
#include "core/augmented_lagrangian.h"
#include "core/inequality.h"
#include "core/problem.h"

namespace mspddp::peer {
namespace {

using State = PlanarUav::State;

// Keep the position outside a disc: c = r - |p - centre| <= 0 (exact gradient and Hessian; the
// centre itself, where c has no gradient, is never a node here).
class OutsideDisc final : public Inequality<PlanarUav> {
 public:
  OutsideDisc(const Eigen::Vector2d& centre, double radius_m)
      : centre_(centre), radius_m_(radius_m) {}

  double Evaluate(const State& x, State* gradient, PlanarUav::StateMatrix* hessian) const override {
    const Eigen::Vector2d d = x.head<2>() - centre_;
    const double distance_m = d.norm();
    const Eigen::Vector2d unit = d / distance_m;
    if (gradient != nullptr) {
      gradient->setZero();
      gradient->head<2>() = -unit;
    }
    if (hessian != nullptr) {
      hessian->setZero();
      hessian->topLeftCorner<2, 2>() =
          -(Eigen::Matrix2d::Identity() - unit * unit.transpose()) / distance_m;
    }
    return radius_m_ - distance_m;
  }

 private:
  Eigen::Vector2d centre_;
  double radius_m_;
};

// Two legs along the x axis, (0, 0) -> (12, 0) -> (24, 0), all headings 0, free durations,
// continuous shooting: the unconstrained optimum is the straight line (zero controls).
Problem<PlanarUav> StraightLegs() {
  Problem<PlanarUav> problem;
  problem.shooting = ShootingMode::kContinuous;
  problem.start = State(0.0, 0.0, 0.0);
  problem.control_min << -1.5;
  problem.control_max << 1.5;
  Segment<PlanarUav> leg;
  leg.steps = 40;
  leg.target = State(12.0, 0.0, 0.0);
  leg.initial_duration_s = 12.0;
  leg.min_duration_s = 6.0;
  leg.max_duration_s = 30.0;
  problem.segments = {leg, leg};
  problem.segments[1].target = State(24.0, 0.0, 0.0);
  problem.time_weight = 0.05;
  return problem;
}

IpoptPeerOptions Options() {
  IpoptPeerOptions options;
  options.tolerance = 1e-10;
  return options;
}

// The largest c over the nodes, with the node values per segment.
struct NodeValues {
  std::vector<std::vector<double>> c;  // [segment][k - 1]
  double max = -1e300;
};

NodeValues Evaluate(const PlanarUavTranscription& nlp, const std::vector<double>& x,
                    const Inequality<PlanarUav>& inequality) {
  NodeValues values;
  values.c.resize(nlp.num_segments());
  for (int j = 0; j < nlp.num_segments(); ++j) {
    for (int k = 1; k <= 40; ++k) {
      const double* s = x.data() + nlp.StateIndex(j, k);
      const double c = inequality.Evaluate(State(s[0], s[1], s[2]), nullptr, nullptr);
      values.c[j].push_back(c);
      values.max = std::max(values.max, c);
    }
  }
  return values;
}

TEST(PeerPathConstraints, KeepsOutOfADiscTheStraightLineCrosses) {
  const Problem<PlanarUav> problem = StraightLegs();
  // Across the first leg's line, its centre a little off it (the side to pass is below).
  const OutsideDisc disc(Eigen::Vector2d(6.0, 0.4), 2.0);
  EndConstraints<PlanarUav> constraints;
  constraints.along = {{&disc}, {}};

  const absl::StatusOr<IpoptPeerResult> free = SolveWithIpopt(problem, Options());
  ASSERT_TRUE(free.ok()) << free.status();
  ASSERT_TRUE(free->solved) << free->status;
  auto nlp = PlanarUavTranscription::Create(problem, constraints);
  ASSERT_TRUE(nlp.ok()) << nlp.status();
  // The unconstrained optimum does cross the disc, and so does the first iterate.
  EXPECT_GT(Evaluate(*nlp, free->solution, disc).max, 1.0);
  std::vector<double> start(nlp->num_variables());
  nlp->InitialPoint(start.data());
  EXPECT_GT(Evaluate(*nlp, start, disc).max, 1.0);

  const absl::StatusOr<IpoptPeerResult> kept = SolveWithIpopt(problem, constraints, Options());
  ASSERT_TRUE(kept.ok()) << kept.status();
  ASSERT_TRUE(kept->solved) << kept->status;
  EXPECT_LT(kept->max_constraint_violation, 1e-6);
  const NodeValues c = Evaluate(*nlp, kept->solution, disc);
  EXPECT_LE(c.max, 1e-6);
  EXPECT_GT(c.max, -1e-6) << "the disc is not active anywhere";
  EXPECT_GT(kept->cost, free->cost + 1e-3) << kept->cost << " vs " << free->cost;
  // Passed below the centre, as the first iterate's nodes are pushed.
  EXPECT_LT(kept->solution[nlp->StateIndex(0, 20) + 1], -1.0);

  const std::vector<std::vector<double>>& along = kept->end_multipliers.along;
  ASSERT_EQ(along.size(), 2u);
  ASSERT_EQ(along[0].size(), 40u);  // one inequality at each node k = 1..40
  EXPECT_TRUE(along[1].empty());
  int active = 0;
  double largest = 0.0;
  for (int k = 1; k <= 40; ++k) {
    const double mu = along[0][k - 1];
    const double value = c.c[0][k - 1];
    EXPECT_GE(mu, -1e-9) << "node " << k;
    EXPECT_LT(std::abs(mu * value), 1e-7) << "node " << k << ": c " << value << " mu " << mu;
    if (value < -1e-3) {
      EXPECT_LT(mu, 1e-6) << "node " << k << " is inactive (c " << value << ")";
    }
    if (mu > 1e-4) {
      EXPECT_GT(value, -1e-6) << "node " << k << " has mu " << mu;
      ++active;
    }
    largest = std::max(largest, mu);
  }
  EXPECT_GE(active, 1);
  EXPECT_GT(largest, 1e-3);
  std::printf(
      "cost %.6f (unconstrained %.6f), durations %.4f + %.4f s, %d active nodes, largest mu "
      "%.4g, %d Ipopt iterations\n",
      kept->cost, free->cost, kept->durations_s[0], kept->durations_s[1], active, largest,
      kept->iterations);
  // The row multipliers are the result's, row by row.
  std::vector<double> g(nlp->num_constraints());
  nlp->Constraints(kept->solution.data(), g.data());
  for (int k = 1; k <= 40; ++k) EXPECT_EQ(g[nlp->PathRow(0, k)], c.c[0][k - 1]);
}

TEST(PeerPathConstraints, ADiscFarFromThePathChangesNothing) {
  const Problem<PlanarUav> problem = StraightLegs();
  const OutsideDisc disc(Eigen::Vector2d(18.0, 9.0), 2.0);
  EndConstraints<PlanarUav> constraints;
  constraints.along = {{&disc}, {&disc}};
  const absl::StatusOr<IpoptPeerResult> free = SolveWithIpopt(problem, Options());
  const absl::StatusOr<IpoptPeerResult> kept = SolveWithIpopt(problem, constraints, Options());
  ASSERT_TRUE(free.ok() && kept.ok());
  ASSERT_TRUE(free->solved && kept->solved) << free->status << " " << kept->status;
  EXPECT_NEAR(kept->cost, free->cost, 1e-8 * std::abs(free->cost));
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(kept->durations_s[j], free->durations_s[j], 1e-6) << j;
    ASSERT_EQ(kept->end_multipliers.along[j].size(), 40u);
    for (const double mu : kept->end_multipliers.along[j]) {
      EXPECT_GE(mu, 0.0);
      EXPECT_LT(mu, 1e-8);
    }
  }
}

// Issue 15's closed form: from (-8, 0) heading 22.024 deg to (8, 0) heading -22.024 deg (both
// along the tangents to the circle of radius 3 m at the origin), V = 1 m/s, the end hard: with a
// large time weight and a small control weight the shortest path is the two tangents and the arc
// between them, 2 sqrt(8^2 - 3^2) + 3 (pi - 2 acos(3 / 8)) = 17.1388 m, flown in 17.1388 s.
TEST(PeerPathConstraints, AroundACircleTheDurationTendsToTheTangentsAndArc) {
  const double tangent_rad = std::asin(3.0 / 8.0);  // 22.024 deg
  const double closed_form_s =
      2.0 * std::sqrt(64.0 - 9.0) + 3.0 * (M_PI - 2.0 * std::acos(3.0 / 8.0));
  ASSERT_NEAR(closed_form_s, 17.1388, 1e-4);
  Problem<PlanarUav> problem;
  problem.start = State(-8.0, 0.0, tangent_rad);
  problem.control_weight << 1e-3;
  problem.control_min << -0.5236;  // 30 deg/s^2, the missions' default: a 1.9 m turn radius
  problem.control_max << 0.5236;
  problem.time_weight = 10.0;
  Segment<PlanarUav> leg;
  leg.steps = 120;
  leg.target = State(8.0, 0.0, -tangent_rad);
  leg.initial_duration_s = 18.0;
  leg.min_duration_s = 10.0;
  leg.max_duration_s = 30.0;
  problem.segments = {leg};
  problem.initial_guess = InitialGuess::kZero;
  const OutsideDisc disc(Eigen::Vector2d::Zero(), 3.0);
  EndConstraints<PlanarUav> constraints;
  constraints.equal = {State::Ones()};
  constraints.along = {{&disc}};
  // Core's first iterate with zero controls flies straight on along the start's heading: above the
  // circle, the side the optimum keeps.
  const absl::StatusOr<IpoptPeerResult> result = SolveWithIpopt(problem, constraints, Options());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_TRUE(result->solved) << result->status;
  EXPECT_LT(result->max_constraint_violation, 1e-6);
  auto nlp = PlanarUavTranscription::Create(problem, constraints);
  ASSERT_TRUE(nlp.ok());
  EXPECT_GT(result->solution[nlp->StateIndex(0, 60) + 1], 2.9);  // over the top
  std::printf("around the circle: %.6f s (closed form %.6f s), %d Ipopt iterations\n",
              result->durations_s[0], closed_form_s, result->iterations);
  // The nodes keep out, the chords between them cut the arc a little: about 2e-4 s shorter.
  EXPECT_NEAR(result->durations_s[0], closed_form_s, 1e-3);
}

}  // namespace
}  // namespace mspddp::peer
