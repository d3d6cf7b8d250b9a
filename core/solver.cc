#include "core/solver_impl.h"

namespace mspddp {

const char* SolveStatusName(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kMaxIterations:
      return "iteration limit";
    case SolveStatus::kStopped:
      return "stopped";
    case SolveStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

static_assert(VehicleModel<PlanarUav>);
template class Solver<PlanarUav>;

}  // namespace mspddp
