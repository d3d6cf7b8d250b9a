// The solver for the 3D model, instantiated apart from the planar one's so that the two compile in
// parallel.

#include "core/dubins_airplane.h"
#include "core/solver_impl.h"

namespace mspddp {

static_assert(VehicleModel<DubinsAirplane>);
template class Solver<DubinsAirplane>;

}  // namespace mspddp
