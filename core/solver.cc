#include <iterator>

#include "core/solver_impl.h"

namespace mspddp {

const char* SolveStatusName(SolveStatus status) {
  // Indexed by SolveStatus (core/result.h), in its order.
  static constexpr const char* kNames[] = {"converged", "iteration limit", "stopped", "failed",
                                           "infeasible"};
  const auto index = static_cast<size_t>(status);
  return index < std::size(kNames) ? kNames[index] : "unknown";
}

static_assert(VehicleModel<PlanarUav>);
template class Solver<PlanarUav>;

}  // namespace mspddp
