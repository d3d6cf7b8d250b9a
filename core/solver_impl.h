#pragma once

// Solver<Model>'s definitions. Include this only where Solver<Model> is instantiated for a new
// model (solver.cc does it for PlanarUav); everyone else includes core/solver.h. The iteration is
// in core/ddp/, the retries from other first iterates in core/multi_start.h.

#include <memory>

#include "absl/status/status.h"
#include "core/multi_start.h"
#include "core/problem_rules.h"
#include "core/solver.h"

namespace mspddp {

template <VehicleModel Model>
Solver<Model>::Solver() : impl_(std::make_unique<MultiStart<Model>>()) {}
template <VehicleModel Model>
Solver<Model>::~Solver() = default;
template <VehicleModel Model>
Solver<Model>::Solver(Solver&&) noexcept = default;
template <VehicleModel Model>
Solver<Model>& Solver<Model>::operator=(Solver&&) noexcept = default;

template <VehicleModel Model>
absl::Status Solver<Model>::Solve(const Problem<Model>& problem, const SolveOptions& options,
                                  Result<Model>* result) {
  if (absl::Status valid = ValidateProblem(problem); !valid.ok()) return valid;
  if (absl::Status valid = ViolationsStatus("options", OptionsViolations(options)); !valid.ok()) {
    return valid;
  }
  impl_->Solve(problem, options, result);
  return absl::OkStatus();
}

template <VehicleModel Model>
absl::StatusOr<Result<Model>> Solver<Model>::Solve(const Problem<Model>& problem,
                                                   const SolveOptions& options) {
  Result<Model> result;
  if (absl::Status status = Solve(problem, options, &result); !status.ok()) return status;
  return result;
}

}  // namespace mspddp
