#pragma once

// The end constraints SolveMission puts on a mission's problem, for either model: an acceptance
// radius where a target has one (horizontal: its x and y), and where a target is hard an equality
// on its position (unless it has a radius), its heading (unless free) and its altitude (a 3D
// model's further components: always, the radius being horizontal).

#include <deque>

#include "core/augmented_lagrangian.h"
#include "core/inequality.h"
#include "core/mission.h"
#include "core/problem.h"

namespace mspddp {

// The augmented Lagrangian's options for a mission: its first penalty pulls harder than a miss
// saves in flight time (see core/mission.cc).
AugmentedLagrangianOptions MissionAlOptions(const Mission& mission);

template <class Model>
struct MissionConstraints {
  EndConstraints<Model> constraints;
  std::deque<WithinRadius<Model>> radii;  // what constraints.within points to (stable addresses)
  bool any = false;                       // whether any constraint is set
};

template <class Model>
void MakeMissionConstraints(const Mission& mission, const Problem<Model>& problem,
                            MissionConstraints<Model>* out) {
  using State = typename Model::State;
  const size_t ends = problem.segments.size();
  out->constraints.equal.assign(ends, State::Zero());
  out->constraints.within.assign(ends, {});
  out->radii.clear();
  out->any = false;
  for (size_t i = 0; i < ends; ++i) {
    const TargetSpec& spec = SpecOf(mission, i);
    const State& target = problem.segments[i].target;
    if (spec.acceptance_radius_m > 0.0) {
      out->radii.emplace_back(target.template head<2>(), spec.acceptance_radius_m);
      out->constraints.within[i].push_back(&out->radii.back());
      out->any = true;
    }
    if (TargetIsHard(mission, i)) {
      State& mask = out->constraints.equal[i];
      if (spec.acceptance_radius_m <= 0.0) mask.template head<2>().setOnes();
      if (!spec.heading_free) mask[2] = 1.0;
      mask.tail(Model::kStateDim - 3).setOnes();
      out->any = true;
    }
  }
}

}  // namespace mspddp
