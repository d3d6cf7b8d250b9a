#pragma once

// The solver's buffers: plain data, sized once per problem shape and reused, so that solving many
// problems on one instance allocates nothing once the largest has been seen.

#include <Eigen/Core>
#include <vector>

#include "core/ddp/value.h"
#include "core/problem.h"

namespace mspddp::ddp {

// One iterate: every state, control and duration, plus the costs it was evaluated at.
template <class Model>
struct Iterate {
  // Segment j's states at [state_offset[j], state_offset[j] + N_j], its controls at
  // [control_offset[j], ... + N_j), and F(x_k, u_k) for the derivatives.
  std::vector<typename Model::State> xs;
  std::vector<typename Model::Control> us;
  std::vector<typename Model::State> xdots;
  std::vector<double> durations_s;
  std::vector<typename Model::State> end_defects;  // x_{j,N} - target_j
  // x_{j-1,N} - s_j at each shooting node (continuous mode)
  std::vector<typename Model::State> gaps;
  std::vector<double> segment_costs;
  double cost = 0.0;
  double merit = 0.0;
  double max_defect = 0.0;
};

// Where each segment starts in the iterate's vectors: states at state_offset[j] (N_j + 1 of
// them), controls at control_offset[j] (N_j).
struct Layout {
  std::vector<int> state_offset, control_offset;
};

template <class Model>
struct Workspace {
  using Control = typename Model::Control;
  using Gain = Eigen::Matrix<double, Model::kControlDim, Model::kStateDim>;
  using StateRow = Eigen::Matrix<double, 1, Model::kStateDim>;

  Layout layout;
  Iterate<Model> current, trial;
  // The backward pass's output: per step the gains, per segment (at its node) the duration step,
  // its feedback on the shooting state's step, dJ/dtheta and the value passed to the segment
  // before.
  // One segment's path-cost derivatives at its nodes, for its backward sweep.
  std::vector<typename Model::State> path_gradients;
  std::vector<typename Model::StateMatrix> path_hessians;
  std::vector<Control> k;              // feedforward
  std::vector<Gain> K;                 // feedback on the state
  std::vector<Control> K_theta;        // feedback on the segment's duration step
  std::vector<double> node_k_theta;    // duration step at each segment's node
  std::vector<StateRow> node_K_theta;  // its feedback on the shooting state's step
  std::vector<double> node_gradient;   // dJ/dtheta_j
  std::vector<NodeValue<Model>> node_value;
};

// Sizes every buffer for `problem` (allocates only when it grows).
template <class Model>
void Resize(const Problem<Model>& problem, Workspace<Model>* ws) {
  const int segments = static_cast<int>(problem.segments.size());
  ws->layout.state_offset.resize(segments);
  ws->layout.control_offset.resize(segments);
  int states = 0, controls = 0;
  for (int j = 0; j < segments; ++j) {
    ws->layout.state_offset[j] = states;
    ws->layout.control_offset[j] = controls;
    states += problem.segments[j].steps + 1;
    controls += problem.segments[j].steps;
  }
  for (Iterate<Model>* it : {&ws->current, &ws->trial}) {
    it->xs.resize(states);
    it->us.resize(controls);
    it->xdots.resize(controls);
    it->durations_s.resize(segments);
    it->end_defects.resize(segments);
    it->gaps.resize(segments);
    it->segment_costs.resize(segments);
  }
  ws->k.resize(controls);
  ws->K.resize(controls);
  ws->K_theta.resize(controls);
  ws->node_k_theta.resize(segments);
  ws->node_K_theta.resize(segments);
  ws->node_gradient.resize(segments);
  ws->node_value.resize(segments);
}

}  // namespace mspddp::ddp
